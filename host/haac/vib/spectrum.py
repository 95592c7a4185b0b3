"""Spectra of constant-speed segments: Welch PSD, peaks and orders, fixed-frequency lines.

Per segment, a streaming Welch estimate of the acceleration's power spectral
density (``Welch``): Hann segments of ``nperseg`` samples (the shortest
power of two whose resolution fs / nperseg is at most ``psd_resolution_hz``,
0.39 Hz at 800 Hz by default), 50 % overlap, each segment's mean removed,
one-sided density in g^2/Hz (``scipy.signal.welch``'s scaling, tested equal
to it). It covers all samples of the segment after ``settle_s``: it needs no
filter edges. A segment shorter than one Welch segment gives one Hann
segment of its own length, zero-padded to ``nperseg`` (coarser resolution,
stated per row). Cost: one float32 FFT per half segment.

Peaks (``peaks``): local maxima of the PSD over +-``LOBE`` bins, at least
``PEAK_FLOOR`` times the median density of the band (the noise floor),
within [high-pass cutoff, fs/2). Each peak's mean square is the PSD summed
over its +-``LOBE`` bins (for a tone, all its power: Parseval), its
frequency the power-weighted centroid of those bins (corrects the Hann
window's picket fence to a small fraction of a bin), its amplitude the
equivalent sine's (sqrt(2) x RMS), its order f / (rpm / 60), and its
velocity the RMS of the equivalent sine's velocity, g0 / (2 pi f) x RMS.
A peak within ``order_tolerance`` of an integer order counts as that order;
non-integer orders that recur at three or more speeds are orders too
(``speed_locked_orders``: a reducer's crank and pin orders are fractions).

Fixed-frequency lines (``fixed_lines``): what stands out of the spectra at
one frequency across the speeds once the integer orders are masked out (a
mean over the speeds): a resonance (the rig's torsional mode) or an
excitation that does not turn with the motor, the Campbell diagram's
vertical lines.

Integration correction (``correction``): the trapezoid integrator's gain is
exactly x/tan(x), x = pi f / fs, at every frequency (no phase error), so the
ratio of the exact to the trapezoid velocity (displacement) mean square is
the ratio of the segment's PSD weighted with |H|^4 / (2 pi f)^2 (|H|^6 /
(2 pi f)^4), without and with the gain squared (to the fourth).
"""

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.fft
import scipy.signal

from haac.vib import G0_M_S2

F64 = npt.NDArray[np.float64]

LOBE = 3            # bins either side of a peak that hold a Hann-windowed tone's power
LINE_FLOOR = 4.0    # a fixed-frequency line stands at least 6 dB over the floor (median over speeds)
LINE_PROMINENCE = 2.0  # ... and 3 dB over the background +-10 % of its frequency away
PEAK_FLOOR = 10.0   # a peak's density must exceed the band's median density by this factor (10 dB)
N_PEAKS = 5         # peaks reported per speed
FRAME_CHUNK = 128   # Welch segments transformed at once (bounded memory: 128 x nperseg float32)


@dataclass
class Psd:
    """A one-sided power spectral density (g^2/Hz) on the grid ``f_hz``."""

    f_hz: np.ndarray
    density: np.ndarray
    frames: int            # Welch segments averaged
    nperseg: int           # samples per segment (the FFT length)
    window_n: int          # samples in the Hann window (nperseg, or fewer for a short segment)
    fs_hz: float

    @property
    def resolution_hz(self) -> float:
        """Bin spacing fs / nperseg."""
        return self.fs_hz / self.nperseg

    @property
    def window_resolution_hz(self) -> float:
        """Resolution of the window itself, fs / window_n (coarser for a short segment)."""
        return self.fs_hz / self.window_n

    @property
    def enbw_hz(self) -> float:
        """Equivalent noise bandwidth of the Hann window: 1.5 bins of its own length."""
        return 1.5 * self.fs_hz / self.window_n


