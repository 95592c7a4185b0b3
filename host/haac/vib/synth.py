"""Synthetic recordings of known amplitude, for validation and the benchmark.

A recording is a list of constant-speed segments; in each, the acceleration
is a sum of sines (frequency as a multiple of the rotation frequency speed/60
unless given in Hz) plus a slow "thermal" drift common to the whole
recording (offset + slope * t + step * (1 - exp(-t / tau))) and white noise.
The analytic RMS values a correct chain must reproduce are known:

    rms_accel_g = sqrt(sum(A_k^2) / 2 + noise_g^2)
    rms_disp_mm = sqrt(sum(D_k^2) / 2),  D_k = A_k * g0 * 1000 / (2 pi f_k)^2

(the displacement of white noise after the 2 Hz high-pass is neglected; at
noise_g = 1 % of A it is below 0.3 % of the 26.7 Hz displacement), and the
velocity ``rms_velocity_mm_s = sqrt(sum(V_k^2) / 2)``, V_k = A_k g0 1000 /
(2 pi f_k) (``analytic_velocity``).

``resonances`` adds lightly damped modes excited by white noise, running
through the whole recording regardless of the speed: fixed-frequency lines
of the spectrum that are not orders (a torsional mode). Their power is not
in ``analytic``.

Samples are generated block by block (``blocks``), never all at once, so a
24 h recording can be streamed into a file or straight into the chain.
"""

import math
import os
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.signal

from haac.vib import G0_M_S2

F64 = npt.NDArray[np.float64]


@dataclass
class Segment:
    """One speed of a synthetic recording: speed, length and tones (frequency, amplitude, phase)."""
    speed_rpm: float
    duration_s: float
    tones: list  # [(freq_hz, amp_g, phase_rad)]


@dataclass
class Recording:
    """A synthetic accelerometer recording: sample rate, segments, drift and noise."""
    fs_hz: float = 800.0
    segments: list = field(default_factory=list)
    drift_offset_g: float = 0.0
    drift_slope_g_s: float = 0.0
    drift_step_g: float = 0.0
    drift_tau_s: float = 300.0
    noise_g: float = 0.0
    seed: int = 0
    t0_s: float = 0.0
    resonances: list = field(default_factory=list)  # [(f_hz, damping_ratio, rms_g)]

    @property
    def n_samples(self) -> int:
        """Samples of the whole recording."""
        return sum(self.seg_n(s) for s in self.segments)

    def seg_n(self, seg: Segment) -> int:
        """Samples of segment `seg`.

        Parameters
        ----------
        seg : Segment
            The segment.
        """
        return int(round(seg.duration_s * self.fs_hz))

    def analytic(self) -> list[tuple[float, float, float]]:
        """Per segment: (speed_rpm, rms_accel_g, rms_disp_mm) of the signal without drift."""
        out = []
        for s in self.segments:
            pa = sum(a * a for _, a, _ in s.tones) / 2 + self.noise_g ** 2
            pd = sum((a * G0_M_S2 * 1000.0 / (2 * math.pi * f) ** 2) ** 2 for f, a, _ in s.tones) / 2
            out.append((s.speed_rpm, math.sqrt(pa), math.sqrt(pd)))
        return out

    def analytic_velocity(self) -> list[tuple[float, float]]:
        """Per segment: (speed_rpm, rms_velocity_mm_s) of the tones."""
        return [(s.speed_rpm, math.sqrt(sum((a * G0_M_S2 * 1000.0 / (2 * math.pi * f)) ** 2 for f, a, _ in s.tones) / 2))
                for s in self.segments]

    def _resonators(self) -> list[tuple[F64, F64, float]]:
        """[(b, a, input noise std)] of each resonance: 2nd-order peak filter at f (Q = 1 / (2 zeta))."""
        out = []
        for f, zeta, rms in self.resonances:
            b, a = scipy.signal.iirpeak(f, 1.0 / (2.0 * zeta), fs=self.fs_hz)
            h = scipy.signal.lfilter(b, a, np.r_[1.0, np.zeros(int(20 * self.fs_hz / (zeta * f)) + 1000)])
            out.append((b, a, rms / math.sqrt(float(np.sum(h * h)))))
        return out

    def blocks(self, block_n: int = 1 << 18) -> Iterator[tuple[F64, F64, F64]]:
        """Yield (t_s, accel_g, speed_rpm) arrays of at most block_n samples."""
        rng = np.random.default_rng(self.seed)
        res_rng = np.random.default_rng(self.seed + 7919)
        res = [(b, a, sd, np.zeros(len(a) - 1)) for b, a, sd in self._resonators()]
        i0 = 0  # absolute sample index
        fs = self.fs_hz
        for s in self.segments:
            n = self.seg_n(s)
            j = 0
            while j < n:
                k = min(block_n, n - j)
                idx = np.arange(i0 + j, i0 + j + k, dtype=np.float64)
                t = self.t0_s + idx / fs
                a = np.zeros(k)
                ts = (j + np.arange(k)) / fs  # time within the segment: phases restart per segment
                for f, amp, ph in s.tones:
                    a += amp * np.sin(2 * math.pi * f * ts + ph)
                if self.drift_offset_g or self.drift_slope_g_s or self.drift_step_g:
                    a += self.drift_offset_g + self.drift_slope_g_s * t
                    if self.drift_step_g:
                        a += self.drift_step_g * (1.0 - np.exp(-t / self.drift_tau_s))
                if self.noise_g:
                    a += rng.normal(0.0, self.noise_g, k)
                for b_, a_, sd, zi in res:
                    y, zi[:] = scipy.signal.lfilter(b_, a_, res_rng.normal(0.0, sd, k), zi=zi)
                    a += y
                yield t, a, np.full(k, float(s.speed_rpm))
                j += k
            i0 += n


