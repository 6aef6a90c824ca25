"""Bad input at the RTPS level (issue 17 item 7): a running node is sent, on every UDP port it
listens on, for a bounded time, garbage datagrams, truncated and inconsistent submessages,
and DATA_FRAGs of absurd claimed sizes from writers it never matched (user topics and the
stateless SPDP reader, with ever new writer GUIDs). It must keep running, keep its memory
bounded and keep delivering.

Before the fix (vendor/README.md) one DATA_FRAG claiming a 2 GiB sample made the reader
allocate and zero a 2 GiB reassembly buffer, 128 of them per forged writer GUID."""
import random
import socket
import struct
import subprocess
import time

from conftest import output

FUZZ_SECONDS = 4.0


def rss_mb(pid):
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


def udp_ports(pid):
    out = subprocess.run(["ss", "-H", "-u", "-a", "-n", "-p"], capture_output=True, text=True).stdout
    ports = []
    for line in out.splitlines():
        if f"pid={pid}," in line:
            addr = line.split()[3]
            ports.append(int(addr.rsplit(":", 1)[1]))
    return ports


def header(prefix):
    return b"RTPS" + bytes([2, 3, 1, 0x0f]) + prefix


def submessage(kind, flags, body):
    return bytes([kind, flags]) + struct.pack("<H", len(body)) + body


def data_frag(reader, writer, sn, frag_start, frag_size, sample_size, payload):
    body = struct.pack("<HH", 0, 28) + reader + writer + struct.pack("<iI", 0, sn) + \
        struct.pack("<IHHI", frag_start, 1, frag_size, sample_size) + payload
    return submessage(0x16, 0x01, body)


def bad_datagrams(rng):
    """One round of every kind of bad input."""
    user_reader, user_writer = bytes.fromhex("00000104"), bytes.fromhex("00007703")
    spdp_reader, spdp_writer = bytes.fromhex("000100c7"), bytes.fromhex("000100c2")
    prefix = rng.randbytes(12)
    out = [rng.randbytes(rng.randint(0, 1500)) for _ in range(5)]                  # garbage
    out.append(header(prefix))                                                       # header only
    out.append(header(prefix)[:10])                                                  # truncated header
    good = data_frag(user_reader, user_writer, 1, 1, 1024, 4096, rng.randbytes(1024))
    out.append(header(prefix) + good[:rng.randint(1, len(good) - 1)])               # truncated DATA_FRAG
    out.append(header(prefix) + bytes([0x15, 0x01]) + struct.pack("<H", 60000) + b"\0" * 16)  # length past the end
    for size in (0xFFFFFFFF, 1 << 31, 1 << 30, 100 << 20):                           # absurd claimed sizes
        for sn in range(1, 4):
            out.append(header(rng.randbytes(12)) +
                       data_frag(user_reader, user_writer, rng.randint(1, 1 << 30), 1, 1024, size, rng.randbytes(1024)))
            out.append(header(rng.randbytes(12)) +
                       data_frag(spdp_reader, spdp_writer, sn, 1, 1024, size, rng.randbytes(1024)))
    out.append(header(prefix) + data_frag(user_reader, user_writer, 5, 0, 0, 10, b""))   # zero fragment size
    out.append(header(prefix) + data_frag(user_reader, user_writer, 5, 1 << 30, 1024, 4096, b"x" * 1024))  # frag past end
    # ACKNACK with an absurd bitmap size, HEARTBEAT with first > last, GAP over a huge range.
    out.append(header(prefix) + submessage(0x06, 0x01, user_reader + user_writer + struct.pack("<iII", 0, 1, 0xFFFFFFFF)))
    out.append(header(prefix) + submessage(0x07, 0x01, user_reader + user_writer + struct.pack("<iIiIi", 0, 9, 0, 1, 1)))
    out.append(header(prefix) + submessage(0x08, 0x01, user_reader + user_writer + struct.pack("<iIiII", 0, 1, 0x7FFFFFFF, 0, 256)))
    out.append(header(prefix) + submessage(0x12, 0x01, user_reader + user_writer + struct.pack("<iIII", 0, 1, 1, 0xFFFFFFFF)))
    return out


def test_bad_rtps_input_neither_stops_nor_bloats_a_node(ros):
    from std_msgs.msg import Header
    p = ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/fz", "-p", "sample_period:=0.1")
    ros.wait_node("msg_probe", "/fz")
    got = []
    ros.node.create_subscription(Header, "/fz/probe/sample/std_msgs_Header", got.append, 10)
    ros.wait_for(lambda: len(got) >= 3, what="samples before the fuzzing")
    ports = udp_ports(p.pid)
    assert ports, "no UDP ports found for the node"
    before = rss_mb(p.pid)
    rng = random.Random(17)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sent = 0
    end = time.monotonic() + FUZZ_SECONDS
    while time.monotonic() < end:
        for dgram in bad_datagrams(rng):
            for port in ports:
                try:
                    sock.sendto(dgram[:65000], ("127.0.0.1", port))
                    sent += 1
                except OSError:
                    pass
        ros.spin(0.01)
    ros.spin(1.0)
    after = rss_mb(p.pid)
    print(f"{sent} bad datagrams to ports {ports} in {FUZZ_SECONDS:g} s; RSS {before:.0f} -> {after:.0f} MB")
    assert p.poll() is None, output(p)[-3000:]
    assert after - before < 150, f"RSS grew from {before:.0f} to {after:.0f} MB"
    n = len(got)
    ros.wait_for(lambda: len(got) >= n + 5, what="samples after the fuzzing")
    assert "panicked" not in output(p)
