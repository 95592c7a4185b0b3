"""Start and stop the drive firmware process (build/host-gcc/haac-drive)."""

from __future__ import annotations

import os
import shlex
import signal
import subprocess
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import IO, TYPE_CHECKING, Literal

from haac.drive import native
from haac.proto import frames
from haac.errors import HaacError

if TYPE_CHECKING:
    from haac.link.base import Link


WATCHDOG_MS_MAX = 10000  # haac-drive --watchdog-ms: 1..10000


def lockstep_watchdog_ms(comm_timeout_wall: float, rate_hz: float) -> int:
    """The process watchdog for a drive whose wall-clock communication limit is comm_timeout_wall
    periods (lockstep): the same time, at least the drive's default 1 s, at most 10 s. With the
    default 1 s, a stall of the process that the lockstep limit allows (a TCG guest on a loaded
    host stops a process for a second or more) ends the drive at once: no torque, no fault frame.

    Parameters
    ----------
    comm_timeout_wall : float
        The drive's wall-clock communication limit, control periods.
    rate_hz : float
        The control rate, Hz.

    Returns
    -------
    int
        ``--watchdog-ms``, 1000..10000 ms.
    """
    return int(min(WATCHDOG_MS_MAX, max(1000, round(1000.0 * comm_timeout_wall / rate_hz))))


class FirmwareProcess:
    """``haac-drive`` on a CAN interface; ``wait_idle`` waits for its heartbeat.

    HAAC_DRIVE_BIN selects another build of the drive (e.g. the sanitizer
    build; haac.drive.native says where it is found otherwise),
    HAAC_DRIVE_WRAPPER a command prefix (e.g. valgrind ...).

    Parameters
    ----------
    iface : str
        The CAN interface (``--can``).
    controller : str
        The control law (``--controller``).
    numeric : str
        "float" or "fixed" (``--numeric``).
    preset : str
        The controller preset (``--preset``).
    rate_hz : float
        The control rate, Hz (``--rate``, whole Hz).
    sync : str
        "tick" (real time) or "sensor" (lockstep) (``--sync``).
    comm_timeout : int
        Periods without sensor data before a fault (``--comm-timeout``).
    comm_timeout_wall : int, optional
        Lockstep: timer ticks allowed without data (``--comm-timeout-wall``; also sets
        ``--watchdog-ms`` by `lockstep_watchdog_ms`).
    model : str
        The firmware model (``--model``).
    extra : sequence of str
        Further command-line arguments.
    log_path : str or Path, optional
        Where the process's output goes (default nowhere).
    protocol : str, optional
        "dbc" or "canopen" (``--protocol``; default the stored one).
    node_id : int, optional
        The node-ID (``--node-id``; default the stored one).
    store : str or Path, optional
        The parameter file (``--store``).
    sdo_timeout_ms : int, optional
        CANopen: the SDO server's limit between frames (``--sdo-timeout-ms``; default the
        drive's 1 s), for a client slower than a real bus's (Python in the TCG guest).
    """

    def __init__(self, iface: str, controller: str = "haac", numeric: str = "float", preset: str = "paper",
                 rate_hz: float = 800, sync: str = "sensor", comm_timeout: int = 10,
                 comm_timeout_wall: int | None = None, model: str = "arm2", extra: Sequence[str] = (),
                 log_path: str | Path | None = None, protocol: str | None = None, node_id: int | None = None,
                 store: str | Path | None = None, sdo_timeout_ms: int | None = None) -> None:
        exe = native.ensure(native.DRIVE_BIN)
        wrapper = shlex.split(os.environ.get("HAAC_DRIVE_WRAPPER", ""))
        # protocol (dbc | canopen), node_id and store (the parameter file) only when given: without them
        # the drive takes what its store holds, else its defaults
        chosen = [*(["--protocol", protocol] if protocol else []), *(["--node-id", str(node_id)] if node_id else []),
                  *(["--store", str(store)] if store else []),
                  *(["--sdo-timeout-ms", str(int(sdo_timeout_ms))] if sdo_timeout_ms else [])]
        self.cmd = [*wrapper, str(exe), "--can", iface, "--controller", controller, "--numeric", numeric,
                    "--preset", preset, "--rate", str(int(rate_hz)), "--sync", sync, "--comm-timeout",
                    str(comm_timeout), "--model", model, *chosen, "-v", *extra]
        if comm_timeout_wall:
            self.cmd[len(wrapper) + 1:len(wrapper) + 1] = ["--comm-timeout-wall", str(int(comm_timeout_wall)),
                                                           "--watchdog-ms", str(lockstep_watchdog_ms(comm_timeout_wall,
                                                                                                     rate_hz))]
        self.log_path = log_path
        self._log: IO[str] | int = open(log_path, "w") if log_path else subprocess.DEVNULL
        self.proc = subprocess.Popen(self.cmd, stdout=self._log, stderr=subprocess.STDOUT)

    def alive(self) -> bool:
        """Whether the drive process is still running."""
        return self.proc.poll() is None

    def wait_idle(self, link: Link, timeout_s: float = 10.0) -> None:
        """Wait for a heartbeat with state Idle (decoded with the DBC).

        Parameters
        ----------
        link : Link
            The drive's bus.
        timeout_s : float
            How long to wait, s.

        Raises
        ------
        HaacError
            The process exited, or no such heartbeat came in time.
        """
        from haac.proto.codec import decode, load_db
        heartbeat = load_db().get_message_by_name("Heartbeat")
        states: Mapping[int, object] = heartbeat.get_signal_by_name("State").choices or {}
        idle = {str(name): int(value) for value, name in states.items()}["Idle"]
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if not self.alive():
                raise HaacError(f"the drive process exited with status {self.proc.returncode}")
            f = link.recv(0.1)  # node 1's identifiers (CanLink)
            if f and f[0] == frames.HEARTBEAT_ID and len(f[1]) == heartbeat.length and \
                    decode(heartbeat, f[1])["State"] == idle:
                return
        raise HaacError(f"no heartbeat from the drive within {timeout_s} s")

    def exit_text(self) -> str | None:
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

    def stop(self, timeout_s: float = 5.0) -> int:
        """SIGTERM, then wait; returns the exit status."""
        if self.alive():
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if not isinstance(self._log, int):
            self._log.close()
        return self.proc.returncode

    def kill(self) -> None:
        """SIGKILL the drive process (a crash, for the process-level fault tests)."""
        if self.alive():
            self.proc.kill()
            self.proc.wait()

    def __enter__(self) -> FirmwareProcess:
        return self

    def __exit__(self, *exc: object) -> Literal[False]:
        self.stop()
        return False


