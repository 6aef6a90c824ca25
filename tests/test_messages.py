"""Every message type, standard and custom, round-trips rclpy -> Rust -> rclpy and
Rust -> rclpy with non-default values in every field (empty and large arrays included),
compared field by field; every service type answers; the Rust mirrors' declared fields
equal rclpy's own view of each type."""
import array
import importlib
import json
import subprocess

import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy

from conftest import binary

DESCRIBE = json.loads(subprocess.run([binary("multibot_msg_probe"), "--describe"], check=True,
                                     capture_output=True, text=True).stdout)
MESSAGES = sorted(DESCRIBE["messages"])
SERVICES = sorted(DESCRIBE["services"])


def msg_class(full_name):
    pkg, name = full_name.split("/")
    return getattr(importlib.import_module(pkg + ".msg"), name)


def srv_class(full_name):
    pkg, name = full_name.split("/")
    return getattr(importlib.import_module(pkg + ".srv"), name)


def to_plain(v):
    """rclpy message -> nested dicts and lists (what the probe's JSON looks like)."""
    if hasattr(v, "get_fields_and_field_types"):
        return {f: to_plain(getattr(v, f)) for f in v.get_fields_and_field_types()}
    if isinstance(v, (list, tuple, array.array, np.ndarray)):
        return [to_plain(x) for x in v]
    if isinstance(v, bytes):
        return list(v)
    if isinstance(v, np.generic):
        return v.item()
    return v


class Filler:
    """Non-default values for every field of an rclpy message, from its field types."""

    def __init__(self, seq_len):
        self.k = 0
        self.seq_len = seq_len

    def value(self, t):
        self.k += 1
        k = self.k
        if t.startswith("sequence<"):
            inner = t[len("sequence<"):-1]
            n = min(self.seq_len, 3) if "/" in inner else self.seq_len
            return [self.value(inner) for _ in range(n)]
        if t.endswith("]"):
            base, n = t[:-1].split("[")
            return [self.value(base) for _ in range(int(n))]
        if "/" in t:
            return self.fill(msg_class(t)())
        return {
            "boolean": k % 2 == 1, "int8": -(k % 100) - 1, "uint8": k % 200 + 1, "octet": bytes([k % 200 + 1]),
            "int16": -(k % 30000) - 3, "uint16": k % 60000 + 5, "int32": -k * 977 - 1,
            "uint32": k * 991 + 2, "int64": -k * 1_000_000_007, "uint64": k * 1_000_000_009,
            "float": k * 0.125 + 0.25, "double": -k * 0.375 - 0.5, "string": f"s{k}-ünï",
        }[t]

    def fill(self, msg):
        for field, t in msg.get_fields_and_field_types().items():
            setattr(msg, field, self.value(t))
        return msg


def reliable(depth=10):
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)


@pytest.fixture
def probe(ros):
    p = ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/rt", "-p", "sample_seq_len:=3")
    ros.wait_node("msg_probe", "/rt")
    return p


@pytest.mark.parametrize("full_name", MESSAGES)
def test_mirror_fields_equal_rclpy(full_name):
    cls = msg_class(full_name)
    assert [tuple(f) for f in DESCRIBE["messages"][full_name]] == list(cls.get_fields_and_field_types().items())


@pytest.mark.parametrize("full_name", SERVICES)
def test_service_mirror_fields_equal_rclpy(full_name):
    cls = srv_class(full_name)
    d = DESCRIBE["services"][full_name]
    assert [tuple(f) for f in d["request"]] == list(cls.Request.get_fields_and_field_types().items())
    assert [tuple(f) for f in d["response"]] == list(cls.Response.get_fields_and_field_types().items())


def round_trip(ros, full_name, seq_len):
    cls = msg_class(full_name)
    suffix = full_name.replace("/", "_")
    got = []
    ros.node.create_subscription(cls, f"/rt/probe/echo/{suffix}", got.append, reliable())
    pub = ros.node.create_publisher(cls, f"/rt/probe/in/{suffix}", reliable())
    ros.wait_for(lambda: pub.get_subscription_count() > 0 and ros.node.count_publishers(f"/rt/probe/echo/{suffix}") > 0,
                 what=f"probe endpoints for {full_name}")
    sent = Filler(seq_len).fill(cls())
    pub.publish(sent)
    ros.wait_for(lambda: got, timeout=10, what=f"echo of {full_name}")
    assert to_plain(got[0]) == to_plain(sent)


def test_every_type_round_trips_rclpy_to_rust_and_back(ros, probe):
    for full_name in MESSAGES:
        round_trip(ros, full_name, seq_len=3)


def test_empty_arrays_round_trip(ros, probe):
    for full_name in MESSAGES:
        round_trip(ros, full_name, seq_len=0)


@pytest.mark.parametrize("full_name,n", [("nav_msgs/OccupancyGrid", 1_000_000), ("sensor_msgs/LaserScan", 100_000),
                                         ("std_msgs/Float64MultiArray", 125_000), ("sensor_msgs/JointState", 20_000)])
def test_large_arrays_round_trip(ros, probe, full_name, n):
    # 0.5 to 1 MB messages (a 1000 x 1000 map), fragmented by DDS.
    round_trip(ros, full_name, seq_len=n)


def test_rust_samples_arrive_intact_in_rclpy(ros, probe):
    expected = json.loads(subprocess.run([binary("multibot_msg_probe"), "--dump-samples", "3"], check=True,
                                         capture_output=True, text=True).stdout)
    got = {}
    for full_name in MESSAGES:
        suffix = full_name.replace("/", "_")
        ros.node.create_subscription(msg_class(full_name), f"/rt/probe/sample/{suffix}",
                                     lambda m, n=full_name: got.setdefault(n, m), reliable())
    ros.wait_for(lambda: len(got) == len(MESSAGES), timeout=30,
                 what=f"samples (missing: {sorted(set(MESSAGES) - set(got))})")
    for full_name in MESSAGES:
        assert to_plain(got[full_name]) == expected[full_name], full_name


def test_every_service_answers(ros, probe):
    for full_name in SERVICES:
        cls = srv_class(full_name)
        req = Filler(3).fill(cls.Request())
        resp = ros.call(cls, f"/rt/probe/srv/{full_name.replace('/', '_')}", req)
        if not hasattr(resp, "success"):  # std_srvs/Empty: an answer is all there is
            assert resp is not None
            continue
        assert resp.success is True, full_name
        assert json.loads(resp.message) == (to_plain(req) or {"structure_needs_at_least_one_member": 0}), full_name
