"""Scenarios: one launch script (`scenarios/NAME.py`, a `build(sc)` function adding nodes)
and one params YAML of overrides (`scenarios/NAME.yaml`) per scenario.

The YAML has two parts. `launch:` holds the launcher's options (duration, real-time factor,
world, robots, recording, ...; `COMMON_OPTIONS` below and the script's `OPTIONS`). Every other
top-level key is a ROS 2 params-file section (`/sim`, `/**/slam`, `robot1: {slam: ...}`, each
with `ros__parameters`), passed unchanged to every node with `--params-file`: the overrides
only, since the defaults live once, in each node's Rust `Default`. A user's `--params FILE`
has the same form and is merged over the scenario's (mappings key by key, other values
replaced). Values the launcher derives from the options (start poses, the robots' names,
the simulator's real-time factor, `use_sim_time`) go on the command line as `-p`, which beats
files: change them through the options (`launch: robots: ...`, `--rtf`)."""
import copy
import fnmatch
import importlib.util
import json
import math
import os
import shutil
import sys
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .files import write_atomic

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "launch_scripts" / "scenarios"
BIN = ROOT / "target" / os.environ.get("MULTIBOT_PROFILE", "release")
PACKAGE = Path(__file__).resolve().parent


class UsageError(Exception):
    """A bad scenario name, option, params file or missing binary: exit status 2."""


# The options every scenario has, with their defaults (a scenario's YAML sets its own).
COMMON_OPTIONS = {
    "description": "",
    # Simulated seconds from /clock until the scenario ends; 0: until Ctrl-C or the
    # scenario's end condition.
    "duration": 60.0,
    # The simulator's real_time_factor (simulated seconds per wall second; > 0 here: 0 would
    # lock-step the simulator to its slowest reliable subscriber, this recorder included).
    "rtf": 1.0,
    # An embedded world (office, cave, lab, arena) or a map_server YAML file.
    "world": "office",
    # Robots: name, start pose (x, y m, yaw rad), drive (kinematic or dynamic), high_level.
    "robots": [],
    "seed": 1,
    # Recording: topics matching `exclude` (fnmatch patterns on resolved names) are not
    # recorded; `subsample: {pattern: N}` keeps one message in N (`{"*/scan": 2}` records
    # scans at half their rate: a SLAM fed the replay then builds another map than the run's);
    # `storage`: mcap or sqlite3; `time`: the bag's time line, sim (default) or wall.
    "record": {"exclude": ["*/particles"], "subsample": {"/clock": 10}, "time": "sim"},
    # Evaluate pose errors (estimators against ground truth) for the robots.
    "evaluate_poses": True,
    # Progress line period (wall seconds).
    "progress_every": 5.0,
    # Wall seconds for every node to appear in the graph with its topics.
    "startup_timeout": 60.0,
    # Wall seconds between SIGINT and SIGKILL when stopping.
    "stop_timeout": 10.0,
    # Wall seconds without /clock advancing before the run is declared stuck.
    "stall_timeout": 30.0,
    # Respawn a node that dies (launch_ros / Nav2 `use_respawn`): after `respawn_delay` wall
    # seconds, at most `respawn_limit` times per node; the run goes on meanwhile. Off: one
    # death ends the run (exit 1). Nodes with saved state resume from it (SLAM: state_file).
    "respawn": False,
    "respawn_delay": 1.0,
    "respawn_limit": 3,
}
ROBOT_KEYS = {"name", "x", "y", "yaw", "drive", "high_level"}


@dataclass
class Robot:
    name: str
    x: float
    y: float
    yaw: float
    drive: str = "kinematic"
    high_level: bool = False


@dataclass
class NodeSpec:
    """One process of a scenario. `wait_topics` (resolved names) must appear among the node's
    publishers in the rclpy graph before it counts as up."""
    label: str                    # log file stem, e.g. robot1.slam
    command: list                 # argv
    fqn: str                      # the ROS node's fully qualified name
    wait_topics: list = field(default_factory=list)
    cli_params: dict = field(default_factory=dict)
    optional: bool = False
    sim_time: bool = True

    @property
    def binary(self):
        return Path(self.command[0]).name


