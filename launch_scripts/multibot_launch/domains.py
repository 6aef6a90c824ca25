"""ROS domain ids that are safe on Linux, and claiming one for a run.

A DDS participant of domain d listens on UDP ports 7400 + 250 d + 0..~250 (the RTPS port
mapping Fast DDS and RustDDS use). The kernel hands out ephemeral ports from
`net.ipv4.ip_local_port_range` (32768-60999 by default) to any socket on the machine, so in
domains 102..214 another program's socket can take a participant's port now and then: the
participant then moves to another id or fails to bind. Safe are 0..101 and 215..232 (232 is
the largest id whose ports fit below 65536); this is what ROS 2's own docs recommend.

Runs that share a machine claim their domain with a lock file (held while the process
lives, or until `release`), so that two test runs or benchmarks never see each other's
messages.
"""
import fcntl
import os
from pathlib import Path

# 0 stays out of the automatic choices: it is every ROS user's default domain.
SAFE = tuple(range(1, 102)) + tuple(range(215, 233))
LOCKS = Path(os.environ.get("MULTIBOT_DOMAIN_LOCKS", "/tmp/multibot-domains"))

_claims = {}   # domain -> the open, locked file
# Domains claimed by this process or a parent (children inherit it: a launcher started by a
# test runs in the test's domain).
HELD_VAR = "MULTIBOT_DOMAINS_HELD"


def _note_held(domain):
    held = [d for d in os.environ.get(HELD_VAR, "").split(",") if d]
    if str(domain) not in held:
        os.environ[HELD_VAR] = ",".join(held + [str(domain)])


def is_safe(domain):
    """Whether `domain` avoids the Linux ephemeral port range (0 counts as safe)."""
    return domain == 0 or domain in SAFE


def claim(start=None):
    """A safe domain id no other process on this machine has claimed, claimed until this
    process ends. The search starts at an offset from `start` (default: the process id)."""
    LOCKS.mkdir(parents=True, exist_ok=True)
    offset = (os.getpid() * 17 if start is None else start) % len(SAFE)
    for k in range(len(SAFE)):
        d = SAFE[(offset + k) % len(SAFE)]
        f = open(LOCKS / f"{d}.lock", "w")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        _claims[d] = f
        _note_held(d)
        return d
    raise RuntimeError(f"every safe ROS domain id ({len(SAFE)}) is claimed by a running process")


def hold(domain):
    """Claims `domain` for this process if no other process holds it; False if another does
    (another multibot run or test on this machine uses it). A domain a parent process
    claimed counts as this process's."""
    if str(domain) in os.environ.get(HELD_VAR, "").split(","):
        return True
    LOCKS.mkdir(parents=True, exist_ok=True)
    f = open(LOCKS / f"{domain}.lock", "w")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.close()
        return False
    _claims[domain] = f
    _note_held(domain)
    return True


def release(domain):
    """Gives back a domain this process claimed (a test or a benchmark run that ended: a
    session of 120 tests would otherwise hold every safe id). Nothing if it holds none."""
    f = _claims.pop(domain, None)
    if f is None:
        return
    try:
        fcntl.flock(f, fcntl.LOCK_UN)
    finally:
        f.close()
    held = [d for d in os.environ.get(HELD_VAR, "").split(",") if d and d != str(domain)]
    os.environ[HELD_VAR] = ",".join(held)


if __name__ == "__main__":
    # `python -m multibot_launch.domains`: prints a free safe domain (not kept claimed: the
    # launcher claims it again when it starts).
    os.environ.pop(HELD_VAR, None)
    print(claim())
