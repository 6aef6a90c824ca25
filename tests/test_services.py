"""Every service of every node answers the first request of a fresh rclpy client, with no
retry (issue 17): the six parameter services of each node and the simulator's and SLAM's own
services, each called exactly once with a default request right after its client appears."""
import sys
import time

from conftest import ROOT, STACK, output

sys.path.insert(0, str(ROOT / "launch_scripts"))
from multibot_ros2 import interfaces  # noqa: E402

NS = "/svc"
NODES = STACK
PARAM_SERVICES = {"describe_parameters", "get_parameters", "get_parameter_types", "list_parameters",
                  "set_parameters", "set_parameters_atomically"}
# Services whose default request would change what the node does for the rest of the test.
SKIP = {"/sim/pause"}


def test_every_service_answers_its_first_request(ros, tmp_path):
    procs = {}
    for name, (binary, *args) in NODES.items():
        procs[name] = ros.start(binary, "--ros-args", "-r", f"__ns:={NS}", *args,
                                "-p", f"map_dir:={tmp_path}" if name == "slam" else "use_sim_time:=false")
    answered, slow, ready_s = [], [], []
    t_start = time.monotonic()
    for name in NODES:
        ros.wait_node(name, NS)
        services = []
        end = time.monotonic() + 15.0
        # A node's services appear in the graph a little after the node itself.
        while time.monotonic() < end:
            services = ros.node.get_service_names_and_types_by_node(name, NS)
            if PARAM_SERVICES <= {s.rsplit("/", 1)[-1] for s, _ in services}:
                break
            ros.spin(0.2)
        assert PARAM_SERVICES <= {s.rsplit("/", 1)[-1] for s, _ in services}, f"{name}: only {services}"
        for srv, (type_name,) in services:
            if srv in SKIP:
                continue
            T = interfaces.interface_class(type_name)
            client = ros.node.create_client(T, srv)  # fresh: one client per service
            tr = time.monotonic()
            ros.wait_for(client.service_is_ready, what=f"service {srv}")
            ready_s.append(time.monotonic() - tr)
            t0 = time.monotonic()
            fut = client.call_async(T.Request())
            end = t0 + 10.0
            while not fut.done() and time.monotonic() < end:
                ros.spin_once()
            took = time.monotonic() - t0
            assert fut.done(), f"{srv} ({type_name}) did not answer its first request in 10 s"
            answered.append((srv, took))
            if took > 1.0:
                slow.append((srv, round(took, 2)))
            ros.node.destroy_client(client)
    for name, p in procs.items():
        assert p.poll() is None, f"{name} stopped: {output(p)[-2000:]}"
    print(f"waiting for readiness {sum(ready_s):.1f} s in all (max {max(ready_s):.2f}); test {time.monotonic() - t_start:.1f} s")
    print(f"{len(answered)} services answered their first request; median "
          f"{sorted(t for _, t in answered)[len(answered) // 2] * 1e3:.1f} ms; slower than 1 s: {slow}")
    # Before the fix about one first request in six waited for Fast DDS's 3 s heartbeat; a
    # rare one still may (the client's writer and our reader matching in the same instant).
    assert len(slow) <= max(2, len(answered) // 20), slow
