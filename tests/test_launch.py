"""The scripted bringup (launch_scripts/launch.py) as a user runs it, each run in its own ROS
domain: short runs of every scenario end by themselves with exit status 0 and a complete
run folder (a log per node, metrics.json with finite values in sane ranges, maps in
map_server format, PNG plots that are valid images, a rosbag2 bag that rosbags' Reader opens
with /clock and pose messages in plausible numbers); a node killed with SIGKILL makes the
launcher stop the rest and exit 1 naming it, unless respawn is on (the main scenario): then it
is started again and a SLAM node resumes its map; SIGINT stops every node cleanly (exit 130, no
process left); bad scenario names, options, params files and refused node parameters give
a clear error and exit status 2."""
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from conftest import LATCHED, ROOT, next_domain, output

LAUNCH = ROOT / "launch_scripts" / "launch.py"


class Launcher:
    """launch.py in a subprocess, its output collected by a thread."""

    def __init__(self, *args, run_dir, domain=None):
        self.run_dir = Path(run_dir)
        self.p = subprocess.Popen([sys.executable, str(LAUNCH), *map(str, args), "--run-dir", str(run_dir),
                                   "--domain", str(domain or next_domain())],
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
        self.lines = []
        self._t = threading.Thread(target=lambda: self.lines.extend(iter(self.p.stdout.readline, "")), daemon=True)
        self._t.start()

    @property
    def output(self):
        return "".join(self.lines)

    def wait_for(self, text, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if text in self.output:
                return
            if self.p.poll() is not None:
                self._t.join(5)
                break
            time.sleep(0.1)
        raise AssertionError(f"no '{text}' within {timeout} s; output:\n{self.output}")

    def wait(self, timeout):
        try:
            code = self.p.wait(timeout)
        except subprocess.TimeoutExpired:
            self.p.kill()
            raise AssertionError(f"launch.py still running after {timeout} s; output:\n{self.output}")
        self._t.join(5)
        return code

    def nodes(self):
        return json.loads((self.run_dir / "nodes.json").read_text())


def leftover_processes(run_dir):
    """Processes whose command line names the run folder (every node's --params-file does)."""
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit() and d.name != str(os.getpid()):
            try:
                cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            except OSError:
                continue
            if str(run_dir) in cmd and "launch.py" not in cmd:
                out.append((int(d.name), cmd))
    return out


def strict_json(path):
    def refuse(c):
        raise ValueError(f"{path}: non-finite number {c}")
    return json.loads(Path(path).read_text(), parse_constant=refuse)


def check_png(path):
    from PIL import Image
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", path
    with Image.open(path) as im:
        im.verify()
    with Image.open(path) as im:
        assert im.size[0] > 200 and im.size[1] > 150, (path, im.size)


def check_map(yaml_path):
    import yaml
    y = yaml.safe_load(Path(yaml_path).read_text())
    pgm = Path(yaml_path).parent / y["image"]
    data = pgm.read_bytes()
    assert data.startswith(b"P5"), pgm
    fields = [line for line in data.split(b"\n")[:4] if not line.startswith(b"#")]
    w, h = map(int, fields[1].split())
    assert w > 10 and h > 10 and len(data) >= w * h, (pgm, w, h)
    assert y["resolution"] > 0 and len(y["origin"]) == 3


def read_bag(bag):
    """{topic: [(bag time, message)]} for the /clock and pose topics, via rosbags."""
    sys.path.insert(0, str(ROOT / "launch_scripts"))
    from multibot_launch.record import typestore
    from rosbags.rosbag2 import Reader
    ts = typestore()
    out, counts = {}, {}
    with Reader(bag) as r:
        for c in r.connections:
            counts[c.topic] = counts.get(c.topic, 0) + c.msgcount
        wanted = [c for c in r.connections if c.topic == "/clock" or c.topic.endswith("/pose")]
        for c, t, raw in r.messages(connections=wanted):
            out.setdefault(c.topic, []).append((t, ts.deserialize_cdr(raw, c.msgtype)))
    return counts, out


# Each scenario's short run: command-line arguments, and the pose topics whose errors must stay
# within a bound (m, mean) over the run.
SHORT_RUNS = {
    "explore": (["--duration", "12"], {"robot1": {"slam": 0.3}, "robot2": {"slam": 0.3}, "robot3": {"slam": 0.3}}),
    "coop_localization": (["--duration", "20"], {"robot1": {"rtls": 0.2}, "robot2": {"coop": 0.4},
                                                 "robot3": {"coop": 0.4}}),
    "rtls": (["--duration", "15"], {"robot1": {"rtls": 0.2, "kf": 0.2}, "robot2": {"rtls": 0.2, "kf": 0.2}}),
    "tracking": (["--duration", "60"], {}),
    "game": (["--duration", "25"], {}),
}


@pytest.mark.serial
@pytest.mark.parametrize("scenario", list(SHORT_RUNS))
def test_a_short_run_ends_by_itself_with_a_complete_run_folder(scenario, tmp_path):
    args, bounds = SHORT_RUNS[scenario]
    run_dir = tmp_path / "run"
    extra = []
    if scenario == "game":   # a quick policy; end after two trials of at most 4 s
        (tmp_path / "p.yaml").write_text("launch: {train_trials: 300, trials: 2}\n"
                                         "/sim: {ros__parameters: {game_trial_duration: 4.0}}\n")
        extra = ["--params", tmp_path / "p.yaml"]
    la = Launcher(scenario, *args, *extra, run_dir=run_dir)
    code = la.wait(240)
    print(la.output)
    assert code == 0, la.output
    assert f"{scenario}: completed" in la.output
    assert not leftover_processes(run_dir)
    # Every node has its log and stopped cleanly on SIGINT.
    nodes = la.nodes()
    assert nodes and all(n["exit_code"] == 0 and n["stopped_by"] == "sigint" for n in nodes), nodes
    for n in nodes:
        log = Path(n["log"])
        assert log.parent == run_dir / "logs" and log.stat().st_size > 0
        if n["binary"].startswith("multibot_"):
            assert "started" in log.read_text(), log
    m = strict_json(run_dir / "metrics.json")
    assert m["status"] == "completed" and m["scenario"] == scenario
    # (The game ends after its trials: the attacker scores in about a second each.)
    assert 0.2 < m["rtf"] < 10 and m["sim_time_s"] > (1 if scenario == "game" else 5)
    assert 0 < m["peak_rss_mb_sum"] < 8000
    # Every node seen by the launcher's own participant without a fresh one (issue 17).
    assert m["launcher"]["rejoins"] == 0, m["launcher"]
    for r, estimators in m["pose_errors"].items():
        for e, s in estimators.items():
            # At least 3 samples: until issue 17's discovery fix the launcher's own rclpy
            # participant now and then got a Rust publisher's topic only late in the run (in
            # CI a robot's odom, rtls or slam series had 8-10 samples where 60-120 are sent).
            # Kept loose until CI has confirmed the fix over several runs (the NOTE says so).
            assert s["count"] >= 3 and 0 <= s["mean"] <= s["rms"] <= s["max"] + 1e-12, (r, e, s)
            assert 0 <= s["final"] <= s["max"] + 1e-12
            if s["count"] <= 10:
                print(f"NOTE: the launcher received only {s['count']} samples of {r} {e} (issue 17)")
    for r, es in bounds.items():
        for e, bound in es.items():
            assert m["pose_errors"][r][e]["mean"] < bound, (r, e, m["pose_errors"][r][e])
    for p in m["plots"]:
        check_png(run_dir / p)
    assert "map.png" in m["plots"]
    check_map(run_dir / "maps" / "world.yaml")
    # The bag: rosbags opens it; /clock (1 in 10 recorded) and the poses in plausible numbers.
    counts, msgs = read_bag(run_dir / "bag")
    assert set(counts) == set(m["recording"]["topics"]) and not any(t.endswith("/particles") for t in counts)
    clocks = [c.clock.sec + c.clock.nanosec * 1e-9 for _, c in msgs["/clock"]]
    span = clocks[-1] - clocks[0]
    assert span > 0.5 * m["sim_time_s"] and all(b >= a for a, b in zip(clocks, clocks[1:]))
    assert 0.3 * span * 10 < len(clocks) < 1.2 * span * 10 + 5, (len(clocks), span)
    # Bag time is simulated time: each /clock is logged at its own time, a message with a
    # header at its stamp (unless absurd: far from the clock, or 0 after the first second).
    assert all(abs(t * 1e-9 - c) < 1e-6 for (t, _), c in zip(msgs["/clock"], clocks)), msgs["/clock"][:3]
    for topic in (t for t in msgs if t.endswith("/pose")):
        assert all(t == m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for t, m in msgs[topic]), topic
    # Scans (10 Hz, best effort) recorded.
    if scenario == "explore":
        assert counts["/robot1/scan"] > 0.6 * 10 * span, (counts["/robot1/scan"], span)
    assert counts["/tf_static"] >= 1 and counts["/sim/world"] >= 1   # latched: recorded though sent before
    if scenario in ("rtls", "coop_localization", "explore"):
        topic = "/robot1/slam/pose" if scenario == "explore" else "/robot1/rtls/pose"
        # rtls/pose at >= 10 Hz of message time; SLAM publishes a pose per scan (10 Hz).
        assert len(msgs[topic]) > 0.5 * 10 * span, (topic, len(msgs[topic]), span)
        assert msgs[topic][-1][1].header.frame_id == "map"
    if scenario == "explore":
        e = m["exploration"]
        assert 0.05 < e["explored_share"] <= 1.0 and set(e["per_robot"]) == {"robot1", "robot2", "robot3"}
        for r in ("robot1", "robot2", "robot3"):
            a = m["map_accuracy"][r]
            assert 0.6 < a["balanced"] <= 1.0 and 0 <= a["free"] <= 1 and 0 <= a["occupied"] <= 1, (r, a)
            assert m["maps"][r]["from"] == "slam/save_map"
            check_map(run_dir / "maps" / f"{r}.yaml")
        assert "explored.png" in m["plots"]
        # Exactly one map -> odom authority per robot: SLAM.
        params = (run_dir / "params.yaml").read_text()
        assert "tf_authority: none" in params and "tf_authority: false" in params
    if scenario == "tracking":
        assert "reached the end of the path" in m["end_reason"]
        t = m["tracking"]
        # (Control quality is test_controller's; here a loose bound: the run is judged by the report.)
        assert t["final_distance_to_end"] < 0.2 and t["cross_track"]["max"] < 0.5 and t["travelled"] > 5.0, t
    if scenario == "game":
        g = m["game"]
        assert g["trials_with_outcome"] >= 2 and g["attacker_scored"] + g["timeouts"] == g["trials_with_outcome"]
        assert g["agents"]["defender"]["learner"] == "wolf" and g["agents"]["attacker"]["learner"] == "fixed"
        assert (run_dir / "policy.mbgw").exists() and (run_dir / "defender_live.mbgw").exists()


def test_a_killed_node_stops_the_rest_and_fails_the_run(tmp_path):
    run_dir = tmp_path / "run"
    la = Launcher("rtls", "--duration", "600", "--no-record", run_dir=run_dir)
    la.wait_for("nodes up", 90)
    victim = next(n for n in la.nodes() if n["node"] == "/robot2/localizer")
    os.kill(victim["pid"], signal.SIGKILL)
    code = la.wait(60)
    print(la.output)
    assert code == 1
    assert "/robot2/localizer (multibot_localizer" in la.output and "died" in la.output
    assert "killed by SIGKILL" in la.output and "FAILED: node /robot2/localizer died" in la.output
    assert not leftover_processes(run_dir)
    nodes = {n["node"]: n for n in la.nodes()}
    assert nodes["/robot2/localizer"]["stopped_by"] == "died" and nodes["/robot2/localizer"]["exit_code"] == -9
    assert all(n["stopped_by"] == "sigint" and n["exit_code"] == 0 for k, n in nodes.items() if k != "/robot2/localizer")
    assert strict_json(run_dir / "metrics.json")["status"] == "failed"


@pytest.mark.serial
def test_a_killed_slam_is_respawned_and_resumes_its_map(ros, tmp_path):
    """The main scenario respawns a node that dies (launch option respawn): robot1's SLAM,
    killed with SIGKILL while its robot explores, comes back from its autosaved state (at
    most one autosave period old) and goes on in the same session; its map and the team's
    keep what they had, and the run completes."""
    import re
    from multibot_msgs.msg import PoseGraph
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    run_dir = tmp_path / "run"
    # The kill waits for a state worth resuming rather than for a fixed time: robot1's graph
    # holds MIN_NODES nodes, and then one autosave period (2 s of the SLAM's time) plus its
    # lag has passed on /clock, so the newest save has them. A fixed kill at the first
    # progress line (~10 s) once found only 2 nodes: robot1 had set off late (CI, 2026-12-24).
    MIN_NODES = 5
    graphs, clock = [], []
    ros.node.create_subscription(PoseGraph, "/robot1/slam/pose_graph", graphs.append, LATCHED)
    ros.node.create_subscription(Clock, "/clock", lambda m: clock.append(m.clock.sec + 1e-9 * m.clock.nanosec),
                                 QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
    la = Launcher("explore", "--duration", "40", "--no-record", run_dir=run_dir, domain=ros.domain)
    la.wait_for("explored", 150)   # the first progress line: about 10 s simulated
    grown = ros.wait_for(lambda: next((g.node_stamps[MIN_NODES - 1] for g in graphs
                                       if len(g.node_stamps) >= MIN_NODES), None),
                         120, f"robot1's graph with {MIN_NODES} nodes")
    ros.wait_for(lambda: clock and clock[-1] >= grown + 2.0 + 2.0, 60, "an autosave after them")
    victim = next(n for n in la.nodes() if n["node"] == "/robot1/slam")
    os.kill(victim["pid"], signal.SIGKILL)
    code = la.wait(180)
    print(la.output)
    assert code == 0, la.output
    assert "explore: completed" in la.output and "respawned /robot1/slam" in la.output
    assert "respawned: /robot1/slam (1: killed by SIGKILL)" in la.output
    t_kill = float(re.search(r"/robot1/slam \(multibot_slam, pid \d+\) died at ([\d.]+) s simulated",
                             la.output).group(1))
    log = (run_dir / "logs" / "robot1.slam.log").read_text()
    resumed = re.search(r"resumed from \S+ \((\d+) nodes, saved at ([\d.]+) s\)", log)
    assert resumed, log[-3000:]
    nodes, saved_at = int(resumed.group(1)), float(resumed.group(2))
    # autosave_period 2 s of the SLAM's own (processed-scan) time, which trails /clock by its
    # processing lag: in two full CI runs the state saved at 7.8 s was the newest at kills at
    # 10.3 and 10.4 s (the 9.8 s save not yet due in the SLAM's time), so one period plus 1 s.
    assert nodes >= 5 and saved_at >= t_kill - 2.0 - 1.0, (nodes, saved_at, t_kill)
    assert "the saved session goes on" in log
    m = strict_json(run_dir / "metrics.json")
    by_node = {n["node"]: n for n in m["nodes"]}
    assert by_node["/robot1/slam"]["respawns"] == 1, by_node["/robot1/slam"]
    assert all(n["respawns"] == 0 and n["exit_code"] == 0 for k, n in by_node.items() if k != "/robot1/slam")
    hist = m["exploration"]["history"]
    before = [h for h in hist if h["t"] <= t_kill]
    assert before, hist
    own, team = before[-1]["per_robot"]["robot1"], before[-1]["share"]
    final = m["exploration"]
    print(f"[respawn] killed at {t_kill:.1f} s; resumed {nodes} nodes saved at {saved_at:.1f} s; robot1 share "
          f"{own:.3f} -> {final['per_robot']['robot1']:.3f}, team {team:.3f} -> {final['explored_share']:.3f}")
    assert final["per_robot"]["robot1"] >= own - 0.005 and final["explored_share"] >= team - 0.005


def grid_classes(msg):
    """An OccupancyGrid as {(i, j) world cell at its resolution: 0 free / 1 occupied}."""
    import numpy as np
    info = msg.info
    data = np.asarray(msg.data, dtype=np.int16).reshape(info.height, info.width)
    res = info.resolution
    oi = int(round(info.origin.position.x / res))
    oj = int(round(info.origin.position.y / res))
    out = {}
    for j, i in zip(*np.nonzero(data >= 0)):
        out[(oi + int(i), oj + int(j))] = 0 if data[j, i] < 50 else 1
    return out


@pytest.mark.serial
@pytest.mark.exclusive
def test_a_main_scenario_bag_replayed_into_a_fresh_slam_rebuilds_its_map(ros, tmp_path):
    """Bags that replay (issue 20): the main scenario records in simulated time (the bag's
    time line is the /clock the nodes ran on) with the scans; `ros2 bag play --clock`
    of robot1's scan and odometry into a fresh SLAM node, started as the launcher started
    robot1's, rebuilds the map robot1's SLAM published in the run."""
    from nav_msgs.msg import OccupancyGrid
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    sys.path.insert(0, str(ROOT / "launch_scripts"))
    from multibot_launch.record import typestore
    from rosbags.rosbag2 import Reader
    run_dir = tmp_path / "run"
    la = Launcher("explore", "--duration", "20", run_dir=run_dir)
    code = la.wait(240)
    assert code == 0, la.output
    m = strict_json(run_dir / "metrics.json")
    ts = typestore()
    with Reader(run_dir / "bag") as r:
        counts = {c.topic: c.msgcount for c in r.connections}
        # Bag time is simulated time: from about 0 to the run's end (or later: the simulator
        # runs on while the launcher collects the maps and stops the nodes).
        assert r.start_time < 2e9 and r.end_time * 1e-9 > m["sim_time_s"] - 1, \
            (r.start_time, r.end_time, m["sim_time_s"])
        maps = [ts.deserialize_cdr(raw, c.msgtype) for c, _, raw in
                r.messages(connections=[c for c in r.connections if c.topic == "/robot1/map"])]
    # Scans recorded at their 10 Hz (a few may be lost: best effort).
    assert counts["/robot1/scan"] > 0.7 * 10 * m["sim_time_s"], counts["/robot1/scan"]
    recorded = grid_classes(maps[-1])
    # robot1's SLAM as the launcher started it, fresh: no resume, state and maps kept here.
    cmd = next(n for n in json.loads((run_dir / "nodes.json").read_text()) if n["node"] == "/robot1/slam")["command"]
    args = [a for a in cmd[1:]]
    for k, a in enumerate(args):
        if a.startswith(("map_dir:=", "state_file:=", "resume:=")):
            key = a.split(":=")[0]
            args[k] = {"map_dir": f"map_dir:={tmp_path}", "state_file": "state_file:=",
                       "resume": "resume:=false"}[key]
    slam = ros.start("multibot_slam", *args)
    ros.wait_node("slam", "/robot1")
    got = []
    ros.node.create_subscription(OccupancyGrid, "/robot1/map", got.append, QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    play = subprocess.Popen([str(ROOT / "launch_scripts" / "bin" / "ros2"), "bag", "play", str(run_dir / "bag"),
                             "--topics", "/robot1/scan", "/robot1/odom", "--clock", "50", "--rate", "2",
                             "--delay", "3"], env=ros.env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    ros.wait_for(lambda: play.poll() is not None, timeout=m["sim_time_s"] / 2 + 30, what="bag play to finish")
    print(play.stdout.read()[-2000:])
    assert play.returncode == 0
    # The last map (SLAM re-renders every map_interval of its time).
    ros.wait_for(lambda: got and got[-1].header.stamp.sec >= maps[-1].header.stamp.sec - 1, timeout=10,
                 what="the rebuilt map up to the run's last")
    ros.spin(1.0)
    rebuilt = grid_classes(got[-1])
    both = set(recorded) & set(rebuilt)
    agree = sum(recorded[c] == rebuilt[c] for c in both) / max(len(both), 1)
    known = len(rebuilt) / max(len(recorded), 1)
    occ = [c for c in both if recorded[c] == 1]
    occ_agree = sum(rebuilt[c] == 1 for c in occ) / max(len(occ), 1)
    print(f"[bag replay] recorded map {len(recorded)} known cells, rebuilt {len(rebuilt)} ({known:.3f}); "
          f"agreement {agree:.4f} on {len(both)} cells, occupied {occ_agree:.4f} of {len(occ)}; "
          f"slam log tail: {output(slam)[-400:]}")
    assert 0.9 < known < 1.1 and agree > 0.97 and occ_agree > 0.85, (known, agree, occ_agree)


def test_sigint_stops_every_node_cleanly(tmp_path):
    run_dir = tmp_path / "run"
    la = Launcher("coop_localization", "--duration", "600", run_dir=run_dir)
    la.wait_for("nodes up", 90)
    pids = [n["pid"] for n in la.nodes()]
    time.sleep(2.0)
    la.p.send_signal(signal.SIGINT)
    code = la.wait(60)
    print(la.output)
    assert code == 130   # interrupted (the documented choice), after a clean stop and the report
    assert not leftover_processes(run_dir)
    for pid in pids:
        assert not Path(f"/proc/{pid}").exists(), pid
    nodes = la.nodes()
    assert all(n["stopped_by"] == "sigint" and n["exit_code"] == 0 for n in nodes), nodes
    m = strict_json(run_dir / "metrics.json")
    assert m["status"] == "interrupted" and m["end_reason"] == "SIGINT"
    assert m["recording"]["messages"] > 100


@pytest.mark.parametrize("case", ["unknown scenario", "unknown option", "not YAML", "missing file",
                                  "no ros__parameters", "bad robot", "two authorities"])
def test_bad_usage_is_a_clear_error_with_status_2(case, tmp_path):
    f = tmp_path / "p.yaml"
    scenario, content, message = {
        "unknown scenario": ("nosuch", None, "unknown scenario 'nosuch'"),
        "unknown option": ("rtls", "launch: {durration: 3}\n", "unknown launch option 'durration'"),
        "not YAML": ("rtls", "launch: [\n", "is not valid YAML"),
        "missing file": ("rtls", None, "cannot read params file"),
        "no ros__parameters": ("rtls", "/sim:\n  world: lab\n", "must be a mapping with a ros__parameters key"),
        "bad robot": ("rtls", "launch: {robots: [{x: 1}]}\n", "robots[0] must be a mapping with name"),
        "two authorities": ("explore", "/**/localizer:\n  ros__parameters:\n    tf_authority: rtls\n",
                            "more than one map -> odom authority"),
    }[case]
    args = [scenario]
    if content is not None:
        f.write_text(content)
    if case != "unknown scenario":
        args += ["--params", f]
    r = subprocess.run([sys.executable, str(LAUNCH), *map(str, args), "--run-dir", str(tmp_path / "run"),
                        "--domain", str(next_domain())], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stdout + r.stderr
    assert message in r.stderr, r.stderr
    assert not (tmp_path / "run").exists()   # nothing started, no run folder


def test_a_node_refusing_its_parameters_is_a_usage_error(tmp_path):
    (tmp_path / "p.yaml").write_text("/sim:\n  ros__parameters:\n    lockstep_timeout: -1.0\n")
    la = Launcher("rtls", "--params", tmp_path / "p.yaml", "--no-record", run_dir=tmp_path / "run")
    assert la.wait(60) == 2, la.output
    assert "/sim (multibot_sim" in la.output and "lockstep_timeout" in la.output and "exit status 2" in la.output
    assert not leftover_processes(tmp_path / "run")


def test_the_main_scenario_slam_models_the_simulators_odometry_noise(tmp_path):
    """A params file that makes the simulator's odometry noisier makes every SLAM node model
    that noise (a SLAM trusting the wheels more than they deserve refuses true closures),
    unless a section gives the SLAM its own."""
    sys.path.insert(0, str(ROOT / "launch_scripts"))
    from multibot_launch import scenario

    def slam_noise(yaml):
        (tmp_path / "p.yaml").write_text(yaml)
        sc = scenario.load("explore", params_file=tmp_path / "p.yaml", run_dir=tmp_path / "run")
        slams = [n for n in sc.nodes if n.binary == "multibot_slam"]
        assert len(slams) == len(sc.robots) >= 2
        return {(sc.param(n, "odom_translation_stddev_per_m", None), sc.param(n, "odom_rotation_stddev_per_45deg", None))
                for n in slams}

    sim = "/sim:\n  ros__parameters:\n    odom_translation_stddev_per_m: 0.12\n    odom_rotation_stddev_per_45deg: 3.0\n"
    assert slam_noise("launch:\n  duration: 10.0\n") == {(0.05, 1.0)}
    assert slam_noise(sim) == {(0.12, 3.0)}
    own = "/**/slam:\n  ros__parameters:\n    odom_translation_stddev_per_m: 0.07\n"
    assert slam_noise(sim + own) == {(0.07, 3.0)}


def test_the_main_scenario_coop_pf_starts_from_the_exact_spawn_poses(tmp_path):
    """The coop PF's prior is as narrow as the spawn poses are exact, and the observer's pose
    is its SLAM's; a params-file section still wins."""
    sys.path.insert(0, str(ROOT / "launch_scripts"))
    from multibot_launch import scenario

    def coop(yaml):
        (tmp_path / "p.yaml").write_text(yaml)
        sc = scenario.load("explore", params_file=tmp_path / "p.yaml", run_dir=tmp_path / "run")
        (n,) = [n for n in sc.nodes if n.binary == "multibot_coop_pf"]
        return tuple(sc.param(n, k, None) for k in ("initial_stddev_xy", "initial_stddev_yaw", "high_level_pose_topic"))

    assert coop("launch:\n  duration: 10.0\n") == (0.05, 0.02, "slam/pose")
    assert coop("/coop_pf:\n  ros__parameters:\n    initial_stddev_yaw: 0.3\n    high_level_pose_topic: rtls/pose\n") \
        == (0.05, 0.3, "rtls/pose")