class Welch:
    """Streaming Welch PSD of one segment: feed samples in any blocks, then ``finish``.

    Parameters
    ----------
    fs_hz : float
        Sample rate, Hz.
    nperseg : int
        Samples per Hann segment (the FFT length); segments overlap by half.
    """

    def __init__(self, fs_hz: float, nperseg: int) -> None:
        from haac.vib import kernels

        self._frames = kernels.frames
        self._power = kernels.power
        self.fs_hz = float(fs_hz)
        self.nperseg = int(nperseg)
        self.hop = self.nperseg // 2
        self.window = scipy.signal.get_window("hann", self.nperseg).astype(np.float32)
        self.tail = np.empty(0)
        self.power = np.zeros(self.nperseg // 2 + 1)
        self.count = 0
        self._buf: npt.NDArray[np.float32] | None = None

    def feed(self, x: npt.ArrayLike) -> None:
        """Add samples; every complete segment is transformed, the rest (under one segment) is kept."""
        m, hop = self.nperseg, self.hop
        x = np.asarray(x, dtype=np.float64)
        t = len(self.tail)
        if t + len(x) < m:
            self.tail = np.concatenate((self.tail, x))
            return
        # segments that start in the tail: from a short joined buffer; the others straight from x
        head: Any = np.concatenate((self.tail, x[:m])) if t else None
        n_head = (t + hop - 1) // hop if t else 0
        n_head = min(n_head, (len(head) - m) // hop + 1) if t else 0
        if n_head:
            self._transform(head, 0, n_head)
        start = n_head * hop - t  # first segment start inside x
        count = (len(x) - start - m) // hop + 1 if len(x) - start >= m else 0
        if count > 0:
            self._transform(x, start, count)
        nxt = start + max(count, 0) * hop
        self.tail = np.concatenate((self.tail[t + nxt:] if nxt < 0 else self.tail[:0], x[max(nxt, 0):]))

    def _transform(self, x: F64, start: int, count: int) -> None:
        m = self.nperseg
        done = 0
        while done < count:
            k = min(FRAME_CHUNK, count - done)
            if self._buf is None or self._buf.shape[0] < k:
                self._buf = np.empty((min(FRAME_CHUNK, max(k, 8)), m), dtype=np.float32)
            fr = self._buf[:k]
            self._frames(x, start + done * self.hop, self.hop, k, self.window, fr)
            self._power(scipy.fft.rfft(fr, axis=1, workers=1), self.power)
            done += k
        self.count += count

    def finish(self) -> Psd | None:
        """The density (g^2/Hz), or None for fewer than 16 samples."""
        m = self.nperseg
        window_n = m
        power, count = self.power, self.count
        if count == 0:
            n = len(self.tail)
            if n < 16:
                return None
            w = scipy.signal.get_window("hann", n).astype(np.float32)
            fr = np.zeros((1, m), dtype=np.float32)
            fr[0, :n] = w * (self.tail - self.tail.mean())
            power = np.zeros(m // 2 + 1)
            self._power(scipy.fft.rfft(fr, axis=1), power)
            count, window_n, wsq = 1, n, float(np.sum(w.astype(np.float64) ** 2))
        else:
            wsq = float(np.sum(self.window.astype(np.float64) ** 2))
        dens = power / (count * self.fs_hz * wsq)
        dens[1:] *= 2.0
        if m % 2 == 0:
            dens[-1] /= 2.0  # the Nyquist bin has no negative-frequency twin
        return Psd(scipy.fft.rfftfreq(m, 1.0 / self.fs_hz), dens, count, m, window_n, self.fs_hz)


def pooled(psds: Sequence[Psd]) -> Psd | None:
    """Frame-weighted mean of PSDs on the same grid (segments at one speed)."""
    psds = [p for p in psds if p is not None]
    if not psds:
        return None
    total = sum(p.frames for p in psds)
    dens: F64 = sum(p.density * p.frames for p in psds) / total  # type: ignore[assignment]  # an array: p.density is one
    p0 = psds[0]
    return Psd(p0.f_hz, dens, total, p0.nperseg, min(p.window_n for p in psds), p0.fs_hz)


def trapezoid_gain(f_hz: npt.ArrayLike, fs_hz: float) -> F64:
    """Amplitude ratio trapezoid / exact integrator at f: x / tan(x), x = pi f / fs (0 at fs/2).

    Parameters
    ----------
    f_hz : array_like
        Frequencies, Hz.
    fs_hz : float
        Sample rate, Hz.
    """
    x = np.pi * np.asarray(f_hz, dtype=np.float64) / fs_hz
    with np.errstate(divide="ignore", invalid="ignore"):
        g = np.where(x == 0, 1.0, x / np.tan(np.where(x == 0, 1.0, x)))
    return np.where(x >= np.pi / 2 - 1e-12, 0.0, g)


def correction(psd: Psd | None, hp_sos: F64, fs_hz: float) -> tuple[float, float]:
    """(velocity, displacement) ratios exact / trapezoid of the chain's mean squares over this PSD.

    Weights: |H|^4 / (2 pi f)^2 and |H|^6 / (2 pi f)^4 (the chain's filters), with the trapezoid's
    gain squared (one integration) or to the fourth (two). 1.0 when the PSD is missing or empty.

    Parameters
    ----------
    psd : Psd or None
        The segment's acceleration PSD.
    hp_sos : numpy.ndarray
        The chain's high-pass (one pass) as second-order sections.
    fs_hz : float
        Sample rate, Hz.
    """
    if psd is None:
        return 1.0, 1.0
    gv, gd, t2 = _correction_weights(psd.nperseg, float(fs_hz), np.asarray(hp_sos, dtype=np.float64).tobytes())
    p = psd.density[1:]
    wv = p * gv
    wd = p * gd
    dv, dd = float(np.sum(wv * t2)), float(np.sum(wd * t2 * t2))
    rv = float(np.sum(wv)) / dv if dv > 0 else 1.0
    rd = float(np.sum(wd)) / dd if dd > 0 else 1.0
    return rv, rd


@functools.lru_cache(maxsize=8)
def _correction_weights(nperseg: int, fs_hz: float, hp_bytes: bytes) -> tuple[F64, F64, F64]:
    """|H|^4 / (2 pi f)^2, |H|^6 / (2 pi f)^4 and the trapezoid's gain squared on the PSD grid (without DC)."""
    f = scipy.fft.rfftfreq(nperseg, 1.0 / fs_hz)[1:]
    _, h = scipy.signal.sosfreqz(np.frombuffer(hp_bytes).reshape(-1, 6), worN=f, fs=fs_hz)
    h2 = np.abs(h) ** 2
    w = (2 * np.pi * f) ** 2
    return h2 ** 2 / w, h2 ** 3 / w ** 2, trapezoid_gain(f, fs_hz) ** 2


def peaks(psd: Psd | None, speed_rpm: float, lo_hz: float, n: int = N_PEAKS,
          order_tolerance: float | None = None) -> list[dict[str, Any]]:
    """The ``n`` strongest peaks of ``psd`` at or above ``lo_hz``, strongest first (list of dicts).

    Parameters
    ----------
    psd : Psd or None
        The spectrum (None gives no peaks).
    speed_rpm : float
        The motor speed, rpm: a peak's order is f / (speed_rpm / 60).
    lo_hz : float
        The lowest frequency searched, Hz (the high-pass cutoff).
    n : int
        Peaks to return at most.
    order_tolerance : float, optional
        How far from an integer order a peak still counts as it (default `order_tol`).

    Returns
    -------
    list of dict
        Per peak: f_hz, rms_g, amp_g, order, integer_order (or None), rms_vel_mm_s,
        density_g2_hz.
    """
    if psd is None:
        return []
    f, p = psd.f_hz, psd.density
    df = psd.resolution_hz
    k0 = max(int(math.ceil(lo_hz / df - 1e-9)), LOBE)
    k1 = len(p) - 1 - LOBE  # the Nyquist bin and its lobe are out
    if k1 <= k0:
        return []
    floor = float(np.median(p[k0:k1]))
    win = np.lib.stride_tricks.sliding_window_view(p, 2 * LOBE + 1)  # win[i] is centred on i + LOBE
    local_max = np.zeros(len(p), dtype=bool)
    local_max[LOBE:len(p) - LOBE] = p[LOBE:len(p) - LOBE] >= win.max(axis=1)
    cand = [k for k in np.flatnonzero(local_max) if k0 <= k < k1 and p[k] > PEAK_FLOOR * floor]
    out: list[dict[str, Any]] = []
    f_rot = speed_rpm / 60.0
    tol = order_tolerance if order_tolerance is not None else order_tol(psd, f_rot)
    for k in cand:
        lobe = p[k - LOBE:k + LOBE + 1]
        ms = float(np.sum(lobe)) * df
        fc = float(np.sum(lobe * f[k - LOBE:k + LOBE + 1]) / np.sum(lobe))
        rms = math.sqrt(ms)
        order = fc / f_rot if f_rot > 0 else None
        near: Any = round(order) if order is not None else None
        is_order = bool(order is not None and near >= 1 and abs(order - near) <= tol)
        out.append({"f_hz": fc, "rms_g": rms, "amp_g": math.sqrt(2.0) * rms, "order": order,
                    "integer_order": int(near) if is_order else None,
                    "rms_vel_mm_s": rms * G0_M_S2 * 1000.0 / (2 * math.pi * fc),
                    "density_g2_hz": float(p[k])})
    out.sort(key=lambda d: -d["rms_g"])
    return out[:n]


def order_tol(psd: Psd, f_rot_hz: float) -> float:
    """Tolerance on the order of a peak: one bin of the window's resolution, as an order.

    Parameters
    ----------
    psd : Psd
        The spectrum.
    f_rot_hz : float
        The rotation frequency, Hz (0 or less gives 0).
    """
    if f_rot_hz <= 0:
        return 0.0
    return psd.window_resolution_hz / f_rot_hz


def speed_locked_orders(rows: Sequence[tuple[float, Psd | None, list[dict[str, Any]]]],
                        min_speeds: int = 3) -> list[dict[str, Any]]:
    """Non-integer orders that recur: [{'order', 'n_speeds'}] from peaks at >= ``min_speeds`` speeds.

    A reducer's crank or pin orders are fractions of the motor speed (an RV reducer's crank
    turns Z/N times per motor turn): still orders, lines through the origin of the Campbell
    diagram. Peaks whose order agrees within the tolerance of both speeds (one bin each) are
    one order.

    Parameters
    ----------
    rows : sequence of (float, Psd or None, list of dict)
        Per speed: speed_rpm, its PSD and its peaks (`peaks`).
    min_speeds : int
        The fewest distinct speeds an order must have peaks at.
    """
    items = []
    for sp, psd, pks in rows:
        if psd is None or sp <= 0:
            continue
        tol = order_tol(psd, sp / 60.0)
        items += [(pk["order"], sp, tol) for pk in pks if pk["integer_order"] is None and pk["order"]]
    items.sort()
    out, i = [], 0
    while i < len(items):
        j = i + 1
        while j < len(items) and items[j][0] - items[j - 1][0] <= max(items[j][2], items[j - 1][2]):
            j += 1
        group = items[i:j]
        speeds = {g[1] for g in group}
        if len(speeds) >= min_speeds:
            w = np.array([1.0 / g[2] for g in group])
            out.append({"order": float(np.sum(w * [g[0] for g in group]) / np.sum(w)), "n_speeds": len(speeds)})
        i = j
    return out


def fixed_lines(psds: Sequence[tuple[float, Psd]], lo_hz: float, min_speeds: int = 3,
                orders: Sequence[float] = ()) -> list[dict[str, Any]]:
    """Fixed-frequency lines across speeds (the Campbell diagram's vertical lines).

    Each speed's PSD is divided by its median over [lo_hz, fs/2) (its floor), the bins
    within +-``LOBE`` of every integer order (and of the fractional ``orders``) are masked out, the rest is smoothed over +-``LOBE``
    bins; the background is the mean over the speeds, per bin, where at
    least ``min_speeds`` speeds are unmasked. A line is a local maximum of the
    background over +-10 % of its frequency (at least 2 x ``LOBE`` bins), at
    least ``LINE_FLOOR`` times the floor and ``LINE_PROMINENCE`` times the
    background at both ends of that neighbourhood: narrow, as a lightly
    damped mode (half-power width 2 zeta f) or a fixed excitation is, not a
    broad hump. Each line: its frequency (power-weighted centroid over the
    lobe), its height over the floor in dB, and the speeds at which it
    stands at least 3 dB over the floor (at least ``min_speeds`` of them).

    Parameters
    ----------
    psds : sequence of (float, Psd)
        Per speed: speed_rpm and its PSD, all on one grid (None PSDs are left out).
    lo_hz : float
        The lowest frequency searched, Hz (the high-pass cutoff).
    min_speeds : int
        The fewest speeds a line must stand out at (and the background needs unmasked).
    orders : sequence of float
        Fractional orders to mask out too (`speed_locked_orders`).
    """
    psds = [(sp, p) for sp, p in psds if p is not None]
    if len(psds) < min_speeds:
        return []
    p0 = psds[0][1]
    f, df = p0.f_hz, p0.resolution_hz
    nb = len(f)
    k0 = max(int(math.ceil(lo_hz / df - 1e-9)), LOBE)
    k1 = nb - 1 - LOBE
    if k1 - k0 < 4 * LOBE:
        return []
    ker = np.ones(2 * LOBE + 1)
    rows = []
    for sp, p in psds:
        r = p.density / max(float(np.median(p.density[k0:k1])), 1e-300)
        m = np.full(nb, np.nan)
        m[k0:k1] = r[k0:k1]
        fr = sp / 60.0
        if fr > 0:
            for k in [*range(1, int(f[-1] / fr) + 1), *orders]:
                c = int(round(k * fr / df))
                if c < nb:
                    m[max(c - LOBE, 0):c + LOBE + 1] = np.nan
        ok = ~np.isnan(m)
        num = np.convolve(np.where(ok, m, 0.0), ker, "same")
        den = np.convolve(ok.astype(float), ker, "same")
        rows.append(np.where(ok & (den > LOBE), num / np.maximum(den, 1.0), np.nan))
    s = np.array(rows)
    count = np.sum(~np.isnan(s), axis=0)
    with np.errstate(all="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            bg = np.where(count >= min_speeds, np.nanmean(s, axis=0), np.nan)
    lines = []
    speeds = [sp for sp, _ in psds]
    for k in range(k0, k1):
        b = bg[k]
        if not (b >= LINE_FLOOR):
            continue
        half = max(2 * LOBE, int(round(0.1 * f[k] / df)))
        lo, hi = max(k - half, 0), min(k + half, nb - 1)
        nb_vals = bg[lo:hi + 1]
        if np.nanmax(nb_vals) > b or np.any(bg[lo:k] == b) or np.any(bg[k + 1:hi + 1] == b):
            continue  # not the (first) maximum of its neighbourhood
        if not (b >= LINE_PROMINENCE * _edge(bg, lo, k, -1) and b >= LINE_PROMINENCE * _edge(bg, hi, k, 1)):
            continue
        lobe = slice(k - LOBE, k + LOBE + 1)
        w = np.nan_to_num(bg[lobe])
        fc = float(np.sum(w * f[lobe]) / np.sum(w)) if np.sum(w) > 0 else float(f[k])
        at = [speeds[i] for i in range(len(speeds)) if s[i, k] >= 2.0]
        if len(at) < min_speeds:
            continue  # one speed's tone, not a line
        lines.append({"f_hz": fc, "height_db": 10 * math.log10(b), "n_speeds": len(at), "speeds_rpm": at})
    return lines


def _edge(bg: F64, i: int, k: int, step: int) -> float:
    """The background at the neighbourhood's end i, or the nearest defined value towards k."""
    while np.isnan(bg[i]) and i != k:
        i -= step
    return bg[i]
