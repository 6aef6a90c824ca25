"""`ros2`: the subset of ros2cli our users run against a live system (ros2cli has no wheel
here), with ros2cli's syntax and output formats, on rclpy:

  node list | info NODE
  topic list [-t] | type T | info T [-v] | echo T [TYPE] [--once] [--field F] [--no-arr]
        [--no-str] [--full-length] [--qos-reliability R] [--qos-durability D] [--qos-depth N]
        | hz T [--window N] [--use-sim-time] | bw T [--window N] [--use-sim-time]
        | pub T TYPE [YAML] [--once | -r RATE | -t TIMES]
  service list [-t] | type S | call S TYPE [YAML]
  param list NODE | get NODE NAME | set NODE NAME VALUE | describe NODE NAME... | dump NODE
        | load NODE FILE [--no-use-wildcard]
  interface list [-m|-s] | show TYPE
  bag info BAG | play BAG [--rate R] [--clock HZ] [--topics T ...] [--delay S]
      | record [TOPIC ... | -a | -e REGEX] [-x REGEX] [-o DIR] [-s mcap|sqlite3] [--use-sim-time]
  launch multibot SCENARIO [ARGS...]     (our launcher, launch_scripts/launch.py)

Every service request is sent once (no retries). `. launch_scripts/env.sh` puts it on PATH."""
import argparse
import os
import subprocess
import sys
import time
from collections import deque
from pathlib import Path

import yaml

from . import convert, interfaces
from . import spin as spinning
from .qos import matching_policies

ROOT = Path(__file__).resolve().parent.parent.parent
WINDOW_DEFAULTS = {"hz": 10000, "bw": 100}  # ros2cli's, per verb
QOS_NAMES = {"reliability": {"reliable": "RELIABLE", "best_effort": "BEST_EFFORT"},
             "durability": {"volatile": "VOLATILE", "transient_local": "TRANSIENT_LOCAL"}}


class Cli:
    def __init__(self, settle=1.0):
        import rclpy
        self.rclpy = rclpy
        rclpy.init()
        self.node = rclpy.create_node(f"_ros2cli_{os.getpid()}")
        from rclpy.executors import SingleThreadedExecutor
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        spinning.spin_for(self.executor, settle)  # let discovery settle, as ros2cli's daemon would have

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown()

    # -- graph ----------------------------------------------------------------------------
    def topic_types(self, topic):
        for name, types in self.node.get_topic_names_and_types():
            if name == topic:
                return types
        return []

    def service_types(self, srv):
        for name, types in self.node.get_service_names_and_types():
            if name == srv:
                return types
        return []

    def spin_until(self, done, timeout):
        return spinning.spin_until(self.executor, done, timeout)

    def call(self, srv_type, name, request, timeout=10.0):
        client = self.node.create_client(srv_type, name)
        if not self.spin_until(client.service_is_ready, 5.0):
            raise SystemExit(f"service {name} not available")
        fut = client.call_async(request)
        if not self.spin_until(fut.done, timeout):
            raise SystemExit(f"no response from {name} within {timeout:g} s")
        return fut.result()


def hidden(name):
    """ros2cli hides names with a token starting with '_' (its own node, for one)."""
    return any(part.startswith("_") for part in name.split("/"))


def fqn(ns, name):
    return f"{ns.rstrip('/')}/{name}"


def split_node(name):
    ns, _, base = name.rpartition("/")
    return base, ns or "/"


def qos_text(q):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, ReliabilityPolicy

    def dur(d):  # rmw reports "infinite" as INT64_MAX ns or as DDS's infinite (2^31 - 1 s and ns)
        return "Infinite" if d.nanoseconds >= 0x7FFFFFFFFFFFFFFF or d.nanoseconds == 0x7FFFFFFF * 10**9 + 0x7FFFFFFF \
            else f"{d.nanoseconds} nanoseconds"
    return "\n".join([
        f"    History (Depth): {HistoryPolicy(q.history).name}" + (f" ({q.depth})" if q.depth else ""),
        f"    Reliability: {ReliabilityPolicy(q.reliability).name}",
        f"    Durability: {DurabilityPolicy(q.durability).name}",
        f"    Lifespan: {dur(q.lifespan)}", f"    Deadline: {dur(q.deadline)}",
        f"    Liveliness: {LivelinessPolicy(q.liveliness).name}",
        f"    Liveliness lease duration: {dur(q.liveliness_lease_duration)}"])


