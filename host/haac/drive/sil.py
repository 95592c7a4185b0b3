"""The drive in-process: the firmware's application and control core built as
a shared library (firmware/port/sil) and called through ctypes.

The simulator talks to it in CAN frames, exactly as it talks to the firmware
process over vcan: ``rx`` puts a frame on the bus, ``tick`` advances one
control period of simulated time, ``pop_tx`` takes the frames the drive sent.
"""

import ctypes
import struct
import subprocess
from pathlib import Path

from haac.errors import HaacError

REPO = Path(__file__).resolve().parents[3]
BUILD_DIR = REPO / "build" / "host-gcc"
LIB_PATH = BUILD_DIR / "libhaac_sil.so"
DRIVE_BIN = BUILD_DIR / "haac-drive"

_lib = None
_REC = struct.Struct("<II8s")  # sil_exchange record: id, dlc, data


def build(target):
    """Build a firmware artefact with the project's Makefile if it is missing."""
    target = Path(target)
    if target.exists():
        return target
    rel = target.relative_to(REPO)
    r = subprocess.run(["make", "-s", "-C", str(REPO), str(rel)], capture_output=True, text=True)
    if r.returncode != 0 or not target.exists():
        raise HaacError(f"cannot build {rel}: {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else 'make failed'}")
    return target


def library():
    global _lib
    if _lib is None:
        lib = ctypes.CDLL(str(build(LIB_PATH)))
        lib.sil_size.restype = ctypes.c_size_t
        lib.sil_init.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                                 ctypes.c_int, ctypes.c_uint32, ctypes.c_uint32]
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
_exchange_ptr = None


def exchange_pointer():
    """``sil_exchange`` as a ctypes function pointer with plain pointer arguments, which numba
    can call in nopython mode (haac.sim.fast): (sil_t *s, int tick, const void *in, int n_in,
    void *out, int max_out) -> int, records as in firmware/port/sil/sil.h."""
    global _exchange_ptr
    if _exchange_ptr is None:
        _exchange_ptr = _EXCHANGE(ctypes.cast(library().sil_exchange, ctypes.c_void_p).value)
    return _exchange_ptr


SYNC_TICK, SYNC_SENSOR = 0, 1


class SilDrive:
    """One drive in this process."""

    def __init__(self, numeric="f32", kind=0, preset=0, model=0, sync=SYNC_SENSOR, period_us=1250,
                 comm_timeout_periods=10):
        self.lib = library()
        self.mem = ctypes.create_string_buffer(self.lib.sil_size() + 16)
        addr = ctypes.addressof(self.mem)
        self.ptr = ctypes.c_void_p((addr + 15) & ~15)
        err = self.lib.sil_init(self.ptr, numeric.encode(), kind, preset, model, sync, period_us,
                                comm_timeout_periods)
        if err != 0:
            raise HaacError(f"SIL drive did not boot (error {err})")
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

    def exchange(self, tick, frames_in):
        """Optionally tick, then put frames_in on the bus; returns the frames
        the drive sent, [(id, bytes)]. One foreign call instead of many."""
        buf = b"".join(_REC.pack(fid, len(d), bytes(d).ljust(8, b"\0")) for fid, d in frames_in)
        out = []
        while True:
            n = self._exchange(self.ptr, 1 if tick else 0, buf, len(frames_in), self._out, self.MAX_OUT)
            raw = self._out.raw
            for i in range(n):
                fid, dlc, data = _REC.unpack_from(raw, 16 * i)
                out.append((fid, data[:dlc]))
            if n < self.MAX_OUT:
                return out
            tick, buf, frames_in = False, b"", []

    def rx(self, frame_id, data):
        return self._rx(self.ptr, frame_id, len(data), bytes(data))

    def tick(self):
        self._tick(self.ptr)

    def pop_tx(self):
        """All frames the drive has sent since the last call: [(id, bytes)]."""
        out = []
        while self._pop(self.ptr, self._pid, self._pdlc, self._buf):
            out.append((self._id.value, self._buf.raw[: self._dlc.value]))
        return out

    @property
    def state(self):
        return self.lib.sil_state(self.ptr)

    def stats(self):
        lib = self.lib
        return {lib.sil_stat_name(i).decode(): lib.sil_stat(self.ptr, i) for i in range(lib.sil_stat_count())}
