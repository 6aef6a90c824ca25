"""The learning agents over DDS: a policy trained in-process by learning_train plays the
simulator node's game arena live, as a frozen attacker and a learning defender; trials
complete and /game/stats reports them; the learning defender's checkpoint is saved at
shutdown and loads back; a missing or corrupt policy file is a clear start-up error."""
import subprocess

from multibot_msgs.msg import GameState, LearningStats
from rclpy.qos import QoSProfile, ReliabilityPolicy

from conftest import BIN, output

RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def train(path, trials=300):
    r = subprocess.run([str(BIN / "learning_train"), "--out", str(path), "--trials", str(trials), "--every", "100"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert f"trial {trials:>6}" in r.stdout and "saved" in r.stdout
    return r.stdout


def test_trained_agents_play_live_and_report_stats(ros, tmp_path):
    policy = tmp_path / "policy.mbgw"
    train(policy)
    live = tmp_path / "defender_live.mbgw"
    ros.start("multibot_sim", "--ros-args", "-p", "world:=arena", "-p", "robots:=[robot1]", "-p", "game:=true",
              "-p", "real_time_factor:=3.0")
    att = ros.start("multibot_learner", "--ros-args", "-r", "__node:=attacker", "-p", "role:=attacker",
                    "-p", f"policy_file:={policy}")
    dfn = ros.start("multibot_learner", "--ros-args", "-r", "__node:=defender", "-p", "role:=defender",
                    "-p", f"policy_file:={policy}", "-p", "learn:=true", "-p", f"checkpoint_file:={live}",
                    "-p", "checkpoint_every:=1000")
    ros.wait_node("attacker", "/")
    ros.wait_node("defender", "/")
    stats, states = [], []
    ros.node.create_subscription(LearningStats, "/game/stats", stats.append, RELIABLE)
    ros.node.create_subscription(GameState, "/game/state", states.append, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    ros.wait_for(lambda: sum(s.role == "defender" for s in stats) >= 6 and sum(s.role == "attacker" for s in stats) >= 6,
                 timeout=40, what="six trials reported by each agent")
    a = [s for s in stats if s.role == "attacker"]
    d = [s for s in stats if s.role == "defender"]
    trials = [s.trials for s in a]
    assert trials == list(range(trials[0], trials[0] + len(trials))), trials  # one report per trial
    assert a[-1].learner == "fixed" and d[-1].learner == "wolf"
    assert len(a[-1].policy) == 7 and abs(sum(a[-1].policy) - 1.0) < 1e-9
    assert d[-1].updates > 0 and 0.0 <= d[-1].winning_share <= 1.0 and d[-1].delta_w < d[-1].delta_l
    # The attacker's goal commands move its robot: positions change during a trial.
    assert len({round(s.attacker_position.x, 3) for s in states}) > 3
    assert not live.exists()  # checkpoint_every 1000: nothing saved yet
    # learning_train trains in the arena the simulator plays: no arena-mismatch warning.
    assert "policy was trained with" not in output(att), output(att)
    ros.stop(dfn)
    assert live.exists() and "checkpoint saved" in output(dfn)
    # The saved checkpoint plays.
    again = ros.start("multibot_learner", "--ros-args", "-r", "__node:=defender2", "-p", "role:=defender",
                      "-p", f"policy_file:={live}")
    ros.wait_node("defender2", "/")
    assert again.poll() is None and att.poll() is None


def test_missing_or_corrupt_policy_is_a_clear_error(ros, tmp_path):
    p = ros.start("multibot_learner", "--ros-args", "-p", "role:=defender")
    assert p.wait(20) == 2 and "policy_file" in output(p)
    p = ros.start("multibot_learner", "--ros-args", "-p", f"policy_file:={tmp_path / 'none.mbgw'}")
    assert p.wait(20) == 1 and "policy_file" in output(p) and "No such file" in output(p)
    bad = tmp_path / "bad.mbgw"
    bad.write_bytes(b"MBGRAWLF" + b"\x00" * 64)
    p = ros.start("multibot_learner", "--ros-args", "-p", f"policy_file:={bad}")
    assert p.wait(20) == 1 and "policy_file" in output(p)
    # A corrupted real checkpoint (one flipped byte) is refused too.
    good = tmp_path / "good.mbgw"
    train(good, trials=20)
    data = bytearray(good.read_bytes())
    data[len(data) // 2] ^= 0xFF
    good.write_bytes(bytes(data))
    p = ros.start("multibot_learner", "--ros-args", "-p", f"policy_file:={good}")
    assert p.wait(20) == 1
    print(output(p).splitlines()[-1])


def test_interrupted_training_keeps_what_was_learned(tmp_path):
    """Ctrl-C during learning_train saves the checkpoint; --resume continues from it."""
    import signal
    import time
    path = tmp_path / "long.mbgw"
    p = subprocess.Popen([str(BIN / "learning_train"), "--out", str(path), "--trials", "10000000", "--every", "100000"],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    time.sleep(1.5)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    assert p.returncode == 130, out
    assert "interrupted" in out and path.exists(), out
    saved = int(out.split("checkpoint saved at trial")[1].split()[0])
    assert saved > 100, out
    r = subprocess.run([str(BIN / "learning_train"), "--out", str(path), "--trials", "50", "--every", "50", "--resume"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and f"from trial {saved}" in r.stdout and f"trial {saved + 50:>6}" in r.stdout, r.stdout


def test_live_learning_never_overwrites_the_trained_policy_and_resumes_after_a_restart(ros, tmp_path):
    """Without checkpoint_file, a learning defender saves beside its policy
    (policy.live.mbgw), never over it; started again, it resumes from that checkpoint."""
    policy = tmp_path / "policy.mbgw"
    train(policy, trials=100)
    trained = policy.read_bytes()
    ros.start("multibot_sim", "--ros-args", "-p", "world:=arena", "-p", "robots:=[robot1]", "-p", "game:=true",
              "-p", "real_time_factor:=3.0")
    args = ("multibot_learner", "--ros-args", "-r", "__node:=defender", "-p", "role:=defender",
            "-p", f"policy_file:={policy}", "-p", "learn:=true", "-p", "checkpoint_every:=2")
    dfn = ros.start(*args)
    ros.start("multibot_learner", "--ros-args", "-r", "__node:=attacker", "-p", "role:=attacker",
              "-p", f"policy_file:={policy}")
    live = tmp_path / "policy.live.mbgw"
    ros.wait_for(lambda: live.exists(), timeout=60, what="the live checkpoint")
    ros.stop(dfn)
    assert policy.read_bytes() == trained, "the trained policy was overwritten"
    assert f"checkpoint {live}" in output(dfn) or str(live) in output(dfn)
    again = ros.start(*args)
    ros.wait_for(lambda: "resuming live learning from its checkpoint" in output(again), timeout=20,
                 what="the resume")
    assert again.poll() is None and policy.read_bytes() == trained