def sub_qos(cli, topic, a):
    """ros2cli's choice (`matching_policies`), unless --qos-* says otherwise."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    rel, dur = matching_policies(cli.node.get_publishers_info_by_topic(topic))
    if a.qos_reliability:
        rel = ReliabilityPolicy[QOS_NAMES["reliability"][a.qos_reliability]]
    if a.qos_durability:
        dur = DurabilityPolicy[QOS_NAMES["durability"][a.qos_durability]]
    return QoSProfile(depth=a.qos_depth, reliability=rel, durability=dur)


def resolve_type(cli, topic, given, wait=3.0):
    if given:
        return interfaces.interface_class(given)
    cli.spin_until(lambda: cli.topic_types(topic), wait)
    types = cli.topic_types(topic)
    if not types:
        raise SystemExit(f"could not determine the type for the passed topic {topic}")
    return interfaces.interface_class(types[0])


def param_value(v):
    from rcl_interfaces.msg import ParameterType as T
    return {T.PARAMETER_BOOL: v.bool_value, T.PARAMETER_INTEGER: v.integer_value,
            T.PARAMETER_DOUBLE: v.double_value, T.PARAMETER_STRING: v.string_value,
            T.PARAMETER_BYTE_ARRAY: list(v.byte_array_value),
            T.PARAMETER_BOOL_ARRAY: list(v.bool_array_value), T.PARAMETER_INTEGER_ARRAY: list(v.integer_array_value),
            T.PARAMETER_DOUBLE_ARRAY: list(v.double_array_value),
            T.PARAMETER_STRING_ARRAY: list(v.string_array_value)}.get(v.type)


TYPE_WORDS = {1: "Boolean", 2: "Integer", 3: "Double", 4: "String", 5: "Byte array", 6: "Boolean array",
              7: "Integer array", 8: "Double array", 9: "String array"}


# -- commands ---------------------------------------------------------------------------------
def node_cmd(cli, a):
    if a.verb == "list":
        for name, ns in sorted(cli.node.get_node_names_and_namespaces(), key=lambda x: fqn(x[1], x[0])):
            if not name.startswith("_ros2cli_"):
                print(fqn(ns, name))
    elif a.verb == "info":
        from rclpy.action import graph as action_graph
        name, ns = split_node(a.args[0])
        print(a.args[0])
        for title, fn in [("Subscribers", cli.node.get_subscriber_names_and_types_by_node),
                          ("Publishers", cli.node.get_publisher_names_and_types_by_node),
                          ("Service Servers", cli.node.get_service_names_and_types_by_node),
                          ("Service Clients", cli.node.get_client_names_and_types_by_node),
                          ("Action Servers", lambda n, s: action_graph.get_action_server_names_and_types_by_node(
                              cli.node, n, s)),
                          ("Action Clients", lambda n, s: action_graph.get_action_client_names_and_types_by_node(
                              cli.node, n, s))]:
            print(f"  {title}:")
            for t, types in sorted(fn(name, ns)):
                if "/_action/" not in t:   # an action's own topics and services (ros2cli hides them)
                    print(f"    {t}: {', '.join(types)}")
    else:
        raise SystemExit(f"unknown verb: node {a.verb}")


def list_or_type(cli, a, names_and_types, types_of, what):
    """`topic|service list [-t]` (hidden names left out) and `topic|service type NAME`."""
    if a.verb == "list":
        for name, types in sorted(names_and_types()):
            if not hidden(name):
                print(f"{name} [{', '.join(types)}]" if a.show_types else name)
        return
    cli.spin_until(lambda: types_of(a.args[0]), 3.0)
    types = types_of(a.args[0])
    if not types:
        raise SystemExit(f"Unknown {what} '{a.args[0]}'")
    print("\n".join(types))


def topic_cmd(cli, a):
    v = a.verb
    if v in ("list", "type"):
        list_or_type(cli, a, cli.node.get_topic_names_and_types, cli.topic_types, "topic")
    elif v == "info":
        topic = a.args[0]
        cli.spin_until(lambda: cli.topic_types(topic), 3.0)
        print(f"Type: {', '.join(cli.topic_types(topic)) or 'unknown'}")
        for title, infos in (("Publisher", cli.node.get_publishers_info_by_topic(topic)),
                             ("Subscription", cli.node.get_subscriptions_info_by_topic(topic))):
            infos = [i for i in infos if not i.node_name.startswith("_ros2cli_")]
            print(f"{title} count: {len(infos)}")
            if a.verbose:
                for i in infos:
                    print(f"\nNode name: {i.node_name}\nNode namespace: {i.node_namespace}\nTopic type: {i.topic_type}")
                    print(f"Endpoint type: {i.endpoint_type.name}\nGID: {'.'.join(f'{b:02x}' for b in i.endpoint_gid)}")
                    print("QoS profile:\n" + qos_text(i.qos_profile))
            print()
    elif v == "echo":
        topic = a.args[0]
        cls = resolve_type(cli, topic, a.args[1] if len(a.args) > 1 else None)
        truncate = None if a.full_length else a.truncate_length

        def cb(m):
            value = convert.pick_field(m, a.field) if a.field else m
            sys.stdout.write(convert.to_yaml(value, truncate, a.no_arr, a.no_str))
            sys.stdout.write("---\n")
            sys.stdout.flush()
            if a.once:
                raise SystemExit(0)
        cli.node.create_subscription(cls, topic, cb, sub_qos(cli, topic, a))
        cli.executor.spin()
    elif v == "hz":
        topic = a.args[0]
        cls = resolve_type(cli, topic, a.args[1] if len(a.args) > 1 else None)
        sim = a.use_sim_time or bool(cli.node.get_publishers_info_by_topic("/clock"))
        if sim:
            from rclpy.parameter import Parameter
            cli.node.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        clock = cli.node.get_clock()
        stamps = deque(maxlen=a.window or WINDOW_DEFAULTS["hz"])
        print(f"(rates in {'simulated time, /clock' if sim else 'wall time'})", flush=True)

        def cb(_m):
            stamps.append(clock.now().nanoseconds * 1e-9)
        cli.node.create_subscription(cls, topic, cb, sub_qos(cli, topic, a))
        next_print = time.monotonic() + 1.0
        while True:
            spinning.spin_once(cli.executor)
            if time.monotonic() >= next_print:
                next_print += 1.0
                if len(stamps) >= 2 and stamps[-1] > stamps[0]:
                    d = [b - c for c, b in zip(list(stamps)[:-1], list(stamps)[1:])]
                    mean = sum(d) / len(d)
                    sd = (sum((x - mean) ** 2 for x in d) / len(d)) ** 0.5
                    print(f"average rate: {1.0 / mean:.3f}\n\tmin: {min(d):.3f}s max: {max(d):.3f}s "
                          f"std dev: {sd:.5f}s window: {len(stamps)}", flush=True)
    elif v == "bw":
        topic_bw(cli, a)
    elif v == "pub":
        topic, type_name = a.args[0], a.args[1]
        cls = interfaces.interface_class(type_name)
        msg = convert.set_message_fields(cls(), yaml.safe_load(a.args[2]) if len(a.args) > 2 else None)
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        qos = QoSProfile(depth=a.qos_depth,
                         reliability=ReliabilityPolicy[QOS_NAMES["reliability"][a.qos_reliability or "reliable"]],
                         durability=DurabilityPolicy[QOS_NAMES["durability"][a.qos_durability or "volatile"]])
        pub = cli.node.create_publisher(cls, topic, qos)
        times = 1 if a.once else a.times
        # As ros2cli: wait for a subscriber to match before the first message (at most 1 s here).
        cli.spin_until(lambda: pub.get_subscription_count() > 0, 1.0)
        print(f"publisher: beginning loop\npublishing #1: {convert.to_yaml(msg, 128, flow_style=None).strip()}\n")
        sent = 0
        while times == 0 or sent < times:
            pub.publish(msg)
            sent += 1
            if times and sent >= times:
                break
            cli.spin_until(lambda: False, 1.0 / a.rate)
        cli.spin_until(lambda: False, 0.3)  # let reliable delivery finish
    else:
        raise SystemExit(f"unknown verb: topic {v}")


def bw_text(n):
    """ros2cli's units: B below 1000 B/s, else KB, else MB (decimal), for every figure of a line."""
    return lambda x: f"{x:.0f} B" if n < 1000 else f"{x / 1e3:.2f} KB" if n < 1e6 else f"{x / 1e6:.2f} MB"


