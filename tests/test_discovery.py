"""Discovery between many participants started together on loopback (one ROS domain).

15 `multibot_discovery_probe` processes start at once next to the test's rclpy participant
(16 participants: DDS participant ids 0..15). Each probe publishes a latched topic every
0.5 s and subscribes to every other probe's; the rclpy node subscribes to all 15. Every
(reader, writer) pair must deliver, and the test checks that at least two probes took a DDS
participant id >= 12, the case that used to fail.

The failure (docs/known-issues.md, vendor/README.md): RustDDS announced SPDP over
loopback only to the well-known ports of participant ids 0..11 (plus participants it had
already heard from), so two Rust participants that both got an id >= 12 never heard from
each other and never matched, however long they ran.

Measured with this set-up (15 probes + the rclpy node, then with a 15 s window) on this
2-core machine under other load: before the fix (localhost SPDP slots 0..11) 10 of 10 runs
failed, 9 of them with exactly the 12 pairs among the four probes with ids >= 12 missing
(of 210), one with a probe that never exited; after it (all 120 ids) 0 of 10 runs failed,
and 0 of 4 after the second fix below. The window is now 20 s to cover one lost SPDP
announcement (10 s period; the reproduction once saw a pair take 10.2 s).

A probe that never exits is most likely the second failure: a deadlock in RustDDS
discovery (its DB lock held across a blocking notification, vendor/README.md) that freezes
a participant creating endpoints while discovery is busy. This test meets it only by chance
and then fails naming the stuck probe. The full reproduction is
`launch_scripts/bench/discovery.py`.
"""
import json
import sys
import time
from pathlib import Path

from geometry_msgs.msg import Point
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from conftest import STACK, output

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "launch_scripts" / "bench"))
import discovery  # noqa: E402  (the reproduction's helpers: ss parsing, participant ids)

PROBES = 15
DURATION = 20.0  # s; one lost SPDP announcement costs up to its 10 s period


def report(p):
    lines = [line for line in output(p).splitlines() if line.startswith("{")]
    assert lines, f"probe printed no report:\n{output(p)[-2000:]}"
    return json.loads(lines[-1])


@pytest.mark.serial
def test_every_pair_of_simultaneous_participants_delivers(ros):
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    heard = set()
    for j in range(PROBES):
        ros.node.create_subscription(Point, f"/disc/p{j}", lambda m: heard.add(int(m.x)), latched)
    probes = [ros.start("multibot_discovery_probe", "--ros-args", "-r", f"__node:=probe{i}", "-p", f"id:={i}",
                        "-p", f"count:={PROBES}", "-p", f"duration:={DURATION}") for i in range(PROBES)]
    ros.spin(4.0)
    ports = discovery.udp_ports_by_pid()
    ids = {i: discovery.participant_id(ports.get(p.pid, ()), ros.domain) for i, p in enumerate(probes)}
    end = time.monotonic() + DURATION + 20.0
    while any(p.poll() is None for p in probes) and time.monotonic() < end:
        ros.spin(0.2)
    stuck = {i: output(p)[-1500:] for i, p in enumerate(probes) if p.poll() != 0}
    assert not stuck, f"probes still running or failed (exit status {[p.poll() for p in probes]}): {stuck}"
    missing = {i: report(p)["missing"] for i, p in enumerate(probes)}
    missing = {i: m for i, m in missing.items() if m}
    assert not missing, (f"probe -> probes it never heard from: {missing}; "
                         f"DDS participant ids: {ids}")
    assert heard == set(range(PROBES)), f"rclpy never heard from probes {set(range(PROBES)) - heard}"
    # The set-up exercised the case that failed: several participants with ids >= 12.
    if any(v is not None for v in ids.values()):
        assert sum(1 for v in ids.values() if v is not None and v >= 12) >= 2, ids


# conftest.STACK: the nodes of one robot's stack and the team nodes, seven Rust participants
# started at once next to the test's rclpy participant, which was running first (as the
# launcher's is).


@pytest.mark.serial
def test_a_running_rclpy_participant_lists_every_node_started_next_to_it(ros):
    """Issue 17's discovery miss. Measured 2026-12-23 with this set-up: Fast DDS
    acknowledged one of a new Rust participant's first SEDP samples (usually its
    ros_discovery_info writer) without its endpoint discovery taking it in, so the running
    rclpy participant never listed that node (capture: the sample acknowledged at the RTPS
    level; rclpy's graph without the writer), 2-5 of the 7 nodes missing after 25 s in 11 of
    12 runs, while a fresh participant listed all. RustDDS now re-announces its endpoints
    1 s and 3 s after each new participant: 0 of 8 runs with a node missing, the ones first
    missed listed after about 1.2 s. The 6 s window covers both re-announcements."""
    t0 = time.monotonic()
    for name, (binary, *args) in STACK.items():
        ros.start(binary, "--ros-args", "-r", "__ns:=/disc", *args)
    first = {}
    while time.monotonic() - t0 < 6.0 and len(first) < len(STACK):
        ros.spin(0.05)
        for n, ns in ros.node.get_node_names_and_namespaces():
            if ns == "/disc":
                first.setdefault(n, round(time.monotonic() - t0, 2))
    print(f"listed after (s): {first}")
    missing = sorted(set(STACK) - set(first))
    assert not missing, (f"the running participant never listed {missing} (listed: {first}); a fresh one "
                         f"lists {ros._fresh_view()}")
