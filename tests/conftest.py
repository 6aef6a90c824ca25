"""Fixtures for the system tests: each test gets its own ROS domain on loopback, an rclpy
context in it, and a launcher for the Rust node binaries (stopped with SIGINT afterwards)."""
import itertools
import os
import signal
import sys
import subprocess
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "launch_scripts"))
from multibot_launch import domains  # noqa: E402
from multibot_ros2 import spin as spinning  # noqa: E402
PROFILE = os.environ.get("MULTIBOT_PROFILE", "release")
# Latched topics (maps, plans, graphs): what the nodes publish them with.
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
BIN = ROOT / "target" / PROFILE

# Safe domain ids (0..101 and 215..232, clear of the kernel's ephemeral ports; see
# multibot_launch/domains.py), each claimed with a lock file held until its test ends, so
# that two test runs on one machine never share one (messages of another run would be seen
# as this run's).
_domains = itertools.count((os.getpid() * 17) % len(domains.SAFE))


# The test command runs these tests on two pytest-xdist workers (`-n 2 --dist loadgroup`),
# most of them waiting on discovery and replies with the CPU idle. A test marked `serial`
# (a whole team on both cores, or a figure measured against the wall clock) joins the
# "serial" group, which xdist runs on one worker, one test at a time: two of them side by
# side on a 2-core machine would slow each other into their time limits.
def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.get_closest_marker("serial"):
            item.add_marker(pytest.mark.xdist_group("serial"))


# Every kind of node, with the arguments it needs to start alone (namespace given by the test).
STACK = {
    "sim": ("multibot_sim", "-r", "__node:=sim"),
    "localizer": ("multibot_localizer",),
    "slam": ("multibot_slam",),
    "controller": ("multibot_controller",),
    "explorer": ("multibot_explorer",),
    "coop_pf": ("multibot_coop_pf", "-p", "low_level:=[robot2]", "-p", "high_level:=[robot1]"),
    "map_merge": ("multibot_map_merge", "-p", "robots:=[robot1, robot2]"),
}


def next_domain():
    return domains.claim(next(_domains))


def binary(name):
    path = BIN / name
    if not path.exists():
        pytest.fail(f"{path} is missing: run launch_scripts/setup.sh (or cargo build --release)")
    return str(path)


class Ros:
    """An rclpy node in the test's own domain, with helpers that spin while waiting."""

    def __init__(self, domain):
        self.domain = domain
        self.procs = []
        self._join()

    def _join(self):
        """A fresh rclpy context and node in the test's domain."""
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain)
        self.node = rclpy.create_node(f"test_{os.getpid()}_{self.domain}", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.clients = {}

    def _leave(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)

    def env(self, **extra):
        env = dict(os.environ)
        env.update(ROS_DOMAIN_ID=str(self.domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
        env.update({k: str(v) for k, v in extra.items()})
        return env

    def spin(self, seconds):
        spinning.spin_for(self.executor, seconds)

    def spin_once(self):
        """One callback, with the one timeout every spin here uses (multibot_ros2/spin.py)."""
        spinning.spin_once(self.executor)

    def wait_for(self, predicate, timeout=15.0, what="condition"):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            value = predicate()
            if value:
                return value
            spinning.spin_once(self.executor)
        raise AssertionError(f"timed out after {timeout} s waiting for {what}")

    def call(self, srv_type, name, request, timeout=10.0):
        """Calls a service once and waits for its answer. No retries: a request is never lost
        to the discovery race any more (issue 17: the servers' RustDDS readers ask a writer
        they have just matched for what it already sent), so a missing answer is a defect."""
        # One client per service, kept (a second call reuses the matched endpoints).
        key = (srv_type, name)
        if key not in self.clients:
            self.clients[key] = self.node.create_client(srv_type, name)
        client = self.clients[key]
        self.wait_for(client.service_is_ready, what=f"service {name}")
        fut = client.call_async(request)
        end = time.monotonic() + timeout
        while not fut.done() and time.monotonic() < end:
            spinning.spin_once(self.executor)
        if not fut.done():
            client.remove_pending_request(fut)
            raise AssertionError(f"no response from {name} within {timeout} s")
        return fut.result()

    def start(self, name, *args, env=None):
        """Starts a node binary; its stderr is kept for assertions."""
        log = open(Path(os.environ.get("PYTEST_TMP", "/tmp")) / f"{name}-{self.domain}-{len(self.procs)}.log", "w+")
        p = subprocess.Popen([binary(name), *args], env=self.env(**(env or {})), stdout=log,
                             stderr=subprocess.STDOUT, start_new_session=True)
        p.log = log
        self.procs.append(p)
        return p

    def _fresh_view(self):
        r = subprocess.run([sys.executable, str(ROOT / "launch_scripts" / "ros2.py"), "node", "list"],
                           capture_output=True, text=True, env=self.env(), timeout=30)
        return r.stdout.split()

    def wait_node(self, name, namespace="/", timeout=20.0):
        """Waits until this test's rclpy node sees the node. No rejoining: until issue 17's
        fix the test's participant (started before the nodes) now and then never listed a
        Rust node that a fresh participant saw; a node it misses now is a defect, and the
        message says whether a fresh participant sees it."""
        seen = lambda: (name, namespace) in self.node.get_node_names_and_namespaces()
        fqn = f"{namespace.rstrip('/')}/{name}"
        try:
            return self.wait_for(seen, timeout, f"node {fqn}")
        except AssertionError:
            raise AssertionError(f"timed out after {timeout} s waiting for node {fqn}; this node sees "
                                 f"{self.node.get_node_names_and_namespaces()}; a fresh one sees "
                                 f"{self._fresh_view()}") from None

    def stop(self, p, sig=signal.SIGINT, timeout=10.0):
        if p.poll() is None:
            p.send_signal(sig)
            try:
                p.wait(timeout)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        return p.returncode

    def close(self):
        for p in self.procs:
            self.stop(p)
            p.log.close()
        self._leave()


def output(p):
    p.log.flush()
    p.log.seek(0)
    return p.log.read()


@pytest.fixture
def ros(tmp_path, monkeypatch):
    monkeypatch.setenv("PYTEST_TMP", str(tmp_path))
    r = Ros(next_domain())
    yield r
    r.close()
    # The next tests take the following ids (a counter), so giving this one back cannot
    # mix two tests' traffic; holding every one would run out after 119 tests.
    domains.release(r.domain)