def topic_bw(cli, a):
    """`topic bw T [--window N]`: serialized bytes (CDR, with its 4-byte encapsulation header) of the
    last N messages over the time since the first of them, printed every second as ros2cli does;
    wall time unless --use-sim-time (bandwidth is a network figure)."""
    topic = a.args[0]
    cls = resolve_type(cli, topic, a.args[1] if len(a.args) > 1 else None)
    if a.use_sim_time:
        from rclpy.parameter import Parameter
        cli.node.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
    clock = cli.node.get_clock()
    now = (lambda: clock.now().nanoseconds * 1e-9) if a.use_sim_time else time.monotonic
    window = WINDOW_DEFAULTS["bw"] if a.window is None else a.window
    if window <= 0:
        raise SystemExit("error: --window must be a positive integer")
    seen = deque(maxlen=window)  # (time, bytes)

    def cb(raw):
        seen.append((now(), len(raw)))
    from rclpy.qos import qos_profile_sensor_data  # as ros2cli: best effort matches every publisher
    cli.node.create_subscription(cls, topic, cb, qos_profile_sensor_data, raw=True)
    print(f"Subscribed to [{topic}]", flush=True)
    next_print = time.monotonic() + 1.0
    while True:
        spinning.spin_once(cli.executor)
        if time.monotonic() < next_print:
            continue
        next_print += 1.0
        if len(seen) < 2:
            continue
        span = now() - seen[0][0]
        if span <= 0:
            seen.clear()  # the clock went back (a sim reset): start again
            continue
        sizes = [b for _, b in seen]
        rate = sum(sizes) / span
        f = bw_text(rate)
        print(f"{f(rate)}/s from {len(sizes)} messages\n\tMessage size mean: {f(sum(sizes) / len(sizes))} "
              f"min: {f(min(sizes))} max: {f(max(sizes))}", flush=True)


