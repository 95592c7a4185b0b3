"""The signal chain of one processing window, and its literal reference.

Per window ``x`` (acceleration in g, uniformly sampled at ``fs_hz``):

1. linear detrend (least squares: removes the mean and a linear zero drift);
2. zero-phase Butterworth high-pass (order ``order``, cutoff ``highpass_hz``
   per pass; forward + backward = |H|^2, twice the order in dB/decade):
   the acceleration whose RMS is reported;
3. integrate to velocity (trapezoid), high-pass again (zero-phase): the
   velocity in mm/s; integrate to displacement (trapezoid), high-pass
   again: the displacement in mm.

So the velocity sees |H|^4 and one trapezoid integration, the displacement
|H|^6 and two, the same as the literal chain ``sosfiltfilt ->
cumulative_trapezoid -> sosfiltfilt -> cumulative_trapezoid -> sosfiltfilt``
(``reference_chain`` below). The fast chain groups the same linear filters
into three passes over the window (an LTI cascade may be reordered),
compiled with numba (``haac.vib.kernels``): a forward pass computes u =
HP(x - line) and v = I*HP(u), where ``I*HP`` is the trapezoid integrator
merged exactly with one high-pass section; a backward pass gives acc =
HP(u), vel = HP^2(v) and w = HP^3(v); a last forward pass disp = I*HP(w).
Every integration is preceded by high-pass filtering in the forward
direction.
Away from the window edges the fast and the literal chain give the same
numbers (the tests check 1e-6); near the edges both are wrong, which is why
``edge_n`` samples are excluded at each end of a window before RMS.

Edges: no padding; each high-pass starts from the steady state of its first
input sample (``sosfilt_zi``), integrators from zero. The start-up transient
decays within ``edge_s = 1.5 * order / highpass_hz`` seconds (3 s at the
defaults), point by point, to below 1e-5 of the RMS for the acceleration and
5e-4 for the displacement, for orders 2-8 and cutoffs 0.5-5 Hz (measured,
``test_vib_chain`` checks it). Interior window boundaries of a long segment
get real data as margin, segment ends are trimmed by the same amount.

Integration (``integration``):

* ``corrected`` (default): the trapezoid chain, whose velocity and
  displacement mean squares are then multiplied per segment by the ratio of
  the exact to the trapezoid integrator's power over the segment's Welch
  spectrum (``haac.vib.spectrum.correction``). The trapezoid's gain is
  x/tan(x), x = pi f / fs, per integration, exactly, with no phase error;
  the ratio is close to 1 (1.030 in amplitude for displacement at 53 Hz and
  800 Hz), so
  the spectrum's own errors hardly enter it;
* ``trapezoid``: the chain as it is, for comparison with tools that
  integrate that way (-2.9 % displacement at 53 Hz, 800 Hz);
* ``spectral``: velocity and displacement are the inverse FFT of the
  filtered acceleration's spectrum times ``|H(f)|^2 / (j 2 pi f)`` and
  ``|H(f)|^4 / -(2 pi f)^2`` (the same extra zero-phase high-passes, an exact
  integrator); slow.

Spectrum cross-check (``check_spectrum``): band-limited mean square from a
Hann-windowed periodogram (Parseval) of the detrended, unfiltered window
interior, over ``[highpass_hz, fs/2]``; velocity weighted by
``(g0 / (2 pi f))^2``, displacement by ``(g0 / (2 pi f)^2)^2``. It shares no
filter or integrator with the chain.
"""

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.fft
import scipy.signal
from scipy.integrate import cumulative_trapezoid

from haac.errors import UsageError
from haac.vib import G0_M_S2

F64 = npt.NDArray[np.float64]

