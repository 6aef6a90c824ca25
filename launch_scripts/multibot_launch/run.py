"""One run of a scenario: start, wait until up, supervise, end, stop, report.

Exit status: 0 the scenario ended (its duration in simulated seconds or its end condition);
1 a node died, did not come up, or simulated time stopped (the node, the reason and the tail
of its log are printed); 2 a usage error (unknown scenario, bad option or params file,
missing binary, or a node refusing its parameters at start-up); 130 (SIGINT) or 143
(SIGTERM): interrupted, after a clean stop and the report of what ran. A second Ctrl-C skips
the report and kills the nodes at once."""
import argparse
import json
import os
import resource
import signal
import sys
import time
from datetime import datetime
from pathlib import Path

from . import domains
from .files import write_atomic
from .scenario import ROOT, UsageError, known_scenarios, load
from .supervisor import Supervisor, describe_exit, tail

LOG = "[launch]"


def _logged_started(proc):
    """Whether a multibot node's log says it started (its participant and endpoints exist)."""
    try:
        with open(proc.log_path, "rb") as f:
            return b"started" in f.read(1 << 16)
    except OSError:
        return False
# Wall seconds before the launcher's participant rejoins the domain afresh while nodes are
# still missing from its graph. Kept as a safety net and counted (metrics.json
# launcher.rejoins, which the tests assert is 0): until issue 17's fix an rclpy participant
# that was already running now and then never listed a Rust node that started next to
# others (Fast DDS acknowledged one of its SEDP samples without taking it in; RustDDS now
# re-announces its endpoints 1 s and 3 s after each new participant).
# The clock starts when the node has logged "started" (its participant and endpoints exist),
# not when its process was spawned: on a loaded machine a node can take longer than this
# to come up, which is a slow start, not a discovery miss (a CI run counted one such rejoin).
REJOIN_AFTER = 5.0
# Wall seconds the launcher waits for its subscriptions to match the publishers the graph
# lists, before it starts the simulation.
MATCH_TIMEOUT = 10.0


def say(*parts):
    print(LOG, *parts, flush=True)


def parse(argv):
    ap = argparse.ArgumentParser(
        prog="launch.py", description="Scripted bringup of a multibot scenario (run `. launch_scripts/env.sh` "
        "first, or let launch.py re-run itself in the venv).",
        epilog=f"scenarios: {', '.join(known_scenarios())}. Exit status: 0 done, 1 a node died or the run failed, "
               "2 usage error, 130 interrupted (SIGINT; 143 SIGTERM).")
    ap.add_argument("scenario", nargs="?", default="explore", help="scenario name (default: explore)")
    ap.add_argument("--params", metavar="FILE.yaml", help="overrides: launch: options and ROS params-file sections")
    ap.add_argument("--run-dir", metavar="DIR", help="run folder (default runs/YYYYmmdd-HHMMSS-SCENARIO)")
    ap.add_argument("--duration", type=float, metavar="S", help="simulated seconds (0: until Ctrl-C or the end condition)")
    ap.add_argument("--rtf", type=float, metavar="X", help="the simulator's real-time factor (> 0)")
    ap.add_argument("--no-record", action="store_true", help="no rosbag2 recording")
    ap.add_argument("--domain", type=int, metavar="N", help="ROS_DOMAIN_ID (default: $ROS_DOMAIN_ID, else 0)")
    ap.add_argument("--view", action="store_true",
                    help="serve the run live over the Foxglove WebSocket protocol (see --view-port)")
    ap.add_argument("--view-port", type=int, default=8765, metavar="PORT",
                    help="the live view's port (default 8765; 0: any free port, printed)")
    ap.add_argument("--view-host", default="127.0.0.1", metavar="ADDR",
                    help="the live view's address (default 127.0.0.1: this machine only)")
    return ap.parse_args(argv)


class Interrupts:
    def __init__(self):
        self.signal = None
        self.count = 0

    def __call__(self, signum, _frame):
        self.count += 1
        self.signal = self.signal or signum
        if self.count == 1:
            say(f"{signal.Signals(signum).name}: stopping (again to kill at once)")