def sweep(speeds_rpm: Sequence[float], duration_s: float, amp_g: float | Callable[[float], float] = 0.02,
          harmonics: Sequence[tuple[float, float]] = ((1, 1.0),), fs_hz: float = 800.0, **kw: Any) -> Recording:
    """A speed sweep: one segment per speed, tones at harmonics of the rotation frequency.

    Parameters
    ----------
    speeds_rpm : sequence of float
        The motor speed of each segment, rpm.
    duration_s : float
        Length of each segment, s.
    amp_g : float or callable
        The fundamental's amplitude, g, or a function of the speed (rpm) giving it.
    harmonics : sequence of (float, float)
        (multiple of speed/60, amplitude relative to amp_g) of each tone.
    fs_hz : float
        Sample rate, Hz.
    **kw
        Further fields of `Recording` (drift, noise, seed, resonances, ...).
    """
    segs = []
    for i, sp in enumerate(speeds_rpm):
        a = amp_g(sp) if callable(amp_g) else amp_g
        f1 = sp / 60.0
        tones = [(h * f1, a * rel, 0.37 * (i + 1) * h) for h, rel in harmonics]
        segs.append(Segment(sp, duration_s, tones))
    return Recording(fs_hz=fs_hz, segments=segs, **kw)


# -- writers -------------------------------------------------------------------

def _digits(out: npt.NDArray[np.uint8], col: int, val: npt.NDArray[np.int64], n: int) -> None:
    """Write the n-digit decimal of non-negative integers ``val`` into out[:, col:col+n]."""
    v = val.astype(np.int32 if n <= 9 else np.int64)
    for p in range(n - 1, -1, -1):
        v, r = np.divmod(v, 10)
        out[:, col + p] = r
    out[:, col:col + n] += 48


