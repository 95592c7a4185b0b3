"""The drive in-process: the firmware's application and control core built as
a shared library (firmware/port/sil) and called through ctypes.

The simulator talks to it in CAN frames, exactly as it talks to the firmware
process over vcan: ``rx`` puts a frame on the bus, ``tick`` advances one
control period of simulated time, ``pop_tx`` takes the frames the drive sent.

The library is found as haac.drive.native says: ``HAAC_SIL_LIB`` (read at
import), the copy in the installed wheel, or the checkout's build.
"""

from __future__ import annotations

import ctypes
import struct
from _ctypes import CFuncPtr
from pathlib import Path
from typing import Any

from haac.drive import native
from haac.errors import HaacError
from haac.proto import frames

LIB_PATH = native.locate(native.SIL_LIB)
DRIVE_BIN = native.locate(native.DRIVE_BIN)

_lib: ctypes.CDLL | None = None
_REC = struct.Struct("<II8s")  # sil_exchange record: id, dlc, data


def build(target: str | Path) -> Path:
    """The firmware artefact at ``target`` (LIB_PATH or DRIVE_BIN), built if it is a missing checkout build."""
    target = Path(target)
    return native.ensure(native.DRIVE_BIN if target == DRIVE_BIN else native.SIL_LIB, target)


def library() -> ctypes.CDLL:
    """The in-process drive library, loaded once (built first in a checkout if missing)."""
    global _lib
    if _lib is None:
        lib = ctypes.CDLL(str(build(LIB_PATH)))
        lib.sil_size.restype = ctypes.c_size_t
        lib.sil_init.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                                 ctypes.c_int, ctypes.c_uint32, ctypes.c_uint32]
        lib.sil_init_node.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_int, ctypes.c_char_p,
                                      ctypes.c_uint32, ctypes.c_uint32]
        lib.sil_power_cycle.argtypes = [ctypes.c_void_p]
        lib.sil_set_serial.argtypes = [ctypes.c_void_p, ctypes.c_uint32]
        lib.sil_close.argtypes = [ctypes.c_void_p]
        lib.sil_rx.argtypes = [ctypes.c_void_p, ctypes.c_uint32, ctypes.c_uint32, ctypes.c_char_p]
        lib.sil_tick.argtypes = [ctypes.c_void_p]
        lib.sil_tx_pop.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_uint32),
                                   ctypes.POINTER(ctypes.c_uint32), ctypes.c_char_p]
        lib.sil_state.argtypes = [ctypes.c_void_p]
        lib.sil_stat_name.restype = ctypes.c_char_p
        lib.sil_stat.argtypes = [ctypes.c_void_p, ctypes.c_int]
        lib.sil_stat.restype = ctypes.c_uint32
        lib.sil_accel_overruns.argtypes = [ctypes.c_void_p]
        lib.sil_accel_overruns.restype = ctypes.c_uint32
        lib.sil_exchange.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                                     ctypes.c_int]
        _lib = lib
    return _lib


_EXCHANGE = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p, ctypes.c_int,
                             ctypes.c_void_p, ctypes.c_int)
_exchange_ptr: CFuncPtr | None = None


def exchange_pointer() -> CFuncPtr:
    """``sil_exchange`` as a ctypes function pointer with plain pointer arguments, which numba
    can call in nopython mode (haac.run.fast): (sil_t *s, int tick, const void *in, int n_in,
    void *out, int max_out) -> int, records as in firmware/port/sil/sil.h."""
    global _exchange_ptr
    if _exchange_ptr is None:
        addr = ctypes.cast(library().sil_exchange, ctypes.c_void_p).value
        assert addr is not None  # a symbol of a loaded library
        _exchange_ptr = _EXCHANGE(addr)
    return _exchange_ptr


SYNC_TICK, SYNC_SENSOR = 0, 1
PROTOCOLS = {**frames.PROTOCOLS, "stored": 2}  # sil_init_node's protocol: 2 the stored one
# the numeric backends by their CLI names: the library's names (``numeric`` of SilDrive, --numeric of the drive)
NUMERIC_ID = {"float": "f32", "fixed": "q16"}