def on_firmware(iface, out, job, **fw_options):
    """Start the drive process on iface (logs into out), wait for it to be
    IDLE, run job(link), stop the process; returns (job's result, link).
    A non-zero exit status of the drive is an error.

    Parameters
    ----------
    iface : str
        The CAN interface.
    out : OutputDir
        Where bus.log and firmware.log go.
    job : callable
        ``job(link)`` with a CanLink to the drive.
    **fw_options
        Arguments of `FirmwareProcess` (controller, numeric, node_id, ...).
    """
    from haac.link.can import CanLink
    link = CanLink(iface, out.file("bus.log"), node=fw_options.get("node_id") or 1)
    fw = FirmwareProcess(iface, sync="sensor", log_path=out.file("firmware.log"), **fw_options)
    try:
        fw.wait_idle(link)
        try:
            result = job(link)
        except HaacError as e:
            gone = fw.exit_text()  # a drive that ended sends neither torque nor fault: say why
            if gone is None:
                raise
            raise HaacError(f"{e}: {gone}") from None
        link.drain(0.05)
    finally:
        status = fw.stop()
        link.close()
    if status != 0:
        # the output directory (and its firmware.log) is discarded on failure:
        # the drive's last words go into the message
        try:
            last = out.file("firmware.log").read_text().strip().splitlines()[-1]
        except (OSError, IndexError):
            last = "no output"
        raise HaacError(f"the drive process exited with status {status}: {last}")
    return result, link
