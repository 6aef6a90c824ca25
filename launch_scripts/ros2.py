#!/usr/bin/env python3
"""A small stand-in for the `ros2` command (ros2cli has no wheel here), built on rclpy's graph
API: `node list`, `node info`, `topic list [-t]`, `topic echo`, `topic hz`, `service list [-t]`,
`param list|get|set`. Run inside the venv (`. launch_scripts/env.sh`)."""
import argparse
import importlib
import sys
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy


def make_node():
    rclpy.init()
    node = rclpy.create_node("_ros2_lite_%d" % int(time.time() * 1000 % 1e6))
    end = time.monotonic() + 1.5  # let discovery settle
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    return node


def msg_class(type_name):
    pkg, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


def fqn(ns, name):
    return f"{ns.rstrip('/')}/{name}"


def topic_type(node, topic):
    for name, types in node.get_topic_names_and_types():
        if name == topic:
            return types[0]
    sys.exit(f"topic {topic} not found")


def qos_for(node, topic):
    """Best-effort subscriptions see every publisher; transient-local ones get latched data."""
    pubs = node.get_publishers_info_by_topic(topic)
    durable = any(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in pubs)
    return QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT if not durable else ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if durable else DurabilityPolicy.VOLATILE)


def param_value(v):
    from rcl_interfaces.msg import ParameterType as T
    return {T.PARAMETER_BOOL: v.bool_value, T.PARAMETER_INTEGER: v.integer_value,
            T.PARAMETER_DOUBLE: v.double_value, T.PARAMETER_STRING: v.string_value,
            T.PARAMETER_BOOL_ARRAY: list(v.bool_array_value), T.PARAMETER_INTEGER_ARRAY: list(v.integer_array_value),
            T.PARAMETER_DOUBLE_ARRAY: list(v.double_array_value), T.PARAMETER_STRING_ARRAY: list(v.string_array_value),
            }.get(v.type, None)


def call(node, srv_type, name, req, timeout=10.0):
    """Calls a service once and waits for its answer (no retries: a repeated request would
    run a non-idempotent service such as /sim/step twice)."""
    client = node.create_client(srv_type, name)
    if not client.wait_for_service(timeout_sec=5.0):
        sys.exit(f"service {name} not available")
    fut = client.call_async(req)
    rclpy.spin_until_future_complete(node, fut, timeout_sec=timeout)
    if fut.result() is None:
        sys.exit(f"no response from {name} within {timeout} s")
    return fut.result()


def main():
    ap = argparse.ArgumentParser(prog="ros2.py", description=__doc__)
    ap.add_argument("group", choices=["node", "topic", "service", "param"])
    ap.add_argument("verb")
    ap.add_argument("args", nargs="*")
    ap.add_argument("-t", "--show-types", action="store_true")
    ap.add_argument("--once", action="store_true", help="topic echo: print one message and exit")
    a = ap.parse_args()
    node = make_node()
    g, v = a.group, a.verb
    if (g, v) == ("node", "list"):
        for name, ns in sorted(node.get_node_names_and_namespaces(), key=lambda x: fqn(x[1], x[0])):
            if not name.startswith("_ros2_lite"):
                print(fqn(ns, name))
    elif (g, v) == ("node", "info"):
        ns, _, name = a.args[0].rpartition("/")
        ns = ns or "/"
        for title, fn in [("Subscribers", node.get_subscriber_names_and_types_by_node),
                          ("Publishers", node.get_publisher_names_and_types_by_node),
                          ("Service Servers", node.get_service_names_and_types_by_node)]:
            print(f"  {title}:")
            for t, types in fn(name, ns):
                print(f"    {t}: {', '.join(types)}")
    elif (g, v) == ("topic", "list"):
        for name, types in sorted(node.get_topic_names_and_types()):
            print(f"{name} [{', '.join(types)}]" if a.show_types else name)
    elif (g, v) in (("topic", "echo"), ("topic", "hz")):
        topic = a.args[0]
        cls = msg_class(topic_type(node, topic))
        stamps = []

        def cb(m):
            stamps.append(time.monotonic())
            if v == "echo":
                print(m, flush=True)
                print("---", flush=True)
                if a.once:
                    raise SystemExit(0)
            elif len(stamps) >= 2 and len(stamps) % 10 == 0:
                w = stamps[-50:]
                print(f"average rate: {(len(w) - 1) / (w[-1] - w[0]):.3f} Hz", flush=True)
        node.create_subscription(cls, topic, cb, qos_for(node, topic))
        try:
            rclpy.spin(node)
        except (KeyboardInterrupt, SystemExit):
            pass
    elif (g, v) == ("service", "list"):
        for name, types in sorted(node.get_service_names_and_types()):
            print(f"{name} [{', '.join(types)}]" if a.show_types else name)
    elif g == "param":
        from rcl_interfaces.msg import Parameter
        from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters
        from rclpy.parameter import Parameter as RclpyParameter
        target = a.args[0]
        if v == "list":
            for n in sorted(call(node, ListParameters, f"{target}/list_parameters", ListParameters.Request()).result.names):
                print(f"  {n}")
        elif v == "get":
            val = call(node, GetParameters, f"{target}/get_parameters", GetParameters.Request(names=[a.args[1]])).values[0]
            print(param_value(val))
        elif v == "set":
            import yaml
            value = yaml.safe_load(a.args[2])
            from rcl_interfaces.msg import ParameterType as T
            declared = call(node, GetParameters, f"{target}/get_parameters", GetParameters.Request(names=[a.args[1]])).values[0]
            if declared.type == T.PARAMETER_DOUBLE and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)  # `gain 5` for a double parameter means 5.0
            p = RclpyParameter(a.args[1], value=value).to_parameter_msg()
            r = call(node, SetParameters, f"{target}/set_parameters", SetParameters.Request(parameters=[p])).results[0]
            print("Set parameter successful" if r.successful else f"Setting parameter failed: {r.reason}")
            sys.exit(0 if r.successful else 1)
        else:
            sys.exit(f"unknown: param {v}")
    else:
        sys.exit(f"unknown: {g} {v}")
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
