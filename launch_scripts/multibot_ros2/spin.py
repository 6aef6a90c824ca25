"""Spinning an rclpy executor without starving its later subscriptions.

rclpy's `Executor.spin_once` keeps the entities found ready by one wait (a generator) for the
next call only while it is called with the same arguments. A call with another timeout drops
them and waits afresh, and every wait serves the ready subscriptions in the order they were
created. A loop that shortens its last timeout to the deadline (`min(0.05, end - now)`) thus,
whenever its callbacks cannot keep up, serves only its first subscriptions: in CI the
launcher received not one message of robot3's ground truth and robot2's navigation status in
a 12 s run while robot1's topics came through (tests/test_observer.py reproduces it). Every
spin here uses one timeout, TIMEOUT, so one wait's ready subscriptions are all served before
the next wait."""
import time

TIMEOUT = 0.05


def spin_once(executor):
    """One callback (or a wait of at most TIMEOUT for one)."""
    executor.spin_once(timeout_sec=TIMEOUT)


def spin_for(executor, seconds):
    """Runs callbacks for `seconds` (and up to TIMEOUT more when idle at the end)."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=TIMEOUT)


def spin_until(executor, done, timeout):
    """Runs callbacks until `done()` is true or `timeout` seconds have passed; `done()`."""
    end = time.monotonic() + timeout
    while not done() and time.monotonic() < end:
        executor.spin_once(timeout_sec=TIMEOUT)
    return done()