MM_PER_M = 1000.0
MAX_WINDOW_N = 1 << 23   # block + 2 edges: 64 MB per array, the chain holds about seven (memory bound)
MAX_SECONDS = 1e6        # --settle-s, --min-rms-s: longer is no segment of a recording
MIN_HIGHPASS_NYQ = 1e-5  # lowest cutoff / Nyquist the filter design handles accurately
MAX_FS_HZ = 1e7          # sample rates above are not accelerometer recordings (and overflow sample counts)
INTEGRATIONS = ("corrected", "trapezoid", "spectral")
# Slots of the sums a window returns (accumulated per segment): sample count, sums of squares of the
# chain's acceleration (g), velocity (mm/s), displacement (mm), and of the Parseval cross-check.
N, SS_ACC, SS_VEL, SS_DISP, SS_ACC_SPEC, SS_VEL_SPEC, SS_DISP_SPEC = range(7)
N_SUMS = 7


@dataclass(frozen=True)
class ChainConfig:
    """Everything that decides the numbers of a report (recorded in table.json)."""

    fs_hz: float = 800.0
    highpass_hz: float = 2.0       # Butterworth cutoff (-3 dB) of one pass
    order: int = 4                 # Butterworth order of one pass
    integration: str = "corrected"  # or "trapezoid", "spectral" (INTEGRATIONS)
    edge_s: float | None = None    # trimmed at window/segment edges; None: 1.5 * order / highpass_hz
    settle_s: float = 1.0          # dropped at each segment start (mechanical transient)
    min_rms_s: float = 2.0         # shortest RMS window a segment must leave
    block_s: float | None = None   # RMS block of one processing window; None: 2**19 samples
    check_spectrum: bool = False   # also compute the Parseval cross-check
    psd_resolution_hz: float = 0.5  # Welch segments: the shortest power of two with fs / n below this

    def validate(self) -> None:
        """Raise UsageError on a setting no chain can use (one line naming it)."""
        if not (math.isfinite(self.fs_hz) and self.fs_hz > 0):
            raise UsageError(f"sample rate must be positive, got {self.fs_hz:g} Hz")
        if self.fs_hz > MAX_FS_HZ:
            raise UsageError(f"sample rate {self.fs_hz:g} Hz is above {MAX_FS_HZ:g} Hz")
        nyq = self.fs_hz / 2
        if not (math.isfinite(self.highpass_hz) and 0 < self.highpass_hz < 0.5 * nyq):
            raise UsageError(f"--highpass-hz must be in (0, {0.5 * nyq:g}) Hz at fs = {self.fs_hz:g} Hz, "
                             f"got {self.highpass_hz:g}")
        if self.highpass_hz < MIN_HIGHPASS_NYQ * nyq:
            raise UsageError(f"--highpass-hz must be at least {MIN_HIGHPASS_NYQ * nyq:.3g} Hz at fs = "
                             f"{self.fs_hz:g} Hz (1e-5 of Nyquist), got {self.highpass_hz:g}")
        if not (1 <= self.order <= 10):
            raise UsageError(f"--order must be 1..10, got {self.order}")
        if self.integration not in INTEGRATIONS:
            raise UsageError(f"--integration must be one of {', '.join(INTEGRATIONS)}, got {self.integration!r}")
        if not (math.isfinite(self.psd_resolution_hz) and self.fs_hz / (1 << 20) <= self.psd_resolution_hz
                <= self.fs_hz / 16):
            raise UsageError(f"--psd-resolution must be in [{self.fs_hz / (1 << 20):.3g}, {self.fs_hz / 16:g}] Hz "
                             f"at fs = {self.fs_hz:g} Hz, got {self.psd_resolution_hz:g}")
        for name in ("edge_s", "settle_s", "min_rms_s", "block_s"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v >= 0):
                raise UsageError(f"--{name.replace('_', '-')} must be >= 0, got {v:g}")
        if self.min_rms_s <= 0:
            raise UsageError("--min-rms-s must be > 0")
        for name in ("settle_s", "min_rms_s", "edge_s", "block_s"):
            v = getattr(self, name)
            if v is not None and v > MAX_SECONDS:
                raise UsageError(f"--{name.replace('_', '-')} must be at most {MAX_SECONDS:g} s, got {v:g}")
        if self.block_s is not None and self.block_s * self.fs_hz < 1024:
            raise UsageError("--block-s must be at least 1024 samples")
        edge = self.edge_auto_s if self.edge_s is None else self.edge_s
        window = ((1 << 19) if self.block_s is None else self.block_s * self.fs_hz) + 2 * edge * self.fs_hz
        if window > MAX_WINDOW_N:
            raise UsageError(f"processing window of {window:.4g} samples (--block-s + 2 x edge {edge:.4g} s"
                             f"{', edge = 1.5 x order / --highpass-hz' if self.edge_s is None else ''}) exceeds "
                             f"{MAX_WINDOW_N} samples at {self.fs_hz:g} Hz (memory bound): use a smaller --block-s, "
                             "--edge-s or a higher --highpass-hz")

    @property
    def edge_auto_s(self) -> float:
        """The filter's settling edge when not set: 1.5 order / high-pass frequency, seconds."""
        return 1.5 * self.order / self.highpass_hz

    @property
    def edge_n(self) -> int:
        """Samples dropped at each edge of a segment."""
        s = self.edge_auto_s if self.edge_s is None else self.edge_s
        return int(math.ceil(s * self.fs_hz - 1e-6))

    @property
    def settle_n(self) -> int:
        """Samples skipped after a speed change."""
        return int(math.ceil(self.settle_s * self.fs_hz - 1e-6))

    @property
    def min_rms_n(self) -> int:
        """The fewest samples an RMS is computed over."""
        return max(int(math.ceil(self.min_rms_s * self.fs_hz - 1e-6)), 1)

    @property
    def block_n(self) -> int:
        """Samples per processing block."""
        if self.block_s is None:
            return 1 << 19
        return int(round(self.block_s * self.fs_hz))

    @property
    def psd_nperseg(self) -> int:
        """Samples per Welch segment: the smallest power of two with fs / n <= psd_resolution_hz."""
        return 1 << max(4, math.ceil(math.log2(self.fs_hz / self.psd_resolution_hz) - 1e-9))

    @property
    def min_segment_n(self) -> int:
        """Samples a segment needs: settling + both edges + the minimum RMS window."""
        return self.settle_n + 2 * self.edge_n + self.min_rms_n

    def band(self) -> dict[str, Any]:
        """The band actually used, for the report."""
        f3 = self.highpass_hz * (math.sqrt(2.0) - 1.0) ** (-1.0 / (2 * self.order))
        return {
            "highpass_hz": self.highpass_hz,
            "highpass_order_per_pass": self.order,
            "zero_phase": True,
            "accel_minus3db_hz": f3,  # |H|^2 = 1/sqrt(2): -3 dB of the zero-phase pair
            "upper_hz": self.fs_hz / 2,  # no low-pass: up to Nyquist
            "note": f"acceleration: |H|^2 (-6 dB at {self.highpass_hz:g} Hz, -3 dB at {f3:.3g} Hz); "
                    f"displacement: |H|^6 and two integrations; upper edge fs/2 = {self.fs_hz / 2:g} Hz",
        }

    def as_dict(self) -> dict[str, Any]:
        """The settings as JSON-ready values."""
        return {
            "fs_hz": self.fs_hz,
            "highpass_hz": self.highpass_hz,
            "order": self.order,
            "integration": self.integration,
            "edge_s": self.edge_n / self.fs_hz,
            "settle_s": self.settle_n / self.fs_hz,
            "min_rms_s": self.min_rms_n / self.fs_hz,
            "block_n": self.block_n,
            "check_spectrum": self.check_spectrum,
            "psd_nperseg": self.psd_nperseg,
            "psd_resolution_hz": self.fs_hz / self.psd_nperseg,
        }