class Run:
    def __init__(self, args):
        self.args = args
        self.t0 = time.monotonic()
        self.status, self.end_reason, self.exit_code = "completed", "", 0
        self.maps = {}
        self.sim_wall = None
        self.up_s = None          # wall seconds from the launcher's start until every node was up
        self.rejoins = 0          # fresh participants the launcher needed to see every node
        self.explored_cache = {}  # report.explored_shares's, between samples
        self.unmatched_at_start = []   # observed topics not matched when the simulation started
        self.end_sim = None       # simulated time at the scenario's end

    def fail(self, reason, code=1):
        if self.status != "failed":
            self.status, self.end_reason, self.exit_code = "failed", reason, code

    # ------------------------------------------------------------------------------------
    def prepare(self):
        a = self.args
        domain = a.domain if a.domain is not None else int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
        if not 0 <= domain <= 232:
            raise UsageError(f"--domain {domain}: must be in 0..232")
        if not domains.is_safe(domain):
            say(f"warning: ROS domain {domain} uses UDP ports {7400 + 250 * domain}-{7649 + 250 * domain}, inside "
                "the kernel's ephemeral port range (32768-60999 by default), where another socket may take a "
                "participant's port; domains 0..101 and 215..232 are clear of it")
        if not domains.hold(domain):
            say(f"warning: ROS domain {domain} is in use by another multibot run or test on this machine: "
                "their messages will mix with this run's")
        self.domain = domain
        if a.scenario not in known_scenarios():
            raise UsageError(f"unknown scenario '{a.scenario}' (known: {', '.join(known_scenarios())})")
        run_dir = Path(a.run_dir) if a.run_dir else \
            ROOT / "runs" / f"{datetime.now():%Y%m%d-%H%M%S}-{a.scenario}"
        if run_dir.exists() and any(run_dir.iterdir()):
            raise UsageError(f"run folder {run_dir} exists and is not empty")
        self.run_dir = run_dir.resolve()
        overrides = {"duration": a.duration, "rtf": a.rtf}
        self.sc = load(a.scenario, a.params, overrides, self.run_dir)
        self.record = not a.no_record
        self.sc.write_files()
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
        env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        self.sup = Supervisor(self.run_dir / "logs", env)

    def write_nodes(self):
        write_atomic(self.run_dir / "nodes.json", json.dumps([p.info() for p in self.sup.procs], indent=2) + "\n")

    # ------------------------------------------------------------------------------------
    def execute(self, interrupts):
        sc, o = self.sc, self.sc.options
        say(f"scenario '{sc.name}': {o['description']}".rstrip(": "))
        say(f"ROS domain {self.domain}, run folder {self.run_dir}, {len(sc.nodes)} nodes, "
            f"{o['duration']:g} s simulated at rtf {o['rtf']:g}" + ("" if self.record else ", not recording"))
        for label, argv in sc.pre_steps:
            say(f"preparing: {label}: {' '.join(argv)}")
            code, log = self.sup.run_to_end(label, argv, timeout=600)
            if code != 0:
                self.fail(f"{label} failed ({code}); see {log}")
                say(f"ERROR: {label} failed ({code}); last lines of {log}:\n{tail(log)}")
                return
            if interrupts.count:
                self.status, self.end_reason = "interrupted", "interrupted while preparing"
                return
        # Imported before the nodes start (rclpy takes a second to import), here since usage
        # errors need no ROS.
        from .collect import RunData
        from .observer import Observer
        if self.record:
            from .record import Recorder
        for spec in sc.nodes:
            self.sup.start(spec)
        self.write_nodes()
        self.obs = Observer(self.domain)
        self.data = RunData(sc.robots, o["evaluate_poses"])
        self.data.subscribe(self.obs, game=getattr(sc.module, "GAME", False))
        self.view = None
        if self.args.view:
            from .view import LiveView
            try:
                self.view = LiveView(self.args.view_host, self.args.view_port)
            except Exception as e:  # noqa: BLE001 (the SDK's errors: port taken, bad address)
                say(f"WARNING: no live view: {e}")
            else:
                say(self.view.describe())
        self.recorder = None
        if self.record:
            self.recorder = Recorder(self.run_dir / "bag", o["record"].get("exclude", []),
                                     o["record"].get("subsample", {}), o["record"].get("storage", "mcap"),
                                     o["record"].get("time", "sim"))
        if self.wait_up(interrupts) and self.resume_sim():
            from multibot_msgs.srv import SaveMap
            for robot in self.slam_robots():
                self.obs.client(SaveMap, f"/{robot}/slam/save_map")
            self.supervise(interrupts)

    def resume_sim(self):
        """Resumes the simulator, which started paused (`/sim/pause` false)."""
        if not any(p.spec.binary == "multibot_sim" and p.spec.cli_params.get("paused") for p in self.sup.procs):
            return True
        from std_srvs.srv import SetBool
        r = self.obs.call(SetBool, "/sim/pause", SetBool.Request(data=False), timeout=15.0)
        if r is None or not r.success:
            self.fail(f"could not resume the simulator (/sim/pause: {r.message if r else 'no answer'})")
            say(f"ERROR: {self.end_reason}")
            return False
        say("simulation running")
        return True

    def check_dead(self, starting):
        o = self.sc.options
        for p in self.sup.dead():
            code = p.code
            if not starting and o["respawn"] and len(p.deaths) < o["respawn_limit"]:
                now = time.monotonic()
                if p.respawn_at is None:
                    t = f" at {self.data.sim_time:.1f} s simulated" if self.data.sim_time else ""
                    p.respawn_at = now + o["respawn_delay"]
                    say(f"WARNING: {p.spec.fqn} ({p.spec.binary}, pid {p.pid}) died{t}: {describe_exit(code)}; "
                        f"respawning in {o['respawn_delay']:g} s ({len(p.deaths) + 1} of {o['respawn_limit']}); "
                        f"last lines of {p.log_path}:\n{tail(p.log_path, 5)}")
                elif now >= p.respawn_at:
                    self.sup.respawn(p)
                    self.write_nodes()
                    say(f"respawned {p.spec.fqn} (pid {p.pid})")
                continue
            t = f" at {self.data.sim_time:.1f} s simulated" if getattr(self, "data", None) and self.data.sim_time else ""
            say(f"ERROR: {p.spec.fqn} ({p.spec.binary}, pid {p.pid}) died{t}: {describe_exit(code)}; "
                f"last lines of {p.log_path}:\n{tail(p.log_path)}")
            # A node refusing its parameters exits 2 at start-up: a usage error of this run.
            self.fail(f"node {p.spec.fqn} died: {describe_exit(code)}", 2 if (starting and code == 2) else 1)
            p.stopped_by = "died"
            return True
        return False

    def discover(self):
        """New topics for the recorder and the live view."""
        if self.recorder:
            self.recorder.discover(self.obs)
        if self.view:
            self.view.discover(self.obs)

    def wait_up(self, interrupts):
        o = self.sc.options
        pending = list(self.sup.procs)
        start = time.monotonic()
        rejoined = start
        up_since = {}
        next_check = 0.0
        while pending:
            self.obs.spin(0.1)
            if self.check_dead(True):
                return False
            if interrupts.count:
                self.status, self.end_reason = "interrupted", "interrupted while starting"
                return False
            now = time.monotonic()
            if now < next_check:
                continue
            next_check = now + 0.5
            seen = self.obs.nodes()
            pending = [p for p in pending if not (p.spec.fqn in seen and self.obs.publishes(p.spec.fqn, p.spec.wait_topics))]
            self.discover()
            waited = now - start
            for p in pending:
                if p not in up_since and (not p.spec.binary.startswith("multibot_") or _logged_started(p)):
                    up_since[p] = now
            # Missing from the graph although up for REJOIN_AFTER s (and since the last rejoin).
            missed = [p for p in pending if p in up_since and now - max(up_since[p], rejoined) > REJOIN_AFTER]
            if missed:
                say(f"still waiting for {', '.join(p.spec.fqn for p in missed)} after {waited:.0f} s "
                    f"(up for {REJOIN_AFTER:.0f} s and more): rejoining the domain with a fresh participant")
                self.obs.rejoin()
                self.rejoins += 1
                rejoined = now
            if pending and waited > o["startup_timeout"]:
                names = ", ".join(f"{p.spec.fqn} (topics {', '.join(p.spec.wait_topics) or '-'})" for p in pending)
                say(f"ERROR: not up after {o['startup_timeout']:g} s: {names}")
                for p in pending:
                    say(f"last lines of {p.log_path}:\n{tail(p.log_path)}")
                self.fail(f"not up after {o['startup_timeout']:g} s: {', '.join(p.spec.fqn for p in pending)}")
                return False
        self.up_s = time.monotonic() - self.t0
        say(f"all {len(self.sup.procs)} nodes up after {time.monotonic() - start:.1f} s")
        self.wait_matched(interrupts)
        return True

    def wait_matched(self, interrupts):
        """Before the simulation starts, waits (at most MATCH_TIMEOUT) until the launcher's
        subscriptions have matched every publisher the graph lists for them: what a
        publisher sends before the match is lost to the report (a robot's odometry matched
        10 s late once gave its dead-reckoning figure 8 samples of a 12 s run)."""
        end = time.monotonic() + MATCH_TIMEOUT
        # The simulator's ground truth and odometry of every robot: the pose figures need them
        # from the first step (a fresh participant may not list their publishers yet).
        required = set()
        if self.data.evaluate_poses and any(p.spec.binary == "multibot_sim" for p in self.sup.procs):
            required = {f"/{r}/{t}" for r in self.data.robots for t in ("odom", "ground_truth")}
        missing = self.obs.unmatched(required)
        while missing and time.monotonic() < end and not interrupts.count:
            self.obs.spin(0.1)
            missing = self.obs.unmatched(required)
        self.unmatched_at_start = missing
        if missing:
            say(f"WARNING: not matched after {MATCH_TIMEOUT:g} s: {', '.join(missing)} "
                "(their figures start when they match)")

    def supervise(self, interrupts):
        o, d = self.sc.options, self.data
        duration = float(o["duration"])
        now = time.monotonic()
        next_discover, next_check, next_progress = now + 1.0, now + 0.5, now + o["progress_every"]
        next_sample = now + 1.0   # the explored share between progress lines (time to 95 %)
        up_at = now
        last_progress = None
        while True:
            self.obs.spin(0.1)
            if self.check_dead(False):
                return
            if interrupts.count:
                self.status, self.end_reason = "interrupted", f"{signal.Signals(interrupts.signal).name}"
                self.exit_code = 128 + interrupts.signal
                return
            now = time.monotonic()
            if now >= next_discover:
                self.discover()
                next_discover = now + 1.0
            if now >= next_check:
                next_check = now + 0.1
                if duration and d.sim_time is not None and d.sim_time >= duration:
                    self.end_reason = f"{duration:g} s simulated"
                    return
                for cond in self.sc.end_conditions:
                    why = cond(d)
                    if why:
                        self.end_reason = why
                        return
                last = d.last_clock_advance or up_at
                if now - last > o["stall_timeout"]:
                    self.fail(f"simulated time did not advance for {o['stall_timeout']:g} s" if d.sim_time is not None
                              else f"no /clock within {o['stall_timeout']:g} s")
                    say(f"ERROR: {self.end_reason}")
                    return
            if now >= next_progress:
                next_progress = now + o["progress_every"]
                next_sample = now + 1.0
                last_progress = self.progress(last_progress)
            elif now >= next_sample:
                next_sample = now + 1.0
                self.sample_explored()

    def sample_explored(self):
        from .report import explored_shares
        team, per = explored_shares(self.data.world, self.data.maps, self.explored_cache)
        if team is not None and self.data.sim_time is not None:
            self.data.add_explored(self.data.sim_time, team, per)

    def progress(self, last):
        from .report import explored_shares
        d = self.data
        self.sup.sample_memory()
        now = time.monotonic()
        parts = []
        if d.sim_time is not None:
            dur = self.sc.options["duration"]
            parts.append(f"sim {d.sim_time:7.1f}" + (f"/{dur:g} s" if dur else " s"))
            if last:
                parts.append(f"rtf {(d.sim_time - last[1]) / max(now - last[0], 1e-9):4.2f}")
        team, per = explored_shares(d.world, d.maps, self.explored_cache)
        if team is not None:
            d.add_explored(d.sim_time or 0.0, team, per)
            parts.append(f"explored {100 * team:5.1f} %")
        if d.nav or d.collisions:
            parts.append(f"contacts {len(d.collisions)}")
        if d.game_seen:
            parts.append(f"trial {d.game_trial}")
        if self.recorder:
            parts.append(f"recorded {sum(self.recorder.counts().values())} msgs")
        say("  ".join(parts) or "waiting for /clock")
        return (now, d.sim_time or 0.0)

    # ------------------------------------------------------------------------------------
    def save_maps(self):
        """Asks each SLAM node for its map (slam/save_map); the latched `map` topic is the
        fallback. The ground-truth world is written beside them."""
        from multibot_msgs.srv import SaveMap
        maps_dir = self.run_dir / "maps"
        maps_dir.mkdir(exist_ok=True)
        t0 = time.monotonic()
        for robot in self.slam_robots():
            stem = maps_dir / robot   # the SLAM nodes' map_dir is maps_dir (scenarios/explore.py)
            r = self.obs.call(SaveMap, f"/{robot}/slam/save_map", SaveMap.Request(path=robot), timeout=5.0)
            if r is not None and r.success and stem.with_suffix(".yaml").exists():
                self.maps[robot] = {"yaml": str(stem.with_suffix(".yaml")), "from": "slam/save_map"}
            else:
                say(f"WARNING: {robot}/slam/save_map failed ({r.message if r else 'no answer'}); "
                    "writing the map from the map topic")
        if self.maps:
            say(f"{len(self.maps)} SLAM maps saved in {time.monotonic() - t0:.1f} s")

    def slam_robots(self):
        """Robots whose SLAM node is running."""
        return [p.spec.fqn.strip("/").split("/")[0] for p in self.sup.procs
                if p.spec.binary == "multibot_slam" and p.code is None]

    def write_fallback_maps(self):
        from .report import write_map
        maps_dir = self.run_dir / "maps"
        maps_dir.mkdir(exist_ok=True)
        for robot, msg in self.data.maps.items():
            if robot not in self.maps:
                write_map(msg, maps_dir / robot)
                self.maps[robot] = {"yaml": str(maps_dir / f"{robot}.yaml"), "from": "map topic"}
        if self.data.team_map is not None:
            write_map(self.data.team_map, maps_dir / "team")
            self.maps["team"] = {"yaml": str(maps_dir / "team.yaml"), "from": "/map (multibot_map_merge)"}
        if self.data.world is not None:
            write_map(self.data.world, maps_dir / "world")
            self.maps["world"] = {"yaml": str(maps_dir / "world.yaml"), "from": "/sim/world (ground truth)"}

    def finish(self, interrupts):
        """Maps, recording closed, nodes stopped, then the report."""
        started = hasattr(self, "obs")
        if started:
            from .report import explored_shares
            team, per = explored_shares(self.data.world, self.data.maps)
            if team is not None:
                self.data.add_explored(self.data.sim_time or 0.0, team, per)
            self.data.frozen = True   # the metrics describe the run up to its end
            self.end_wall = time.monotonic()
        if started and self.data.first_clock:
            # Wall and simulated time from the first /clock received to the end.
            self.sim_wall = (self.end_wall - self.data.first_clock[0], self.data.sim_time - self.data.first_clock[1])
        if started and interrupts.count < 2:
            self.save_maps()
        if started and self.recorder:
            self.recorder.close()
        if started and getattr(self, "view", None):
            self.view.close()
        if interrupts.count >= 2:
            self.sup.kill_all()
        else:
            killed = self.sup.stop_all(self.sc.options["stop_timeout"],
                                       on_wait=lambda: interrupts.count >= 2 and self.sup.kill_all())
            for label in killed:
                say(f"WARNING: {label} did not stop within {self.sc.options['stop_timeout']:g} s of SIGINT: killed")
            for p in self.sup.procs:
                if p.stopped_by == "sigint" and p.code not in (0, None):
                    say(f"WARNING: {p.spec.fqn} exited with {describe_exit(p.code)} after SIGINT; "
                        f"last lines of {p.log_path}:\n{tail(p.log_path, 5)}")
        self.write_nodes()
        if started:
            self.obs.close()
        if not started or interrupts.count >= 2:
            return
        self.report()

    def report(self):
        from . import report
        self.write_fallback_maps()
        rec = None
        if self.recorder:
            counts = self.recorder.counts()
            rec = {"path": str(self.recorder.path), "storage": self.recorder.storage, "messages": sum(counts.values()),
                   "topics": counts, "skipped": self.recorder.skipped}
        run = {"status": self.status, "end_reason": self.end_reason, "domain": self.domain,
               "wall_s": time.monotonic() - self.t0, "sim_wall_s": self.sim_wall and self.sim_wall[0],
               "sim_span_s": self.sim_wall and self.sim_wall[1], "startup_s": self.up_s,
               "stop_s": time.monotonic() - self.end_wall if hasattr(self, "end_wall") else None,
               "nodes": [p.info() for p in self.sup.procs], "maps": self.maps, "recording": rec}
        m = report.metrics(self.data, self.sc, run)
        own = resource.getrusage(resource.RUSAGE_SELF)
        m["launcher"] = {"cpu_s": round(own.ru_utime + own.ru_stime, 2), "peak_rss_mb": round(own.ru_maxrss / 1024, 1),
                         "unmatched_at_start": self.unmatched_at_start, "rejoins": self.rejoins,
                         "unreadable_messages": self.data.unreadable}
        try:
            m["plots"] = report.plots(self.data, self.sc, self.run_dir)
        except Exception as e:  # noqa: BLE001 (a plot must not lose the metrics)
            say(f"WARNING: plots failed: {e!r}")
            m["plots"] = []
        report.write_metrics(m, self.run_dir / "metrics.json")
        print(report.summary(m, self.run_dir), flush=True)


def main(argv=None):
    args = parse(argv)
    run = Run(args)
    try:
        run.prepare()
    except UsageError as e:
        print(f"launch.py: error: {e}", file=sys.stderr, flush=True)
        return 2
    interrupts = Interrupts()
    old = {s: signal.signal(s, interrupts) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        try:
            run.execute(interrupts)
        finally:
            run.finish(interrupts)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    if run.status == "failed":
        say(f"FAILED: {run.end_reason}")
        return run.exit_code
    if run.status == "interrupted":
        return 128 + (interrupts.signal or signal.SIGINT)
    return 0
