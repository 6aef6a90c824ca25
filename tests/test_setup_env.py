"""What set-up and the shell environment promise: env.sh takes a sourced /opt/ros out of the
environment (its paths would shadow the venv's wheels) and says so; domain ids chosen for runs,
tests and benchmarks stay clear of the kernel's ephemeral ports (0..101 and 215..232) and are
claimed against other runs on the machine; the launcher warns about a domain in the ephemeral
range or one another run holds."""
import os
import subprocess
import sys

from conftest import ROOT, next_domain

sys.path.insert(0, str(ROOT / "launch_scripts"))
from multibot_launch import domains  # noqa: E402

ENV_SH = ROOT / "launch_scripts" / "env.sh"


def bash(script, env=None):
    return subprocess.run(["bash", "-c", script], capture_output=True, text=True, timeout=60,
                          env=env if env is not None else dict(os.environ))


def test_env_sh_takes_a_sourced_system_ros_out():
    def before(var, *ros):
        return ":".join([*ros, *[p for p in os.environ.get(var, "").split(":") if p]])

    env = dict(os.environ,
               PYTHONPATH="/opt/ros/humble/lib/python3.10/site-packages:/home/user/mylib",
               AMENT_PREFIX_PATH=before("AMENT_PREFIX_PATH", "/opt/ros/humble"),
               CMAKE_PREFIX_PATH="/opt/ros/humble",
               LD_LIBRARY_PATH=before("LD_LIBRARY_PATH", "/opt/ros/humble/opt/rviz_ogre_vendor/lib",
                                      "/opt/ros/humble/lib"),
               PATH="/opt/ros/humble/bin:" + os.environ["PATH"], ROS_DISTRO="humble", ROS_VERSION="2")
    r = bash(f'. "{ENV_SH}" && env && python -c "import rclpy; print(\'RCLPY\', rclpy.__file__)"', env)
    assert r.returncode == 0, r.stderr
    out = dict(line.split("=", 1) for line in r.stdout.splitlines() if "=" in line and not line.startswith("RCLPY"))
    assert "/opt/ros" not in r.stdout.replace("RCLPY", ""), r.stdout
    assert out["PYTHONPATH"] == "/home/user/mylib", "the user's own entries stay"
    for var in ("AMENT_PREFIX_PATH", "LD_LIBRARY_PATH"):
        assert out.get(var, "") == os.environ.get(var, ""), f"{var}: only the /opt/ros entries go"
    for var in ("CMAKE_PREFIX_PATH", "ROS_VERSION"):
        assert var not in out, var
    assert out["ROS_DISTRO"] == "jazzy"
    rclpy_path = [line for line in r.stdout.splitlines() if line.startswith("RCLPY")][0]
    assert str(ROOT / ".venv") in rclpy_path
    assert "system ROS environment" in r.stderr and "humble" in r.stderr, r.stderr
    # A clean environment: no note.
    r = bash(f'. "{ENV_SH}" && echo ok')
    assert r.stdout.strip() == "ok" and "system ROS" not in r.stderr, r.stderr


def test_domain_ids_stay_clear_of_the_ephemeral_ports():
    with open("/proc/sys/net/ipv4/ip_local_port_range") as f:
        lo, hi = map(int, f.read().split())
    for d in domains.SAFE:
        # RTPS ports of domain d: 7400 + 250 d + 0/1 (multicast) and + 10/11 + 2 p
        # (participant p's unicast); for up to 40 participants a domain, + 0..91.
        ports = range(7400 + 250 * d, 7400 + 250 * d + 92)
        assert d <= 101 or d >= 215, d
        assert ports[-1] < 65536
        if (lo, hi) == (32768, 60999):
            assert ports[0] > hi or ports[-1] < lo, (d, lo, hi)
    assert set(domains.SAFE) == set(range(1, 102)) | set(range(215, 233))
    assert domains.is_safe(0) and not domains.is_safe(150) and not domains.is_safe(233)
    # The tests' own domains, and what run.sh picks.
    assert domains.is_safe(next_domain())
    r = subprocess.run([sys.executable, "-m", "multibot_launch.domains"], cwd=ROOT / "launch_scripts",
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 0 and domains.is_safe(int(r.stdout)), r


def test_a_claimed_domain_is_held_against_other_processes_but_not_children():
    d = domains.claim()
    code = ("import sys; sys.path.insert(0, %r); from multibot_launch import domains; "
            "print(domains.hold(%d))" % (str(ROOT / "launch_scripts"), d))
    child = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30)
    assert child.stdout.strip() == "True", "a child (a launcher a test starts) runs in the test's domain"
    env = {k: v for k, v in os.environ.items() if k != domains.HELD_VAR}
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30, env=env)
    assert other.stdout.strip() == "False", "another process must not get a held domain"
    # A second claim in this process gets another domain.
    assert domains.claim() != d
    # Released (a test that ended), another process may take it; releasing again is nothing.
    domains.release(d)
    assert str(d) not in os.environ.get(domains.HELD_VAR, "").split(",")
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30, env=env)
    assert other.stdout.strip() == "True", "a released domain is free again"
    domains.release(d)


def test_the_launcher_warns_about_an_unsafe_or_busy_domain(tmp_path):
    launch = [sys.executable, str(ROOT / "launch_scripts" / "launch.py"), "no_such_scenario",
              "--run-dir", str(tmp_path / "run")]
    env = {k: v for k, v in os.environ.items() if k != domains.HELD_VAR}
    r = subprocess.run(launch + ["--domain", "150"], capture_output=True, text=True, timeout=60, env=env)
    assert r.returncode == 2, r.stdout + r.stderr
    out = r.stdout + r.stderr
    assert "ephemeral port range" in out and "0..101 and 215..232" in out, out
    busy = domains.claim()
    r = subprocess.run(launch + ["--domain", str(busy)], capture_output=True, text=True, timeout=60, env=env)
    out = r.stdout + r.stderr
    assert f"ROS domain {busy} is in use" in out, out
    assert "ephemeral" not in out