class Chain:
    """One configured chain; ``process`` is called once per window."""

    def __init__(self, cfg: ChainConfig) -> None:
        cfg.validate()
        self.cfg = cfg
        try:
            self._design(cfg)
        except (np.linalg.LinAlgError, ValueError, ZeroDivisionError) as e:
            raise UsageError(f"cannot design the order-{cfg.order} high-pass at {cfg.highpass_hz:g} Hz for "
                             f"fs = {cfg.fs_hz:g} Hz: {e}") from None
        from haac.vib import kernels

        self._forward, self._backward, self._integrate = kernels.cascade(self.hp.shape[0])

    def _design(self, cfg: ChainConfig) -> None:
        fs = cfg.fs_hz
        self.hp = _double_zero_first(
            scipy.signal.butter(cfg.order, cfg.highpass_hz, btype="highpass", fs=fs, output="sos"))
        self.zi_hp = scipy.signal.sosfilt_zi(self.hp)
        # I*HP: the trapezoid integrator (T/2)(1 + z^-1)/(1 - z^-1) merged with the first high-pass
        # section, its pole at z = 1 cancelled against one of the section's zeros at z = 1 (exactly):
        # the transfer function of "integrate, then filter" without a marginally stable section that
        # would accumulate any DC before the filter. The g -> mm/s^2 gain is applied to its input.
        self.ihp = np.vstack([_merge_integrator(self.hp, fs, 1.0)[:1], self.hp[1:]])
        self.zi_vel = scipy.signal.sosfilt_zi(np.vstack([self.hp] * 3))  # the backward cascade of v: HP^2, then HP
        self._work: dict[int, tuple[F64, F64, F64]] = {}
        self._ramp: dict[int, F64] = {}
        self._spec: dict[int, tuple[npt.NDArray[np.complex128], F64]] = {}
        self._hann: dict[int, tuple[F64, F64, F64, F64]] = {}

    # -- helpers cached by window length -----------------------------------
    def _centered_ramp(self, n: int) -> F64:
        r = self._ramp.get(n)
        if r is None:
            r = np.arange(n, dtype=np.float64) - (n - 1) / 2.0
            if len(self._ramp) > 4:
                self._ramp.clear()
            self._ramp[n] = r
        return r

    def _buffers(self, n: int) -> tuple[F64, F64, F64]:
        w = self._work.get(n)
        if w is None:
            if len(self._work) > 2:
                self._work.clear()
            w = self._work[n] = (np.empty(n), np.empty(n), np.empty(n))
        return w

    def detrend(self, x: F64) -> F64:
        """x minus its least-squares line (new array)."""
        mean, slope = self._line(x)
        y = np.multiply(self._centered_ramp(len(x)), -slope)
        y += x
        y -= mean
        return y

    def _spectral_gains(self, nfft: int) -> tuple[npt.NDArray[np.complex128], F64]:
        """(velocity, displacement) gains on the rfft grid: |H|^2 g0/(j w), |H|^4 g0/-(w^2)."""
        g = self._spec.get(nfft)
        if g is None:
            f = scipy.fft.rfftfreq(nfft, 1.0 / self.cfg.fs_hz)
            _, h = scipy.signal.sosfreqz(self.hp, worN=f, fs=self.cfg.fs_hz)
            h2 = np.abs(h) ** 2
            w = 2 * np.pi * f
            gv = np.zeros(len(f), dtype=np.complex128)
            gd = np.zeros(len(f))
            gv[1:] = (G0_M_S2 * MM_PER_M) * h2[1:] / (1j * w[1:])
            gd[1:] = -(G0_M_S2 * MM_PER_M) * h2[1:] ** 2 / w[1:] ** 2
            if len(self._spec) > 4:
                self._spec.clear()
            g = self._spec[nfft] = (gv, gd)
        return g

    def _hann_window(self, n: int) -> tuple[F64, F64, F64, F64]:
        w = self._hann.get(n)
        if w is None:
            w = scipy.signal.get_window("hann", n, fftbins=True)
            f = scipy.fft.rfftfreq(n, 1.0 / self.cfg.fs_hz)
            band = (f >= self.cfg.highpass_hz) & (f <= self.cfg.fs_hz / 2)
            c = np.where(band, 2.0, 0.0)
            c[0] = 1.0 if band[0] else 0.0
            if n % 2 == 0:
                c[-1] = 1.0 if band[-1] else 0.0
            wv = np.zeros_like(f)
            wd = np.zeros_like(f)
            wv[1:] = (G0_M_S2 * MM_PER_M / (2 * np.pi * f[1:])) ** 2
            wd[1:] = (G0_M_S2 * MM_PER_M / (2 * np.pi * f[1:]) ** 2) ** 2
            norm = 1.0 / np.einsum("i,i->", w, w)  # sum over bins c|X|^2 / sum(w^2) = sum of squares
            w = (w, c * norm, c * wv * norm, c * wd * norm)
            if len(self._hann) > 4:
                self._hann.clear()
            self._hann[n] = w
        return w

    # -- the chain ---------------------------------------------------------
    def _line(self, x: F64) -> tuple[float, float]:
        """(mean, slope) of the least-squares line through x: line[k] = mean + slope * (k - (n - 1) / 2)."""
        n = len(x)
        mean = np.add.reduce(x) / n
        if n < 2:
            return mean, 0.0
        rr = n * (n * n - 1.0) / 12.0  # sum of the centred ramp squared
        return mean, np.einsum("i,i->", self._centered_ramp(n), x) / rr

    def _run(self, x: npt.ArrayLike, lo: int, hi: int, fold: bool = True) -> tuple[F64, F64, F64, F64]:
        """The chain on one window: (acc, vel, disp) arrays over the whole window (edges not trimmed;
        work buffers, overwritten by the next call) and their sums of squares over [lo, hi).

        The detrend is part of the forward pass (``fold``); ``fold=False`` detrends first (for tests).
        """
        x = np.ascontiguousarray(x, dtype=np.float64)
        if fold:
            mean, slope = self._line(x)
        else:
            x, mean, slope = self.detrend(x), 0.0, 0.0
        u, v, d = self._buffers(len(x))
        ss = np.zeros(3)
        self._forward(x, mean, slope, self.hp, self.ihp, self.zi_hp, G0_M_S2 * MM_PER_M, u, v)
        self._backward(u, v, d, self.hp, self.zi_hp, self.zi_vel, lo, hi, ss)
        ss[2] = self._integrate(d, self.hp, self.ihp, lo, hi)
        if self.cfg.integration == "spectral":
            nfft = scipy.fft.next_fast_len(2 * len(x), real=True)
            gv, gd = self._spectral_gains(nfft)
            spec = scipy.fft.rfft(u, nfft)
            v = scipy.fft.irfft(spec * gv, nfft)[: len(x)]
            d = scipy.fft.irfft(spec * gd, nfft)[: len(x)]
            ss[1] = np.einsum("i,i->", v[lo:hi], v[lo:hi])
            ss[2] = np.einsum("i,i->", d[lo:hi], d[lo:hi])
        return u, v, d, ss

    def filter_window(self, x: npt.ArrayLike, fold: bool = True,
                      velocity: bool = False) -> tuple[F64, ...]:
        """(detrended, acc_g, disp_mm) of a whole window, edges not trimmed; with ``velocity``
        (detrended, acc_g, vel_mm_s, disp_mm).

        Parameters
        ----------
        x : array_like
            The window's acceleration, g.
        fold : bool
            Detrend inside the first pass; False detrends before the passes (for tests). The
            detrended signal is returned either way.
        velocity : bool
            Also return the velocity.
        """
        x = np.asarray(x, dtype=np.float64)
        acc, vel, disp, _ = self._run(x, 0, 0, fold)
        out = (self.detrend(x), acc.copy(), vel.copy(), disp.copy())
        return out if velocity else (out[0], out[1], out[3])

    def process(self, x: F64, left_n: int, right_n: int) -> F64:
        """Sums over samples [left_n, len(x) - right_n) of one window.

        Parameters
        ----------
        x : numpy.ndarray
            The window's acceleration, g, with its margins.
        left_n, right_n : int
            Samples at the start and at the end that are filtered but left out of the sums
            (edges, settling).

        Returns
        -------
        numpy.ndarray
            float64, indexed by N, SS_ACC, SS_VEL, SS_DISP, SS_ACC_SPEC, SS_VEL_SPEC,
            SS_DISP_SPEC (sums of squares of g, mm/s, mm; divide by N for the mean square);
            zeros if no sample is left; the _SPEC slots only with ``check_spectrum``.
        """
        out = np.zeros(N_SUMS)
        n = len(x)
        hi = n - right_n
        if hi <= left_n:
            return out
        _, _, _, ss = self._run(x, left_n, hi)
        out[N] = hi - left_n
        out[SS_ACC], out[SS_VEL], out[SS_DISP] = ss
        if self.cfg.check_spectrum:
            seg = self.detrend(np.asarray(x, dtype=np.float64))[left_n:hi]
            w, ca, cv, cd = self._hann_window(len(seg))
            p = np.abs(scipy.fft.rfft(seg * w)) ** 2
            out[SS_ACC_SPEC] = np.einsum("i,i->", ca, p)
            out[SS_VEL_SPEC] = np.einsum("i,i->", cv, p)
            out[SS_DISP_SPEC] = np.einsum("i,i->", cd, p)
        return out


