"""Each test has its own ROS domain, and DDS traffic stays on loopback: a node is invisible
from another domain, and (as root, where raw sockets can watch the other interfaces) not a
single DDS datagram of the test's domain appears on any non-loopback interface."""
import json
import os
import shutil
import socket
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import rclpy
from conftest import Ros, next_domain


def test_domains_are_isolated(ros):
    ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/iso", "-p", "sample_period:=0.0")
    ros.wait_node("msg_probe", "/iso")
    other = Ros(next_domain())
    try:
        other.spin(3.0)
        assert ("msg_probe", "/iso") not in other.node.get_node_names_and_namespaces()
    finally:
        other.close()


def non_loopback_interfaces():
    """Interfaces that are up (IFF_UP), other than loopback."""
    up = []
    for _, name in socket.if_nameindex():
        try:
            flags = int(open(f"/sys/class/net/{name}/flags").read(), 16)
        except OSError:
            continue
        if name != "lo" and flags & 0x1 and not flags & 0x8:  # IFF_UP, not IFF_LOOPBACK
            up.append(name)
    return up


class Sniffer(threading.Thread):
    """Counts UDP/IPv4 datagrams to or from the domain's RTPS ports on one interface."""

    def __init__(self, iface, ports):
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0800))
        self.sock.bind((iface, 0))
        self.sock.settimeout(0.2)
        self.ports = ports
        self.hits = []
        self.running = True

    def run(self):
        while self.running:
            try:
                frame = self.sock.recv(65535)
            except socket.timeout:
                continue
            except OSError:  # interface went down
                return
            ip = frame[14:]
            if len(ip) < 28 or ip[9] != 17:  # UDP only
                continue
            ihl = (ip[0] & 0x0F) * 4
            sport, dport = struct.unpack("!HH", ip[ihl:ihl + 4])
            if sport in self.ports or dport in self.ports or ip[16] == 239:
                self.hits.append((socket.inet_ntoa(ip[12:16]), sport, socket.inet_ntoa(ip[16:20]), dport))

    def stop(self):
        self.running = False
        self.join()
        self.sock.close()


@pytest.mark.skipif(os.geteuid() != 0, reason="raw sockets need root")
def test_no_dds_traffic_leaves_loopback(ros):
    ifaces = non_loopback_interfaces()
    if not ifaces:
        pytest.skip("no non-loopback interface to watch")
    base = 7400 + 250 * ros.domain
    sniffers = [Sniffer(i, set(range(base, base + 250))) for i in ifaces]
    for s in sniffers:
        s.start()
    try:
        ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/lo", "-p", "sample_period:=0.2")
        ros.wait_node("msg_probe", "/lo")
        from std_msgs.msg import Header
        got = []
        ros.node.create_subscription(Header, "/lo/probe/sample/std_msgs_Header", got.append, 10)
        ros.wait_for(lambda: len(got) >= 3, what="samples")
    finally:
        for s in sniffers:
            s.stop()
    leaks = [h for s in sniffers for h in s.hits]
    assert leaks == [], f"DDS datagrams on {ifaces}: {leaks[:5]}"


def sh(*cmd, check=True):
    return subprocess.run(list(cmd), capture_output=True, text=True, check=check)


@pytest.fixture
def veth_namespace():
    """A network namespace joined to this one by a veth pair (198.18.X.1 here, .2 there: the
    benchmarking range, never routed), removed afterwards; skipped where it cannot be made."""
    if os.geteuid() != 0 or shutil.which("ip") is None:
        pytest.skip("network namespaces need root and iproute2")
    tag = f"mb{os.getpid() % 100000}"
    net = 18 + os.getpid() % 2, 1 + os.getpid() % 250
    here, there = f"198.{net[0]}.{net[1]}.1", f"198.{net[0]}.{net[1]}.2"
    made = sh("ip", "netns", "add", tag, check=False)
    if made.returncode != 0:
        pytest.skip(f"cannot create a network namespace: {made.stderr.strip()}")
    try:
        sh("ip", "link", "add", f"{tag}h", "type", "veth", "peer", "name", f"{tag}n")
        sh("ip", "link", "set", f"{tag}n", "netns", tag)
        sh("ip", "addr", "add", f"{here}/30", "dev", f"{tag}h")
        sh("ip", "link", "set", f"{tag}h", "up")
        sh("ip", "netns", "exec", tag, "ip", "addr", "add", f"{there}/30", "dev", f"{tag}n")
        sh("ip", "netns", "exec", tag, "ip", "link", "set", f"{tag}n", "up")
        sh("ip", "netns", "exec", tag, "ip", "link", "set", "lo", "up")
        yield tag, here, there
    finally:
        sh("ip", "link", "del", f"{tag}h", check=False)
        sh("ip", "netns", "del", tag, check=False)


def test_a_loopback_node_does_not_answer_a_participant_on_another_interface(ros, veth_namespace):
    """Issue 17 item 5: with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST every RustDDS socket is
    bound to 127.0.0.1, so a DDS participant on another interface (here: in a namespace at the
    far end of a veth pair) reaches none of the node's ports and gets no answer, while the
    node runs on for rclpy. Before, the unicast sockets were bound to 0.0.0.0 and only the
    advertised addresses were filtered."""
    tag, here, there = veth_namespace
    p = ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/ns", "-p", "sample_period:=0.2")
    ros.wait_node("msg_probe", "/ns")
    pid = p.pid
    bound = sh("ss", "-H", "-u", "-a", "-n", "-p").stdout
    mine = [l.split()[3] for l in bound.splitlines() if f"pid={pid}," in l]
    assert mine and all(a.startswith("127.0.0.1:") for a in mine), f"the node's UDP sockets: {mine}"
    r = sh("ip", "netns", "exec", tag, sys.executable, str(Path(__file__).parent / "netns_prober.py"), here,
           str(ros.domain), there, "3")
    out = json.loads(r.stdout)
    assert out["sent"] > 0, out
    assert out["got"] == [], f"the node answered a participant outside loopback: {out['got'][:5]}"
    from std_msgs.msg import Header
    got = []
    ros.node.create_subscription(Header, "/ns/probe/sample/std_msgs_Header", got.append, 10)
    ros.wait_for(lambda: len(got) >= 3, what="samples over loopback after the probing")
    assert p.poll() is None