def deep_merge(base, over):
    """`over` merged into a copy of `base`: mappings key by key, anything else replaced."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def read_yaml(path, what):
    try:
        text = Path(path).read_text()
    except OSError as e:
        raise UsageError(f"cannot read {what} {path}: {e.strerror}") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise UsageError(f"{what} {path} is not valid YAML: {e}") from None
    if doc is None:
        return {}
    if not isinstance(doc, dict):
        raise UsageError(f"{what} {path}: the top level must be a mapping (launch: and ROS params-file sections)")
    return doc


def param_sections(doc, where):
    """The ROS params-file sections of `doc` as [(node pattern, parameters)], checked as the
    nodes' glue reads them (every branch ends in a `ros__parameters` mapping)."""
    out = []

    def find(path, v):
        if not isinstance(v, dict):
            raise UsageError(f"{where}: '{path}' must be a mapping with a ros__parameters key")
        for k, sub in v.items():
            if not isinstance(k, str):
                raise UsageError(f"{where}: keys must be strings, got {k!r} under '{path or '/'}'")
            if k == "ros__parameters":
                if not isinstance(sub, dict):
                    raise UsageError(f"{where}: {path or '/'}: ros__parameters must be a mapping")
                out.append((path or "/", sub))
            else:
                find(f"{path.rstrip('/')}/{k.strip('/')}", sub)
    for k, v in doc.items():
        find(f"/{k.strip('/')}", v)
    return out


def pattern_matches(pattern, fqn):
    """The glue's node-key rule (`/robot1/sim`, `sim`, `/**`, `/**/sim`, `/*/sim`)."""
    p = [x for x in pattern.split("/") if x]
    n = [x for x in fqn.split("/") if x]

    def m(p, n):
        if not p:
            return not n
        if p[0] == "**":
            return m(p[1:], n) or (bool(n) and m(p, n[1:]))
        if n and (p[0] == "*" or p[0] == n[0]):
            return m(p[1:], n[1:])
        return False
    return m(p, n)


def flat(params, prefix=""):
    out = {}
    for k, v in params.items():
        name = f"{prefix}.{k}" if prefix else str(k)
        if isinstance(v, dict):
            out.update(flat(v, name))
        else:
            out[name] = v
    return out


def cli_value(v):
    """A `-p name:=value` value in YAML syntax (JSON is YAML; strings always quoted)."""
    if isinstance(v, float) and not math.isfinite(v):
        raise UsageError(f"non-finite parameter value {v}")
    return json.dumps(v)


def check_options(opts, defaults, where):
    for k, v in opts.items():
        if k not in defaults:
            raise UsageError(f"{where}: unknown launch option '{k}' (known: {', '.join(sorted(defaults))})")
        d = defaults[k]
        ok = (isinstance(v, (int, float)) and not isinstance(v, bool)) if isinstance(d, float) else \
            isinstance(v, type(d)) if d is not None else True
        if not ok:
            raise UsageError(f"{where}: launch option '{k}' must be {type(d).__name__}, got {v!r}")
    if opts.get("respawn_delay", 1.0) < 0 or opts.get("respawn_limit", 3) < 0:
        raise UsageError(f"{where}: respawn_delay and respawn_limit must be >= 0")
    if opts.get("duration", 0) < 0 or not opts.get("rtf", 1) > 0:
        raise UsageError(f"{where}: duration must be >= 0 and rtf > 0")
    rec = opts.get("record", {})
    if not set(rec) <= {"exclude", "subsample", "storage", "time"} \
            or rec.get("storage", "mcap") not in ("mcap", "sqlite3") or rec.get("time", "sim") not in ("sim", "wall") \
            or not isinstance(rec.get("exclude", []), list) or not isinstance(rec.get("subsample", {}), dict):
        raise UsageError(f"{where}: record takes exclude (a list of patterns), subsample ({{pattern: N}}), "
                         f"storage (mcap or sqlite3) and time (sim or wall); got {rec!r}")


def robots_from(opts, where):
    robots = []
    for i, r in enumerate(opts["robots"]):
        if not isinstance(r, dict) or "name" not in r or not (set(r) <= ROBOT_KEYS):
            raise UsageError(f"{where}: robots[{i}] must be a mapping with name, x, y, yaw (and drive, high_level); "
                             f"got {r!r}")
        try:
            rb = Robot(name=str(r["name"]), x=float(r.get("x", 0.0)), y=float(r.get("y", 0.0)),
                       yaw=float(r.get("yaw", 0.0)), drive=str(r.get("drive", "kinematic")),
                       high_level=bool(r.get("high_level", False)))
        except (TypeError, ValueError) as e:
            raise UsageError(f"{where}: robots[{i}]: {e}") from None
        if rb.drive not in ("kinematic", "dynamic"):
            raise UsageError(f"{where}: robots[{i}].drive must be kinematic or dynamic")
        robots.append(rb)
    if len({r.name for r in robots}) != len(robots):
        raise UsageError(f"{where}: robot names must be unique")
    return robots


def known_scenarios():
    return sorted(p.stem for p in SCENARIOS.glob("*.py") if not p.name.startswith("_"))


