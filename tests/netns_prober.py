"""Run inside a network namespace by test_isolation.py: plays a DDS participant on the far end
of a veth pair. It announces itself (SPDP) to the node's veth address on every port a
participant of the domain could listen on, and reports every datagram it gets back within
the listening window, as JSON on stdout."""
import json
import os
import socket
import struct
import sys
import time

target, domain, own_ip, listen_s = sys.argv[1], int(sys.argv[2]), sys.argv[3], float(sys.argv[4])
PB, DG, PG = 7400, 250, 2
base = PB + DG * domain


def param(pid, value):
    value += b"\0" * (-len(value) % 4)
    return struct.pack("<HH", pid, len(value)) + value


def locator(ip, port):
    return struct.pack("<iI", 1, port) + b"\0" * 12 + socket.inet_aton(ip)


prefix = os.urandom(12)
# Our own (the prober's) ports: a metatraffic and a user socket, as a participant would have.
meta = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
meta.bind((own_ip, base + 10 + PG * 50))
user = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
user.bind((own_ip, base + 11 + PG * 50))
payload = b"\x00\x03\x00\x00" + b"".join([
    param(0x0015, bytes([2, 3])),                                   # PID_PROTOCOL_VERSION
    param(0x0016, bytes([1, 0x0f])),                                # PID_VENDORID (as if Fast DDS)
    param(0x0050, prefix + b"\x00\x00\x01\xc1"),                    # PID_PARTICIPANT_GUID
    param(0x0032, locator(own_ip, meta.getsockname()[1])),          # PID_METATRAFFIC_UNICAST_LOCATOR
    param(0x0031, locator(own_ip, user.getsockname()[1])),          # PID_DEFAULT_UNICAST_LOCATOR
    param(0x0058, struct.pack("<I", 0x3f)),                         # PID_BUILTIN_ENDPOINT_SET
    param(0x0002, struct.pack("<iI", 20, 0)),                       # PID_PARTICIPANT_LEASE_DURATION
    struct.pack("<HH", 1, 0)])                                      # PID_SENTINEL
# DATA: extraFlags, octetsToInlineQos, readerId (SPDP reader), writerId (SPDP writer), seq 1.
data = struct.pack("<HH", 0, 16) + bytes.fromhex("000100c7") + bytes.fromhex("000100c2") + \
    struct.pack("<iI", 0, 1) + payload
msg = b"RTPS" + bytes([2, 3, 1, 0x0f]) + prefix + bytes([0x15, 0x05]) + struct.pack("<H", len(data)) + data
# Every participant id's SPDP (metatraffic) and user port, and the multicast ports.
ports = [base + 10 + PG * i for i in range(120)] + [base + 11 + PG * i for i in range(120)]
sent = 0
for s in (meta, user):
    s.setblocking(False)
for _round in range(3):
    for port in ports:
        try:
            meta.sendto(msg, (target, port))
            sent += 1
        except OSError:
            pass
    time.sleep(0.3)
got = []
end = time.monotonic() + listen_s
while time.monotonic() < end:
    for s in (meta, user):
        try:
            d, addr = s.recvfrom(65535)
            got.append({"from": f"{addr[0]}:{addr[1]}", "bytes": len(d), "rtps": d[:4] == b"RTPS"})
        except (BlockingIOError, ConnectionRefusedError):
            pass
    time.sleep(0.01)
print(json.dumps({"sent": sent, "got": got}))
