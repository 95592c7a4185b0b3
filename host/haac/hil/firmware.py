"""Start and stop the drive firmware process (build/host-gcc/haac-drive)."""

import os
import shlex
import signal
import subprocess
import time

from haac.drive import native
from haac.proto import frames
from haac.errors import HaacError


WATCHDOG_MS_MAX = 10000  # haac-drive --watchdog-ms: 1..10000


def lockstep_watchdog_ms(comm_timeout_wall, rate_hz):
    """The process watchdog for a drive whose wall-clock communication limit is comm_timeout_wall
    periods (lockstep): the same time, at least the drive's default 1 s, at most 10 s. With the
    default 1 s, a stall of the process that the lockstep limit allows (a TCG guest on a loaded
    host stops a process for a second or more) ends the drive at once: no torque, no fault frame."""
    return int(min(WATCHDOG_MS_MAX, max(1000, round(1000.0 * comm_timeout_wall / rate_hz))))


class FirmwareProcess:
    """``haac-drive`` on a CAN interface; ``wait_idle`` waits for its heartbeat.

    HAAC_DRIVE_BIN selects another build of the drive (e.g. the sanitizer
    build; haac.drive.native says where it is found otherwise),
    HAAC_DRIVE_WRAPPER a command prefix (e.g. valgrind ...)."""

    def __init__(self, iface, controller="haac", numeric="float", preset="paper", rate_hz=800, sync="sensor",
                 comm_timeout=10, comm_timeout_wall=None, model="arm2", extra=(), log_path=None, protocol=None,
                 node_id=None, store=None):
        exe = native.ensure(native.DRIVE_BIN)
        wrapper = shlex.split(os.environ.get("HAAC_DRIVE_WRAPPER", ""))
        # protocol (dbc | canopen), node_id and store (the parameter file) only when given: without them
        # the drive takes what its store holds, else its defaults
        chosen = [*(["--protocol", protocol] if protocol else []), *(["--node-id", str(node_id)] if node_id else []),
                  *(["--store", str(store)] if store else [])]
        self.cmd = [*wrapper, str(exe), "--can", iface, "--controller", controller, "--numeric", numeric,
                    "--preset", preset, "--rate", str(int(rate_hz)), "--sync", sync, "--comm-timeout",
                    str(comm_timeout), "--model", model, *chosen, "-v", *extra]
        if comm_timeout_wall:
            self.cmd[len(wrapper) + 1:len(wrapper) + 1] = ["--comm-timeout-wall", str(int(comm_timeout_wall)),
                                                           "--watchdog-ms", str(lockstep_watchdog_ms(comm_timeout_wall,
                                                                                                     rate_hz))]
        self.log_path = log_path
        self._log = open(log_path, "w") if log_path else subprocess.DEVNULL
        self.proc = subprocess.Popen(self.cmd, stdout=self._log, stderr=subprocess.STDOUT)

    def alive(self):
        """Whether the drive process is still running."""
        return self.proc.poll() is None

    def wait_idle(self, link, timeout_s=10.0):
        """Wait for a heartbeat with state Idle (decoded with the DBC)."""
        from haac.proto.codec import decode, load_db
        heartbeat = load_db().get_message_by_name("Heartbeat")
        idle = {str(name): int(value) for value, name in heartbeat.get_signal_by_name("State").choices.items()}["Idle"]
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if not self.alive():
                raise HaacError(f"the drive process exited with status {self.proc.returncode}")
            f = link.recv(0.1)  # node 1's identifiers (CanLink)
            if f and f[0] == frames.HEARTBEAT_ID and len(f[1]) == heartbeat.length and \
                    decode(heartbeat, f[1])["State"] == idle:
                return
        raise HaacError(f"no heartbeat from the drive within {timeout_s} s")

    def exit_text(self):
        """None while the process runs, else its exit status and the last line of its log."""
        if self.alive():
            return None
        last = "no output"
        if self.log_path:
            try:
                last = open(self.log_path, errors="replace").read().strip().splitlines()[-1]
            except (OSError, IndexError):
                pass
        return f"the drive process exited with status {self.proc.returncode}: {last}"

    def stop(self, timeout_s=5.0):
        """SIGTERM, then wait; returns the exit status."""
        if self.alive():
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self._log is not subprocess.DEVNULL:
            self._log.close()
        return self.proc.returncode

    def kill(self):
        """SIGKILL the drive process (a crash, for the process-level fault tests)."""
        if self.alive():
            self.proc.kill()
            self.proc.wait()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
        return False
