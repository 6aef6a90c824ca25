"""The node processes: started with their stdout+stderr in logs/LABEL.log, each in its own
session (a terminal's Ctrl-C reaches the launcher only, which then stops them in order) and
with a parent-death signal (SIGTERM if the launcher itself dies), polled for unexpected
exits, sampled for peak memory, stopped with SIGINT, then SIGKILL after a timeout."""
import ctypes
import signal
import subprocess
import time
from pathlib import Path

_PR_SET_PDEATHSIG = 1
_libc = ctypes.CDLL(None, use_errno=True)


def _child_setup():
    # The child gets SIGTERM when the launcher's thread that started it dies (even by SIGKILL).
    _libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)


def describe_exit(code):
    if code is None:
        return "running"
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit status {code}"


def tail(path, lines=15):
    try:
        text = Path(path).read_text(errors="replace").rstrip("\n").splitlines()
    except OSError:
        return "(no log)"
    return "\n".join("    " + x for x in text[-lines:]) or "    (empty log)"


def vm_hwm_kb(pid):
    """Peak resident set size (VmHWM) of a live process, in kB; None when gone."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        return None
    return None


class Proc:
    def __init__(self, spec, popen, log_path):
        self.spec = spec
        self.popen = popen
        self.log_path = log_path
        self.started = time.monotonic()
        self.peak_rss_kb = 0
        self.stopped_by = None        # None (still running or died), "sigint", "sigkill"
        self.deaths = []              # how each earlier incarnation ended (respawned since)
        self.respawn_at = None        # wall time of the respawn due, while dead

    @property
    def pid(self):
        return self.popen.pid

    @property
    def code(self):
        return self.popen.poll()

    def info(self):
        return {"label": self.spec.label, "node": self.spec.fqn, "binary": self.spec.binary, "pid": self.pid,
                "command": self.spec.command, "log": str(self.log_path), "exit_code": self.popen.returncode,
                "exit": describe_exit(self.popen.returncode), "stopped_by": self.stopped_by,
                "peak_rss_mb": round(self.peak_rss_kb / 1024, 1), "respawns": len(self.deaths),
                "deaths": list(self.deaths)}


class Supervisor:
    def __init__(self, log_dir, env):
        self.log_dir = Path(log_dir)
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.env = env
        self.procs = []

    def run_to_end(self, label, argv, timeout):
        """A preparatory command, run to completion; returns (exit code, log path)."""
        log = self.log_dir / f"{label}.log"
        with open(log, "wb") as f:
            try:
                r = subprocess.run(argv, stdout=f, stderr=subprocess.STDOUT, env=self.env, timeout=timeout,
                                   start_new_session=True, preexec_fn=_child_setup)
                return r.returncode, log
            except subprocess.TimeoutExpired:
                return f"timed out after {timeout} s", log

    def start(self, spec):
        log = self.log_dir / f"{spec.label}.log"
        with open(log, "wb") as f:
            f.write(("$ " + " ".join(spec.command) + "\n").encode())
            f.flush()
            p = subprocess.Popen(spec.command, stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                 env=self.env, start_new_session=True, preexec_fn=_child_setup)
        proc = Proc(spec, p, log)
        self.procs.append(proc)
        return proc

    def respawn(self, proc):
        """Starts `proc`'s command again, its output appended to the same log."""
        proc.deaths.append(describe_exit(proc.popen.returncode))
        with open(proc.log_path, "ab") as f:
            f.write((f"\n[launch] respawn {len(proc.deaths)} after {proc.deaths[-1]}\n$ "
                     + " ".join(proc.spec.command) + "\n").encode())
            f.flush()
            proc.popen = subprocess.Popen(proc.spec.command, stdout=f, stderr=subprocess.STDOUT,
                                          stdin=subprocess.DEVNULL, env=self.env, start_new_session=True,
                                          preexec_fn=_child_setup)
        proc.started = time.monotonic()
        proc.respawn_at = None
        return proc

    def dead(self):
        """Processes that exited while they should be running."""
        return [p for p in self.procs if p.stopped_by is None and p.code is not None]

    def sample_memory(self):
        for p in self.procs:
            if p.code is None:
                kb = vm_hwm_kb(p.pid)
                if kb:
                    p.peak_rss_kb = max(p.peak_rss_kb, kb)

    def stop_all(self, timeout, on_wait=None):
        """SIGINT to every running process, wait up to `timeout` s (calling `on_wait()` in
        between), SIGKILL the rest. Returns the labels of the processes that had to be killed."""
        self.sample_memory()
        running = [p for p in self.procs if p.code is None]
        for p in running:
            p.stopped_by = "sigint"
            try:
                p.popen.send_signal(signal.SIGINT)
            except ProcessLookupError:
                pass
        for p in self.procs:
            if p.stopped_by is None:
                p.stopped_by = "already exited"
        deadline = time.monotonic() + timeout
        while any(p.code is None for p in running) and time.monotonic() < deadline:
            if on_wait:
                on_wait()
            time.sleep(0.05)
        killed = []
        for p in running:
            if p.code is None:
                p.stopped_by = "sigkill"
                killed.append(p.spec.label)
                p.popen.kill()
        for p in running:
            p.popen.wait()
        return killed

    def kill_all(self):
        """Immediate SIGKILL of everything still running (a second Ctrl-C)."""
        for p in self.procs:
            if p.code is None:
                p.stopped_by = p.stopped_by or "sigkill"
                p.popen.kill()
        for p in self.procs:
            p.popen.wait()