class SilDrive:
    """One drive in this process.

    Parameters
    ----------
    numeric : {"f32", "q16"}
        The controller's numeric backend.
    kind, preset, model, sync : int
        Controller kind, parameter preset, plant model and sync (SYNC_SENSOR or SYNC_TICK), as in
        firmware/port/sil/sil.h.
    period_us : int
        Control period at boot.
    comm_timeout_periods : int
        Watchdog: periods without a sensor set before FAULT(CommTimeout).
    protocol : {"dbc", "canopen", "stored"}, optional
        Boot as the Linux drive does with ``--protocol`` (and ``node_id``, ``store``): the paper
        preset of HAAC on the arm, sensor sync (kind, preset, model and sync are then not used).
        None (the default): the DBC protocol with the arguments above, no store.
    node_id : int, default 0
        The node-ID (0: the stored one, else 1; 255: none, an LSS-only CANopen node).
    store : str or Path, optional
        The file of the stored parameters (created if missing), kept open until ``close``.
    serial : int, default 0
        The serial number (0x1018 sub 4: the last part of the LSS address).
    """

    def __init__(self, numeric: str = "f32", kind: int = 0, preset: int = 0, model: int = 0, sync: int = SYNC_SENSOR,
                 period_us: int = 1250, comm_timeout_periods: int = 10, protocol: str | None = None,
                 node_id: int = 0, store: str | Path | None = None, serial: int = 0) -> None:
        self.lib = library()
        self.mem = ctypes.create_string_buffer(self.lib.sil_size() + 16)
        addr = ctypes.addressof(self.mem)
        self.ptr = ctypes.c_void_p((addr + 15) & ~15)
        self._boot_args: tuple[Any, ...] | None = None
        if protocol is None:
            self._boot_args = (numeric.encode(), kind, preset, model, sync, period_us, comm_timeout_periods)
            err = self.lib.sil_init(self.ptr, *self._boot_args)
        elif protocol not in PROTOCOLS:
            raise HaacError(f"protocol: expected one of {', '.join(PROTOCOLS)}, got {protocol!r}")
        else:
            err = self.lib.sil_init_node(self.ptr, numeric.encode(), PROTOCOLS[protocol], node_id,
                                         None if store is None else str(store).encode(), period_us,
                                         comm_timeout_periods)
            if err == -6:  # HAAC_EIO: the store file
                raise HaacError(f"SIL drive: cannot open the store {store}")
            if serial:
                err = self.lib.sil_set_serial(self.ptr, serial)
        if err != 0 and protocol is None:
            raise HaacError(f"SIL drive did not boot (error {err})")
        self.boot_error = int(err)
        self._id = ctypes.c_uint32()
        self._dlc = ctypes.c_uint32()
        self._buf = ctypes.create_string_buffer(8)
        self._rx = self.lib.sil_rx
        self._pop = self.lib.sil_tx_pop
        self._tick = self.lib.sil_tick
        self._pid = ctypes.byref(self._id)
        self._pdlc = ctypes.byref(self._dlc)
        self._exchange = self.lib.sil_exchange
        self._out = ctypes.create_string_buffer(16 * self.MAX_OUT)

    MAX_OUT = 64

    def reboot(self) -> None:
        """Reset the drive as a watchdog would: everything new but the post-mortem record
        (docs/trace.md), which the new boot finds and announces.

        Raises
        ------
        HaacError
            The drive did not boot.
        """
        if self._boot_args is None:
            raise HaacError("reboot: a drive booted on a protocol restarts with power_cycle()")
        err = self.lib.sil_init(self.ptr, *self._boot_args)
        if err != 0:
            raise HaacError(f"SIL drive did not boot (error {err})")

    def exchange(self, tick: bool, frames_in: list[tuple[int, bytes]]) -> list[tuple[int, bytes]]:
        """Optionally tick, then put frames on the bus; returns the frames the drive sent.

        One foreign call instead of many.

        Parameters
        ----------
        tick : bool
            Advance the clock by one period first.
        frames_in : list of (int, bytes)
            Frames for the drive, in order.
        """
        buf = b"".join(_REC.pack(fid, len(d), bytes(d).ljust(8, b"\0")) for fid, d in frames_in)
        out: list[tuple[int, bytes]] = []
        while True:
            n = self._exchange(self.ptr, 1 if tick else 0, buf, len(frames_in), self._out, self.MAX_OUT)
            raw = self._out.raw
            for i in range(n):
                fid, dlc, data = _REC.unpack_from(raw, 16 * i)
                out.append((fid, data[:dlc]))
            if n < self.MAX_OUT:
                return out
            tick, buf, frames_in = False, b"", []

    def power_cycle(self) -> int:
        """Power off and on: the drive boots again from its store; returns drive_init's error (0)."""
        self.boot_error = int(self.lib.sil_power_cycle(self.ptr))
        return self.boot_error

    def close(self) -> None:
        """Close the store file (the drive must not be used after)."""
        self.lib.sil_close(self.ptr)

    def rx(self, frame_id: int, data: bytes) -> int:
        """Put one frame on the drive's bus; returns sil_rx's status.

        Parameters
        ----------
        frame_id : int
            The frame's identifier.
        data : bytes
            Its payload.
        """
        return int(self._rx(self.ptr, frame_id, len(data), bytes(data)))

    def tick(self) -> None:
        """Advance the drive's clock by one control period."""
        self._tick(self.ptr)

    def pop_tx(self) -> list[tuple[int, bytes]]:
        """All frames the drive has sent since the last call: [(id, bytes)]."""
        out: list[tuple[int, bytes]] = []
        while self._pop(self.ptr, self._pid, self._pdlc, self._buf):
            out.append((self._id.value, self._buf.raw[: self._dlc.value]))
        return out

    @property
    def state(self) -> int:
        """DriveState: 0 Boot, 1 Idle, 2 Run, 3 Fault."""
        return int(self.lib.sil_state(self.ptr))

    def stats(self) -> dict[str, int]:
        """The drive's counters (drive_stat_names of firmware/app/drive.c) by name."""
        lib = self.lib
        return {lib.sil_stat_name(i).decode(): int(lib.sil_stat(self.ptr, i)) for i in range(lib.sil_stat_count())}