def _double_zero_first(sos: F64) -> F64:
    """The same cascade with a section that has a double zero at z = 1 first (if any).

    Sections of a cascade commute; odd orders put the first-order section
    first. The second-order section goes first, so the integrator is merged
    with it and the same section order serves every order.
    """
    sos = np.array(sos, dtype=np.float64)
    for i, b in enumerate(sos[:, :3]):
        if abs(b[0] + b[1] + b[2]) < 1e-12 * abs(b[0]) and abs(b[1] + 2 * b[2]) < 1e-12 * abs(b[0]):
            if i:
                sos = np.vstack([sos[i:i + 1], sos[:i], sos[i + 1:]])
            break
    return sos


def _merge_integrator(hp: F64, fs_hz: float, gain: float) -> F64:
    """SOS of I(z) * HP(z): divide one section's zero at z = 1 out, multiply by the trapezoid.

    I(z) = (gain / (2 fs)) (1 + z^-1) / (1 - z^-1). A section numerator with a
    root at z = 1 is (1 - z^-1)(c0 + c1 z^-1) with c0 = b0, c1 = -b2 (second
    order) or c1 = 0 (first order, b2 = 0).
    """
    sos = np.array(hp, dtype=np.float64, copy=True)
    b0, b1, b2 = sos[0, :3]
    if not math.isclose(b0 + b1 + b2, 0.0, abs_tol=1e-12 * max(abs(b0), 1.0)):
        raise ValueError("high-pass section has no zero at z = 1")
    c0, c1 = b0, -b2
    k = gain * 0.5 / fs_hz
    sos[0, :3] = [k * c0, k * (c0 + c1), k * c1]
    return sos