def service_cmd(cli, a):
    v = a.verb
    if v in ("list", "type"):
        list_or_type(cli, a, cli.node.get_service_names_and_types, cli.service_types, "service")
    elif v == "call":
        name, type_name = a.args[0], a.args[1]
        srv = interfaces.interface_class(type_name)
        req = convert.set_message_fields(srv.Request(), yaml.safe_load(a.args[2]) if len(a.args) > 2 else None)
        print(f"requester: making request: {req!r}\n")  # ros2cli's format
        res = cli.call(srv, name, req)
        print(f"response:\n{res!r}\n")
    else:
        raise SystemExit(f"unknown verb: service {v}")


def param_cmd(cli, a):
    from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters
    v, target = a.verb, a.args[0]
    if v == "list":
        names = cli.call(ListParameters, f"{target}/list_parameters", ListParameters.Request()).result.names
        print(f"{target}:")
        for n in sorted(names):
            print(f"  {n}")
    elif v == "get":
        val = cli.call(GetParameters, f"{target}/get_parameters", GetParameters.Request(names=[a.args[1]])).values[0]
        if val.type == 0:
            raise SystemExit("Parameter not set")
        print(f"{TYPE_WORDS[val.type]} value is: {param_value(val)}")
    elif v == "set":
        from rcl_interfaces.msg import ParameterType as T
        from rclpy.parameter import Parameter
        value = yaml.safe_load(a.args[2])
        declared = cli.call(GetParameters, f"{target}/get_parameters", GetParameters.Request(names=[a.args[1]])).values[0]
        if declared.type == T.PARAMETER_DOUBLE and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)  # `gain 5` for a double parameter means 5.0
        p = Parameter(a.args[1], value=value).to_parameter_msg()
        r = cli.call(SetParameters, f"{target}/set_parameters", SetParameters.Request(parameters=[p])).results[0]
        print("Set parameter successful" if r.successful else f"Setting parameter failed: {r.reason}")
        if not r.successful:
            raise SystemExit(1)
    elif v == "describe":
        res = cli.call(DescribeParameters, f"{target}/describe_parameters",
                       DescribeParameters.Request(names=a.args[1:]))
        for d in res.descriptors:
            # (ros2cli's get_parameter_type_string: lower case here, unlike `param get`.)
            print(f"Parameter name: {d.name}\n  Type: {TYPE_WORDS.get(d.type, 'not set').lower()}")
            if d.description:
                print(f"  Description: {d.description}")
            if d.read_only or d.dynamic_typing or d.floating_point_range or d.integer_range \
                    or d.additional_constraints:
                print("  Constraints:")
            if d.read_only:
                print("    Read only: true")
            for r in d.floating_point_range:
                print(f"    Min value: {r.from_value}\n    Max value: {r.to_value}\n    Step: {r.step}")
            for r in d.integer_range:
                print(f"    Min value: {r.from_value}\n    Max value: {r.to_value}\n    Step: {r.step}")
            if d.additional_constraints:
                print(f"    {d.additional_constraints}")
    elif v == "load":
        param_load(cli, target, a.args[1] if len(a.args) > 1 else None, not a.no_use_wildcard)
    elif v == "dump":
        names = sorted(cli.call(ListParameters, f"{target}/list_parameters", ListParameters.Request()).result.names)
        values = cli.call(GetParameters, f"{target}/get_parameters", GetParameters.Request(names=names)).values
        params = {n: param_value(val) for n, val in zip(names, values)}
        node_key = target if target.startswith("/") else f"/{target}"
        sys.stdout.write(yaml.safe_dump({node_key: {"ros__parameters": params}}, default_flow_style=False))
    else:
        raise SystemExit(f"unknown verb: param {v}")


