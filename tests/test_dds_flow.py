"""Large messages from a Rust node to rclpy through a stock receive buffer (issue 17).

Most Linux installs cap socket buffers at net.core.rmem_max = 212992 bytes, whatever Fast DDS
or RustDDS ask for. Here the rclpy subscriber's Fast DDS has exactly that much: its own profile
(one UDP transport on 127.0.0.1 with 212992-byte buffers, localhost discovery, as rmw_fastrtps
sets up for ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, with the range set to SYSTEM_DEFAULT so
that rmw adds no transport of its own), so the test holds the same on a tuned machine and a
stock one. The Rust publisher runs as our nodes do (loopback only).

Before the vendored RustDDS's flow control, its loopback datagram budget and its repairs of
runs of fragments, a 1 MB OccupancyGrid left as one burst of 1.3 KB datagrams that overflowed
such a buffer: 36 of 60 arrived at 10 Hz, with a median latency of 759 ms (bench.sh dds
--kernel-limits 212992), the lost fragments each waiting for a repair round of 2 KB. With
256-byte fragments (one NACK_FRAG could then ask for 64 KB), a 4 MB map took a median 367 ms in
CI on 2026-12-25, where the receiver shares two cores with other tests. With 64000-byte
fragments it still took 286 ms beside a team test on the other pytest worker (32 ms alone, the
same build and machine): the receiver's share of the CPU, not the transport; so the test is
`exclusive` and runs after the parallel pass, alone.

The bench (launch_scripts/bench/dds.py) is the measurement; this checks two of its cases, with
bounds about four times the measured medians (development VM: 7.7 ms for 1 MB, 30 ms for 4 MB)
so that a loaded machine passes, and below what the defects above give."""
import sys
from pathlib import Path

import pytest

from conftest import ROOT, next_domain

sys.path.insert(0, str(ROOT / "launch_scripts" / "bench"))
import dds  # noqa: E402

STOCK = 212992
MB = 1024 * 1024


STOCK_PROFILE = f"""<?xml version="1.0" encoding="UTF-8" ?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>stock_udp</transport_id>
      <type>UDPv4</type>
      <sendBufferSize>{STOCK}</sendBufferSize>
      <receiveBufferSize>{STOCK}</receiveBufferSize>
      <maxInitialPeersRange>32</maxInitialPeersRange>
      <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="stock_buffers" is_default_profile="true">
    <rtps>
      <builtin>
        <initialPeersList><locator><udpv4><address>127.0.0.1</address></udpv4></locator></initialPeersList>
      </builtin>
      <userTransports><transport_id>stock_udp</transport_id></userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
"""


@pytest.fixture
def stock_profile(tmp_path):
    path = tmp_path / "fastdds_stock_buffers.xml"
    path.write_text(STOCK_PROFILE)
    return path


@pytest.mark.serial
@pytest.mark.exclusive
@pytest.mark.parametrize("size,rate,count,p50_bound_ms", [(MB, 10, 30, 40.0), (4 * MB, 10, 12, 130.0)],
                         ids=["1MB-10Hz", "4MB-10Hz"])
def test_every_large_message_reaches_rclpy_through_a_stock_receive_buffer(stock_profile, size, rate, count,
                                                                          p50_bound_ms):
    if not Path(dds.RUST).exists():
        pytest.fail(f"{dds.RUST} is missing: run launch_scripts/setup.sh")
    r = dds.run_one("rust->rclpy", size, rate, count, 10, next_domain(), {},
                    {"FASTRTPS_DEFAULT_PROFILES_FILE": str(stock_profile),
                     "ROS_AUTOMATIC_DISCOVERY_RANGE": "SYSTEM_DEFAULT"})
    assert "error" not in r, r
    print(f"{size} B at {rate} Hz: {r['received']}/{count}, p50 {r['p50']:.1f} ms, p99 {r['p99']:.1f} ms")
    assert r["received"] == count, r
    assert r["p50"] < p50_bound_ms, r