def reference_chain(x: npt.ArrayLike, fs_hz: float, highpass_hz: float = 2.0, order: int = 4,
                    padlen: int | None = None) -> tuple[F64, F64, F64]:
    """The literal chain, step by step with scipy (slow; for tests and docs).

    detrend (linear) -> sosfiltfilt -> cumulative_trapezoid -> sosfiltfilt ->
    cumulative_trapezoid -> sosfiltfilt.

    Parameters
    ----------
    x : array_like
        Acceleration, g.
    fs_hz : float
        Sample rate, Hz.
    highpass_hz : float
        Cutoff of one pass of the Butterworth high-pass, Hz.
    order : int
        Order of one pass.
    padlen : int or None
        sosfiltfilt's padding, samples (at most len(x) - 1); None for the chain's edge length
        1.5 order / highpass_hz. Ends are still wrong within about that distance and must be
        trimmed.

    Returns
    -------
    tuple of numpy.ndarray
        (acc_g, vel_mm_s, disp_mm).
    """
    x = np.asarray(x, dtype=np.float64)
    hp = scipy.signal.butter(order, highpass_hz, btype="highpass", fs=fs_hz, output="sos")
    if padlen is None:
        padlen = int(math.ceil(1.5 * order / highpass_hz * fs_hz))
    padlen = min(padlen, len(x) - 1)
    acc = scipy.signal.sosfiltfilt(hp, scipy.signal.detrend(x, type="linear"), padlen=padlen)
    vel = cumulative_trapezoid(acc * G0_M_S2 * MM_PER_M, dx=1.0 / fs_hz, initial=0.0)
    vel = scipy.signal.sosfiltfilt(hp, vel, padlen=padlen)
    disp = cumulative_trapezoid(vel, dx=1.0 / fs_hz, initial=0.0)
    disp = scipy.signal.sosfiltfilt(hp, disp, padlen=padlen)
    return acc, vel, disp


