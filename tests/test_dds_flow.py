"""Large messages from a Rust node to rclpy through a stock receive buffer (issue 17).

Most Linux installs cap socket buffers at net.core.rmem_max = 212992 bytes, whatever Fast DDS
or RustDDS ask for. Here rclpy's Fast DDS profile asks for exactly that much (our loopback
profile with 212992-byte buffers), so the test holds the same on a tuned machine and a stock
one. Before the vendored RustDDS's flow control (a token bucket on bulk data) and its loopback
datagram budget, a 1 MB OccupancyGrid left as one burst of 1.3 KB datagrams that overflowed
such a buffer: 36 of 60 arrived at 10 Hz, with a median latency of 759 ms (bench.sh dds
--kernel-limits 212992), the lost fragments each waiting for a repair round of 2 KB.

The bench (launch_scripts/bench/dds.py) is the measurement; this checks two of its cases, with
bounds about four times the measured medians (development VM: 8.7 ms for 1 MB, 32 ms for 4 MB)
so that a loaded machine passes, and below what each defect gives: the release's 1.3 KB
datagrams and 2 KB repair rounds lose 1 MB messages and take 0.7 s for the rest; without the
pacing alone (MULTIBOT_DDS_BULK_RATE=0) a 4 MB message takes 343 ms (1 MB: 32 ms)."""
import sys
from pathlib import Path

import pytest

from conftest import ROOT, next_domain

sys.path.insert(0, str(ROOT / "launch_scripts" / "bench"))
import dds  # noqa: E402

STOCK = 212992
MB = 1024 * 1024


@pytest.fixture
def stock_profile(tmp_path):
    xml = (ROOT / "launch_scripts" / "fastdds_loopback.xml").read_text()
    assert xml.count("4194304") == 2, "the loopback profile's buffer sizes moved"
    path = tmp_path / "fastdds_stock_buffers.xml"
    path.write_text(xml.replace("4194304", str(STOCK)))
    return path


@pytest.mark.serial
@pytest.mark.parametrize("size,rate,count,p50_bound_ms", [(MB, 10, 30, 40.0), (4 * MB, 10, 12, 130.0)],
                         ids=["1MB-10Hz", "4MB-10Hz"])
def test_every_large_message_reaches_rclpy_through_a_stock_receive_buffer(stock_profile, size, rate, count,
                                                                          p50_bound_ms):
    if not Path(dds.RUST).exists():
        pytest.fail(f"{dds.RUST} is missing: run launch_scripts/setup.sh")
    r = dds.run_one("rust->rclpy", size, rate, count, 10, next_domain(),
                    {"FASTRTPS_DEFAULT_PROFILES_FILE": str(stock_profile)})
    assert "error" not in r, r
    print(f"{size} B at {rate} Hz: {r['received']}/{count}, p50 {r['p50']:.1f} ms, p99 {r['p99']:.1f} ms")
    assert r["received"] == count, r
    assert r["p50"] < p50_bound_ms, r
