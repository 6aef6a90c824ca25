"""Bad requests on every service of every node (issue 18): each node of the stack gets, on
each of its services (the six parameter services and the simulator's and SLAM's own), a
deterministic cycle of requests filled from the request type's own fields (NaN, inf and
huge numbers, integers at their type's limits, empty, 5000-character, absolute and `..`
strings, empty and long arrays), and `set_parameters` the node's own parameter names with
values of every type. Every request is answered (a refusal is an answer), no node stops or
panics, each still answers a plain request afterwards, and nothing is written outside the
test's directory."""
import sys
import time
from pathlib import Path

from conftest import ROOT, STACK, output
from fuzz import nasty

sys.path.insert(0, str(ROOT / "launch_scripts"))
from multibot_ros2 import interfaces  # noqa: E402

NS = "/fz"
REQUESTS = 8  # per service
STRINGS = ["", "x" * 5000, "../../multibot_fuzz", "/tmp/multibot_fuzz_outside", "robot1", "\u00e9\u2603",
           " ", "robot9", "a/b/c"]
INTS = {"int8": (-2**7, 2**7 - 1), "int16": (-2**15, 2**15 - 1), "int32": (-2**31, 2**31 - 1),
        "int64": (-2**63, 2**63 - 1), "uint8": (0, 2**8 - 1), "uint16": (0, 2**16 - 1),
        "uint32": (0, 2**32 - 1), "uint64": (0, 2**64 - 1), "char": (0, 255)}
PARAM_SERVICES = {"describe_parameters", "get_parameters", "get_parameter_types", "list_parameters",
                  "set_parameters", "set_parameters_atomically"}


def scalar(typ, k):
    """A value of primitive type `typ` (None if `typ` is a message type)."""
    if typ in ("double", "float", "float32", "float64"):
        return nasty(k)
    if typ in INTS:
        lo, hi = INTS[typ]
        return [0, hi, lo, 1, hi // 2, min(max(-1, lo), hi)][k % 6]
    if typ == "boolean":
        return bool(k % 2)
    if typ in ("octet", "byte"):
        return bytes([k % 256])
    if typ.startswith("string") or typ.startswith("wstring"):
        s = STRINGS[k % len(STRINGS)]
        if "<=" in typ:
            s = s[:int(typ.split("<=")[1])]
        return s
    return None


def element(typ, k):
    v = scalar(typ, k)
    if v is not None:
        return v
    pkg, name = typ.split("/")
    m = interfaces.interface_class(f"{pkg}/msg/{name}")()
    fill(m, k + 1)
    return m


def fill(msg, k):
    """Fills every field of `msg` from its type (deterministic in `k`)."""
    for i, (field, typ) in enumerate(msg.get_fields_and_field_types().items()):
        j = k + 3 * i
        if typ.startswith("sequence<"):
            inner = typ[len("sequence<"):-1].split(",")[0]
            count = [0, 1, 3, 0, 1000][j % 5]
            if scalar(inner, 0) is None:
                count = min(count, 3)  # nested messages: a few
            setattr(msg, field, [element(inner, j + n) for n in range(count)])
        elif typ.endswith("]"):
            inner, n = typ[:-1].split("[")
            setattr(msg, field, [element(inner, j + m) for m in range(int(n))])
        else:
            v = scalar(typ, j)
            if v is None:
                fill(getattr(msg, field), j + 1)
            else:
                setattr(msg, field, v)
    return msg


def parameter_values(names, k):
    """Parameters named as the node's own, with values of each type in turn."""
    from rcl_interfaces.msg import Parameter
    out = []
    for i, name in enumerate(names):
        p = Parameter(name=name)
        j = k + i
        p.value.type = [1, 2, 3, 4, 5, 6, 7, 8, 9, 0, 255][j % 11]
        p.value.bool_value = bool(j % 2)
        p.value.integer_value = [0, 2**63 - 1, -2**63, -1][j % 4]
        p.value.double_value = nasty(j)
        p.value.string_value = STRINGS[j % len(STRINGS)]
        p.value.double_array_value = [nasty(j + n) for n in range([0, 1, 1000][j % 3])]
        p.value.integer_array_value = [-1] * [0, 2, 1000][j % 3]
        p.value.string_array_value = STRINGS[: j % len(STRINGS)]
        p.value.bool_array_value = [True] * (j % 3)
        out.append(p)
    return out


def call(ros, client, request, timeout=10.0):
    fut = client.call_async(request)
    end = time.monotonic() + timeout
    while not fut.done() and time.monotonic() < end:
        ros.spin_once()
    return fut.result() if fut.done() else None


def test_every_service_survives_bad_requests(ros, tmp_path):
    places = (Path("/tmp"), tmp_path.parent, tmp_path.parent.parent)
    outside = [sorted(d.glob("multibot_fuzz*")) for d in places]
    procs = {}
    for name, (binary, *args) in STACK.items():
        procs[name] = ros.start(binary, "--ros-args", "-r", f"__ns:={NS}", *args,
                                "-p", f"map_dir:={tmp_path}" if name == "slam" else "use_sim_time:=false")
    from rcl_interfaces.srv import ListParameters
    calls, refused, slowest = 0, 0, (0.0, "")
    t_start = time.monotonic()
    for name in STACK:
        ros.wait_node(name, NS)
        services, end = [], time.monotonic() + 15.0
        while time.monotonic() < end:
            services = ros.node.get_service_names_and_types_by_node(name, NS)
            if PARAM_SERVICES <= {s.rsplit("/", 1)[-1] for s, _ in services}:
                break
            ros.spin(0.2)
        clients = {srv: (interfaces.interface_class(t), ros.node.create_client(interfaces.interface_class(t), srv))
                   for srv, (t,) in services}
        lister = next(c for s, (_, c) in clients.items() if s.endswith("/list_parameters"))
        ros.wait_for(lister.service_is_ready, what=f"{name}'s list_parameters")
        names = list(call(ros, lister, ListParameters.Request()).result.names)
        assert names, name
        for srv, (T, client) in clients.items():
            ros.wait_for(client.service_is_ready, what=f"service {srv}")
            for k in range(REQUESTS):
                if srv.rsplit("/", 1)[-1].startswith("set_parameters"):
                    req = T.Request(parameters=parameter_values(names[k % len(names):] + ["no_such", ""], k))
                else:
                    req = fill(T.Request(), k)
                t0 = time.monotonic()
                resp = call(ros, client, req)
                took = time.monotonic() - t0
                assert resp is not None, f"{srv} did not answer request {k} ({req!r:.300})"
                assert procs[name].poll() is None, f"{name} stopped on {srv} request {k}: {output(procs[name])[-2000:]}"
                calls += 1
                refused += getattr(resp, "success", True) is False
                slowest = max(slowest, (took, srv))
        # Still itself: a plain request answered.
        assert call(ros, lister, ListParameters.Request()).result.names, name
    for name, p in procs.items():
        assert p.poll() is None, f"{name} stopped: {output(p)[-2000:]}"
        assert "panicked" not in output(p), (name, output(p)[-2000:])
    # save_map / save_state names outside map_dir were refused: nothing written elsewhere.
    assert [sorted(d.glob("multibot_fuzz*")) for d in places] == outside
    print(f"{calls} bad requests on {len(STACK)} nodes in {time.monotonic() - t_start:.1f} s, all answered "
          f"({refused} refused with success false); slowest {slowest[0] * 1e3:.0f} ms ({slowest[1]})")