def param_load(cli, target, path, use_wildcard):
    """`param load NODE FILE [--no-use-wildcard]`: the node's section of a parameter file (the
    format `param dump` writes; the key with or without its leading slash; `/**` first unless
    --no-use-wildcard), set in one request, one line per parameter as ros2cli prints them."""
    from rcl_interfaces.msg import ParameterType as T
    from rcl_interfaces.srv import GetParameters, SetParameters
    from rclpy.parameter import parameter_dict_from_yaml_file
    if not path:
        raise SystemExit("usage: ros2 param load NODE FILE")
    try:
        keys = list(yaml.safe_load(Path(path).read_text()) or {})
    except OSError as e:
        raise SystemExit(f"cannot read {path}: {e.strerror}") from None
    except yaml.YAMLError as e:
        raise SystemExit(f"{path} is not YAML: {e}") from None
    node_keys = [k for k in (target, target.lstrip("/"), "/" + target.lstrip("/")) if k in keys][:1]
    if not node_keys and not (use_wildcard and "/**" in keys):
        raise SystemExit(f"Param file does not contain parameters for {target}, only for nodes: {keys}")
    try:
        params = parameter_dict_from_yaml_file(path, use_wildcard, node_keys) if node_keys \
            else parameter_dict_from_yaml_file(path, True, ["/**"])
    except (RuntimeError, AttributeError, TypeError) as e:
        raise SystemExit(f"{path}: {e}") from None
    names = list(params)
    declared = cli.call(GetParameters, f"{target}/get_parameters", GetParameters.Request(names=names)).values
    msgs = []
    for name, d in zip(names, declared):
        p = params[name]
        if d.type == T.PARAMETER_DOUBLE and p.value.type == T.PARAMETER_INTEGER:
            p.value.type, p.value.double_value = T.PARAMETER_DOUBLE, float(p.value.integer_value)
        msgs.append(p)
    results = cli.call(SetParameters, f"{target}/set_parameters", SetParameters.Request(parameters=msgs)).results
    failed = 0
    for name, r in zip(names, results):
        line = f"Set parameter {name} {'successful' if r.successful else 'failed'}" + (f": {r.reason}" if r.reason else "")
        print(line, file=sys.stdout if r.successful else sys.stderr)
        failed += not r.successful
    if failed:
        raise SystemExit(1)


def interface_cmd(a):
    if a.verb == "list":
        kinds = [k for k, on in (("msg", a.only_msgs), ("srv", a.only_srvs)) if on] or ["msg", "srv", "action"]
        for kind, title in (("msg", "Messages"), ("srv", "Services"), ("action", "Actions")):
            if kind in kinds:
                print(f"{title}:")
                for n in interfaces.listing(kind):
                    print(f"    {n}")
    elif a.verb == "show":
        try:
            print(interfaces.show(a.args[0]))
        except LookupError as e:
            raise SystemExit(str(e)) from None
    else:
        raise SystemExit(f"unknown verb: interface {a.verb}")


def bag_cmd(a):
    from . import bag
    if a.verb == "info":
        print(bag.info(a.args[0]))
        return
    if a.verb == "record":
        bag.record(a.args, all_topics=a.all, regex=a.regex, exclude_regex=a.exclude_regex, output=a.output,
                   storage=a.storage, use_sim_time=a.use_sim_time, include_hidden=a.include_hidden_topics)
        return
    if a.verb != "play":
        raise SystemExit(f"unknown verb: bag {a.verb}")
    cli = Cli(settle=0.2)
    try:
        counts = bag.play(cli.node, lambda s: cli.spin_until(lambda: False, s), a.args[0], rate=a.rate,
                          clock_hz=a.clock or 0.0, topics=a.topics, delay=a.delay)
        print(f"played {sum(counts.values())} messages on {len(counts)} topics")
    finally:
        cli.close()