def format_csv_fixed(t: F64, a: F64, s: F64) -> bytes:
    """Fixed-width CSV rows ``TTTTT.TTTTTT,+A.AAAAAAA,SSSS.S\\n`` (31 bytes) as bytes, vectorised.

    Leading zeros are valid numbers for any CSV reader; this exists because formatting 69 M
    rows with Python's ``%`` takes minutes.

    Parameters
    ----------
    t : numpy.ndarray
        Time, s, in [0, 1e5), written with 1 us resolution.
    a : numpy.ndarray
        Acceleration, g, |a| < 10, written with 1e-7 g.
    s : numpy.ndarray
        Motor speed, rpm, in [0, 1e4), written with 0.1 rpm.
    """
    n = len(t)
    out = np.empty((n, 31), dtype=np.uint8)
    tu = np.rint(np.asarray(t) * 1e6).astype(np.int64)
    _digits(out, 0, tu // 1_000_000, 5)
    out[:, 5] = ord(".")
    _digits(out, 6, tu % 1_000_000, 6)
    out[:, 12] = ord(",")
    a = np.asarray(a)
    out[:, 13] = np.where(a < 0, ord("-"), ord("+"))
    au = np.rint(np.abs(a) * 1e7).astype(np.int64)
    _digits(out, 14, au // 10_000_000, 1)
    out[:, 15] = ord(".")
    _digits(out, 16, au % 10_000_000, 7)
    out[:, 23] = ord(",")
    su = np.rint(np.asarray(s) * 10).astype(np.int64)
    _digits(out, 24, su // 10, 4)
    out[:, 28] = ord(".")
    _digits(out, 29, su % 10, 1)
    out[:, 30] = ord("\n")
    return out.tobytes()


def write_csv(path: str | os.PathLike[str], rec: Recording, fixed: bool = True, block_n: int = 1 << 18,
              extra_column: bool = False) -> None:
    """Write a recording as CSV (t_s, accel_g, speed_rpm).

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    rec : Recording
        The recording.
    fixed : bool
        Fixed-width rows (`format_csv_fixed`); False uses ordinary ``%.6f,%.9g,%g``
        formatting (slow).
    block_n : int
        Samples generated and written at once.
    extra_column : bool
        Add a fourth column ``note`` (always "x"; ordinary formatting), for the readers' tests.
    """
    with open(path, "wb") as f:
        f.write(b"t_s,accel_g,speed_rpm" + (b",note" if extra_column else b"") + b"\n")
        for t, a, s in rec.blocks(block_n):
            if fixed and not extra_column:
                f.write(format_csv_fixed(t, a, s))
            else:
                tail = ",x" if extra_column else ""
                f.write("".join(f"{ti:.6f},{ai:.9g},{si:g}{tail}\n" for ti, ai, si in zip(t, a, s)).encode())


NPY_DTYPE = np.dtype([("t_s", "<f8"), ("accel_g", "<f8"), ("speed_rpm", "<f8")])


def write_npy(path: str | os.PathLike[str], rec: Recording, block_n: int = 1 << 18) -> None:
    """Write a recording as a structured .npy, block by block (bounded memory, no memory map).

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    rec : Recording
        The recording.
    block_n : int
        Samples generated and written at once.
    """
    with open(path, "wb") as f:
        np.lib.format.write_array_header_1_0(
            f, {"descr": np.lib.format.dtype_to_descr(NPY_DTYPE), "fortran_order": False,
                "shape": (rec.n_samples,)})
        for t, a, s in rec.blocks(block_n):
            part = np.empty(len(t), dtype=NPY_DTYPE)
            part["t_s"] = t
            part["accel_g"] = a
            part["speed_rpm"] = s
            part.tofile(f)


def can_frames(rec: Recording, db: Any, controller: int = 1, segment_info_period_s: float = 1.0, seq0: int = 0,
               lead_in_frames: int = 0) -> Iterator[tuple[float, int, bytes]]:
    """The recording as the drive's bus carries it: (timestamp_s, frame_id, payload bytes), in order.

    SegmentInfo at each segment start (and every period), AccelBatch frames of three samples
    quantised by the DBC's scale (6.25e-5 g); a segment's last samples that do not fill a
    frame are dropped.

    Parameters
    ----------
    rec : Recording
        The recording.
    db : cantools.database.can.Database
        The CAN database (AccelBatch, SegmentInfo).
    controller : int
        SegmentInfo.Controller (the DBC's value table: 0 HAAC, 1 PDAC, 2 SMAC).
    segment_info_period_s : float
        Seconds between repeated SegmentInfo frames within a segment.
    seq0 : int
        The first AccelBatch sequence number.
    lead_in_frames : int
        AccelBatch frames of zeros before the first SegmentInfo (an unknown-speed error case).
    """
    acc = db.get_message_by_name("AccelBatch")
    seg_msg = db.get_message_by_name("SegmentInfo")
    scale = next(s.scale for s in acc.signals if s.name == "S0")
    fs = rec.fs_hz
    seq = seq0
    t_cur = 1700000000.0
    for _ in range(lead_in_frames):
        yield t_cur, acc.frame_id, acc.encode({"Seq": seq, "S0": 0, "S1": 0, "S2": 0})
        seq = (seq + 3) % 65536
        t_cur += 3 / fs
    seg_index = 0
    for segment, (t, a, s) in _segment_blocks(rec):
        seg_index += 1
        n = len(a) - len(a) % 3
        q = np.clip(np.rint(a[:n] / scale), -32768, 32767).astype("<i2").reshape(-1, 3)
        seqs = (seq + 3 * np.arange(len(q))) % 65536
        payload = np.empty((len(q), 4), dtype="<u2")
        payload[:, 0] = seqs
        payload[:, 1:] = q.view("<u2")
        raw = payload.tobytes()
        period = max(int(round(segment_info_period_s * fs / 3)), 1)
        info = seg_msg.encode({"MotorSpeed": float(s[0]), "Segment": seg_index % 256, "Controller": controller})
        for i in range(len(q)):
            if i % period == 0:
                yield t_cur, seg_msg.frame_id, info
            yield t_cur, acc.frame_id, raw[8 * i:8 * i + 8]
            t_cur += 3 / fs
        seq = (seq + 3 * len(q)) % 65536


def write_candump(path: str | os.PathLike[str], rec: Recording, db: Any, controller: int = 1, iface: str = "vcan0",
                  segment_info_period_s: float = 1.0, seq0: int = 0, lead_in_frames: int = 0) -> None:
    """Write a recording as a candump log (``can_frames``, one line per frame).

    Parameters
    ----------
    path : str or os.PathLike
        The log.
    rec : Recording
        The recording.
    db : cantools.database.can.Database
        The CAN database.
    controller : int
        SegmentInfo.Controller.
    iface : str
        The interface name on each line.
    segment_info_period_s, seq0, lead_in_frames
        As for `can_frames`.
    """
    with open(path, "w", encoding="ascii") as f:
        lines = []
        for ts, fid, data in can_frames(rec, db, controller, segment_info_period_s, seq0, lead_in_frames):
            lines.append(f"({ts:.6f}) {iface} {fid:03X}#{data.hex().upper()}\n")
            if len(lines) >= 65536:
                f.writelines(lines)
                lines.clear()
        f.writelines(lines)


def write_canlog(path: str | os.PathLike[str], rec: Recording, db: Any, controller: int = 1, **kw: Any) -> None:
    """Write a recording with python-can's own writer for the file's extension (.asc, .blf, .trc, .mf4).

    Parameters
    ----------
    path : str or os.PathLike
        The log; its extension picks the format.
    rec : Recording
        The recording.
    db : cantools.database.can.Database
        The CAN database.
    controller : int
        SegmentInfo.Controller.
    **kw
        Further arguments of `can_frames`.
    """
    import can

    with can.Logger(str(path)) as log:
        for ts, fid, data in can_frames(rec, db, controller, **kw):
            log.on_message_received(can.Message(timestamp=ts, arbitration_id=fid, data=data, is_extended_id=False,
                                                channel=0))


def _segment_blocks(rec: Recording) -> Iterator[tuple[Segment, tuple[F64, F64, F64]]]:
    """One (segment, (t, a, s)) per segment (whole segment at once: for short test logs)."""
    for i, seg in enumerate(rec.segments):
        one = Recording(rec.fs_hz, [seg], rec.drift_offset_g, rec.drift_slope_g_s, rec.drift_step_g,
                        rec.drift_tau_s, rec.noise_g, rec.seed + i)
        parts = list(one.blocks(1 << 30))
        t = np.concatenate([p[0] for p in parts])
        a = np.concatenate([p[1] for p in parts])
        s = np.concatenate([p[2] for p in parts])
        yield seg, (t, a, s)