class Scenario:
    """What a scenario's `build(sc)` sees: `sc.options`, `sc.robots`, `sc.run_dir`, and the
    methods that add nodes (`node`, `sim`, `driver`), commands to run first (`pre`) and end
    conditions (`end_when`)."""

    def __init__(self, name, options, sections, run_dir, module):
        self.name = name
        self.options = options
        self.sections = sections          # [(pattern, params)] of the merged params file
        self.run_dir = Path(run_dir)
        self.params_file = self.run_dir / "params.yaml"
        self.robots = robots_from(options, f"scenario '{name}'")
        self.nodes = []
        self.skipped = []                 # (label, reason)
        self.pre_steps = []               # (label, argv)
        self.end_conditions = []          # callables(data) -> reason or None
        self.path = None                  # a path the robots follow (tracking), for the report
        self.module = module

    # --- building ----------------------------------------------------------------------
    def node(self, binary, name, ns="/", params=None, wait=(), optional=False, sim_time=True, rename=False,
             label=None, remaps=None):
        """Adds a node binary (target/release/BINARY) as node `name` in namespace `ns`,
        with `-p` overrides `params` and `-r FROM:=TO` `remaps`; `wait` are its published
        topics (relative to `ns`) that show it is up. `optional`: a missing binary is skipped
        with a warning."""
        ns = "/" + ns.strip("/") if ns.strip("/") else "/"
        fqn = f"{ns.rstrip('/')}/{name}"
        label = label or ".".join(x for x in fqn.split("/") if x)
        path = BIN / binary
        if not path.exists():
            found = shutil.which(binary)
            if found:
                path = Path(found)
            elif optional:
                self.skipped.append((label, f"binary {binary} not found in {BIN} or on PATH"))
                return None
            else:
                raise UsageError(f"node binary {BIN / binary} is missing: run launch_scripts/setup.sh "
                                 f"(or cargo build --release -p <its package>)")
        cli = dict(params or {})
        if sim_time:
            cli = {"use_sim_time": True, **cli}
        argv = [str(path), "--ros-args", "-r", f"__ns:={ns}"]
        if rename:
            argv += ["-r", f"__node:={name}"]
        for a, b in (remaps or {}).items():
            argv += ["-r", f"{a}:={b}"]
        argv += ["--params-file", str(self.params_file)]
        for k, v in cli.items():
            argv += ["-p", f"{k}:={cli_value(v)}"]
        wait = [self.resolve(t, ns) for t in wait]
        spec = NodeSpec(label=label, command=argv, fqn=fqn, wait_topics=wait, cli_params=cli,
                        optional=optional, sim_time=sim_time)
        self.nodes.append(spec)
        return spec

    @staticmethod
    def resolve(topic, ns):
        return topic if topic.startswith("/") else f"{ns.rstrip('/')}/{topic}"

    def sim(self, **params):
        """The simulator with the options' world, robots, poses, drives and real-time factor
        (plus `params`). It starts paused: the launcher resumes it (/sim/pause) once every
        node is up, so simulated time 0 is when the scenario starts for all of them."""
        r = self.robots
        w = str(self.options["world"])
        # A map_server YAML is a world file; anything else names an embedded world.
        p = {"world_file": str(Path(w).resolve())} if w.endswith(".yaml") else {"world": w}
        p.update({"seed": self.options["seed"], "real_time_factor": float(self.options["rtf"]), "paused": True})
        if r:
            p.update(robots=[x.name for x in r], robot_x=[x.x for x in r], robot_y=[x.y for x in r],
                     robot_yaw=[x.yaw for x in r], robot_drive=[x.drive for x in r],
                     high_level=[x.high_level for x in r])
        p.update(params)
        return self.node("multibot_sim", "sim", params=p, wait=["/clock"], sim_time=False)

    def driver(self, mode, robots, *args):
        """The launch package's driver node (`driver.py`): `circles` publishes cmd_vel for
        `robots`, `path` a latched plan for `robots[0]`; `args` follow on its command line."""
        argv = [sys.executable, str(PACKAGE / "driver.py"), mode, *robots, *map(str, args)]
        topic = "cmd_vel" if mode == "circles" else "plan"
        spec = NodeSpec(label=f"driver.{mode}", command=argv, fqn="/driver", sim_time=False,
                        wait_topics=[f"/{r}/{topic}" for r in (robots if mode == "circles" else robots[:1])])
        self.nodes.append(spec)
        return spec

    def pre(self, label, argv):
        """A command run to completion before the nodes start (log in logs/LABEL.log)."""
        self.pre_steps.append((label, [str(a) for a in argv]))

    def end_when(self, condition):
        """`condition(data)` -> a reason (the scenario is over) or None; checked twice a second."""
        self.end_conditions.append(condition)

    # --- effective parameters -----------------------------------------------------------
    def param(self, spec, name, default):
        """A node's effective value of `name`: -p beats exact sections beats wildcards."""
        return spec.cli_params.get(name, self.section_param(spec.fqn, name, default))

    def section_param(self, fqn, name, default):
        """The value of `name` the params-file sections give node `fqn` (exact sections
        beat wildcards), or `default` where none sets it."""
        value = default
        for wild in (True, False):
            for pattern, params in self.sections:
                if ("*" in pattern) == wild and pattern_matches(pattern, fqn):
                    value = flat(params).get(name, value)
        return value

    def unless_set(self, fqn, defaults):
        """The `defaults` (name -> value) that no params-file section sets for node `fqn`: a
        launch script's value for them yields to the user's sections."""
        return {k: v for k, v in defaults.items() if self.section_param(fqn, k, None) is None}

    def unmatched_sections(self):
        return [p for p, _ in self.sections if not any(pattern_matches(p, n.fqn) for n in self.nodes)]

    def tf_authorities(self):
        """{robot: [nodes publishing map -> robot/odom]} from the effective parameters
        (localizer `tf_authority` rtls/kf/none, SLAM and coop PF `tf_authority` true/false)."""
        out = {r.name: [] for r in self.robots}
        for n in self.nodes:
            ns = n.fqn.rsplit("/", 1)[0].strip("/")
            if n.binary == "multibot_localizer" and self.param(n, "tf_authority", "rtls") != "none":
                out.setdefault(ns, []).append(n.fqn)
            elif n.binary == "multibot_slam" and self.param(n, "tf_authority", True):
                out.setdefault(ns, []).append(n.fqn)
            elif n.binary == "multibot_coop_pf" and self.param(n, "tf_authority", True):
                for r in self.param(n, "low_level", ["robot2"]):
                    out.setdefault(r, []).append(n.fqn)
        return out

    def write_files(self):
        """params.yaml (the merged ROS sections the nodes read) and scenario.yaml (options)."""
        self.run_dir.mkdir(parents=True, exist_ok=True)
        (self.run_dir / "maps").mkdir(exist_ok=True)   # saved maps, and SLAM state files as they autosave
        doc = {}
        for pattern, params in self.sections:
            doc.setdefault(pattern, {"ros__parameters": {}})["ros__parameters"].update(copy.deepcopy(params))
        header = (f"# Node parameters of this run (scenario '{self.name}' merged with --params), as passed\n"
                  f"# to every node with --params-file; launcher-derived values are -p (see nodes.json).\n")
        write_atomic(self.params_file, header + (yaml.safe_dump(doc, sort_keys=False) if doc else "{}\n"))
        write_atomic(self.run_dir / "scenario.yaml", yaml.safe_dump(
            {"scenario": self.name, "launch": self.options}, sort_keys=False))