def parser():
    ap = argparse.ArgumentParser(prog="ros2", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("group", choices=["node", "topic", "service", "param", "interface", "bag", "launch"])
    ap.add_argument("verb")
    ap.add_argument("args", nargs="*")
    ap.add_argument("-t", "--show-types", action="store_true", help="list: show the types")
    ap.add_argument("-v", "--verbose", action="store_true", help="topic info: endpoints and their QoS")
    ap.add_argument("--once", action="store_true", help="echo: one message; pub: publish once")
    ap.add_argument("--field", help="echo: only this field (a.b.c)")
    ap.add_argument("--no-arr", action="store_true", help="echo: arrays as their type and length")
    ap.add_argument("--no-str", action="store_true", help="echo: strings as their length")
    ap.add_argument("--full-length", "-f", action="store_true", help="echo: do not truncate arrays and strings")
    ap.add_argument("--truncate-length", "-l", type=int, default=128)
    ap.add_argument("--qos-reliability", choices=["reliable", "best_effort"])
    ap.add_argument("--qos-durability", choices=["volatile", "transient_local"])
    ap.add_argument("--qos-depth", type=int, default=10)
    ap.add_argument("--window", "-w", type=int, default=None,
                    help=f"hz: samples in the window (default {WINDOW_DEFAULTS['hz']}); "
                         f"bw: messages (default {WINDOW_DEFAULTS['bw']})")
    ap.add_argument("--no-use-wildcard", action="store_true", help="param load: leave out the '/**' section")
    ap.add_argument("--use-sim-time", action="store_true",
                    help="hz: measure in /clock time (default when /clock is published); bw, bag record: "
                         "in /clock time")
    ap.add_argument("-r", "--rate", type=float, default=1.0,
                    help="pub: messages per second; bag play: speed factor")
    ap.add_argument("--clock", type=float, nargs="?", const=40.0, default=None,
                    help="bag play: publish /clock at this rate (Hz, default 40)")
    ap.add_argument("--topics", nargs="+", help="bag play: only these topics")
    ap.add_argument("--delay", "-d", type=float, default=0.5,
                    help="bag play: seconds to wait for subscribers before the first message")
    ap.add_argument("--times", type=int, default=0, help="pub: publish this many times (0: until interrupted)")
    ap.add_argument("-a", "--all", action="store_true", help="bag record: every topic")
    ap.add_argument("-e", "--regex", help="bag record: topics this regular expression matches")
    ap.add_argument("-x", "--exclude-regex", help="bag record: leave out topics this matches")
    ap.add_argument("-o", "--output", help="bag record: the bag's folder (default rosbag2_DATE-TIME)")
    ap.add_argument("--storage", default="mcap", help="bag record (also -s): mcap (default) or sqlite3")
    ap.add_argument("--include-hidden-topics", action="store_true", help="bag record: hidden topics too")
    ap.add_argument("-m", "--only-msgs", action="store_true")
    ap.add_argument("-s", "--only-srvs", action="store_true")
    return ap


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["launch"]:  # ros2 launch multibot SCENARIO [args]: our launcher
        rest = argv[2:] if argv[1:2] == ["multibot"] else argv[1:]
        return subprocess.call([sys.executable, str(ROOT / "launch_scripts" / "launch.py"), *rest])
    if argv[:2] == ["bag", "record"]:  # -s is --storage there, --only-srvs for `interface list`
        argv = ["--storage" if x == "-s" else x for x in argv]
    a = parser().parse_intermixed_args(argv)
    if a.group == "interface":
        return interface_cmd(a)
    if a.group == "bag":
        return bag_cmd(a)
    cli = Cli()
    try:
        {"node": node_cmd, "topic": topic_cmd, "service": service_cmd, "param": param_cmd}[a.group](cli, a)
    except SystemExit as e:
        if e.code not in (None, 0):
            raise
    except KeyboardInterrupt:
        pass
    except Exception as e:  # noqa: BLE001
        from rclpy.executors import ExternalShutdownException
        if not isinstance(e, ExternalShutdownException):  # SIGINT/SIGTERM while spinning
            if isinstance(e, ValueError):
                raise SystemExit(f"error: {e}") from None
            raise
    finally:
        try:
            cli.close()
        except Exception:  # noqa: BLE001 (best effort at exit)
            pass
    return 0