def trapezoid_gain(f_hz: npt.ArrayLike, fs_hz: float) -> F64:
    """Amplitude ratio trapezoid / exact integrator at f: x / tan(x), x = pi f / fs.

    Parameters
    ----------
    f_hz : array_like
        Frequencies, Hz.
    fs_hz : float
        Sample rate, Hz.
    """
    x = np.pi * np.asarray(f_hz, dtype=np.float64) / fs_hz
    return np.where(x == 0, 1.0, x / np.tan(np.where(x == 0, 1.0, x)))


def butter_gain(f_hz: npt.ArrayLike, fs_hz: float, highpass_hz: float = 2.0, order: int = 4) -> F64:
    """|H(f)| of one pass of the digital Butterworth high-pass.

    Parameters
    ----------
    f_hz : array_like
        Frequencies, Hz.
    fs_hz : float
        Sample rate, Hz.
    highpass_hz : float
        Cutoff (-3 dB), Hz.
    order : int
        Order of the pass.
    """
    hp = scipy.signal.butter(order, highpass_hz, btype="highpass", fs=fs_hz, output="sos")
    _, h = scipy.signal.sosfreqz(hp, worN=np.atleast_1d(np.asarray(f_hz, dtype=np.float64)), fs=fs_hz)
    return np.abs(h)


_ALLOCATOR_TUNED = False


def tune_allocator() -> bool:
    """Keep freed window-sized arrays in the process heap (glibc only; else a no-op).

    Each window allocates a few arrays of about 1 MB. By default glibc hands
    such blocks back to the kernel when they are freed, and every new window
    then pays a page fault per 4 KiB page (measured: about a third of the
    chain's time in this VM). Raising the mmap and trim thresholds lets the
    heap reuse them. Process-wide; called by the CLI and the benchmark, not
    on import. The memory bound is unchanged: the same arrays are live.
    """
    global _ALLOCATOR_TUNED
    if _ALLOCATOR_TUNED:
        return True
    try:
        import ctypes
        import ctypes.util

        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        m_trim_threshold, m_mmap_threshold = -1, -3
        ok = libc.mallopt(m_mmap_threshold, 32 << 20) == 1 and libc.mallopt(m_trim_threshold, 128 << 20) == 1
    except (OSError, AttributeError):
        ok = False
    _ALLOCATOR_TUNED = ok
    return ok