def load(name, params_file=None, overrides=None, run_dir=None):
    """The scenario `name` with the user's params file and command-line overrides merged in;
    its launch script has built the node list. Raises UsageError."""
    if name not in known_scenarios() or not (SCENARIOS / f"{name}.yaml").exists():
        raise UsageError(f"unknown scenario '{name}' (known: {', '.join(known_scenarios())})")
    spec = importlib.util.spec_from_file_location(f"scenario_{name}", SCENARIOS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    defaults = {**COMMON_OPTIONS, **getattr(module, "OPTIONS", {})}
    base = read_yaml(SCENARIOS / f"{name}.yaml", "scenario file")
    user = read_yaml(params_file, "params file") if params_file else {}
    for doc, where in ((base, f"scenario file {name}.yaml"), (user, f"params file {params_file}")):
        if not isinstance(doc.get("launch", {}), dict):
            raise UsageError(f"{where}: 'launch' must be a mapping of options")
        check_options(doc.get("launch", {}), defaults, where)
        param_sections({k: v for k, v in doc.items() if k != "launch"}, where)
    merged = deep_merge(base, user)
    options = deep_merge(defaults, merged.pop("launch", {}))
    for k, v in (overrides or {}).items():
        if v is not None:
            options[k] = v
    check_options(options, defaults, "options")
    sections = param_sections(merged, "parameters")
    sc = Scenario(name, options, sections, run_dir, module)
    module.build(sc)
    for label, reason in sc.skipped:
        print(f"[launch] WARNING: skipping {label}: {reason}", flush=True)
    bad = {r: n for r, n in sc.tf_authorities().items() if len(n) > 1}
    if bad:
        raise UsageError("more than one map -> odom authority: " +
                         "; ".join(f"{r}: {', '.join(n)}" for r, n in bad.items()) +
                         " (set tf_authority so that one node per robot publishes it)")
    for p in sc.unmatched_sections():
        print(f"[launch] WARNING: params section '{p}' matches no node of scenario '{name}'", flush=True)
    return sc


def matches_any(topic, patterns):
    return any(fnmatch.fnmatchcase(topic, p) for p in patterns)
