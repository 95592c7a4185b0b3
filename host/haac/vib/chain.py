"""The signal chain of one processing window, and its literal reference.

Per window ``x`` (acceleration in g, uniformly sampled at ``fs_hz``):

1. linear detrend (least squares: removes the mean and a linear zero drift);
2. zero-phase Butterworth high-pass (order ``order``, cutoff ``highpass_hz``
   per pass; forward + backward = |H|^2, twice the order in dB/decade):
   the acceleration whose RMS is reported;
3. integrate to velocity (trapezoid), high-pass again, integrate to
   displacement (trapezoid), high-pass again: the displacement in mm.

So the displacement sees |H|^6 and two trapezoid integrations, the same as
the literal chain ``sosfiltfilt -> cumulative_trapezoid -> sosfiltfilt ->
cumulative_trapezoid -> sosfiltfilt`` (``reference_chain`` below). The fast
chain groups the same linear filters into four passes (an LTI cascade may be
reordered; scipy's ``sosfilt`` costs about the same per sample for one to
four sections, so the number of passes decides the speed): forward HP and
backward HP give the acceleration (as the direct form ``lfilter(b, a)`` when
it matches the SOS cascade to 1e-7, which is 20 % faster per pass: the
default's does, to 4e-9); a backward pass through ``[HP, HP]`` and a
forward pass through ``[I*HP, I*HP]`` give the displacement, where ``I*HP``
is the trapezoid integrator merged exactly with one high-pass section. Every
integration is preceded by high-pass filtering (in the forward direction
and, for the first one, in both). Away from the window edges the fast and
the literal chain give the same numbers (the tests check 1e-6); near the
edges both are wrong, which is why ``edge_n`` samples are excluded at each
end of a window before RMS.

Edges: no padding; each filter pass starts from the steady state of its
first input sample (``sosfilt_zi``), integrators from zero. The start-up
transient decays within ``edge_s = 1.5 * order / highpass_hz`` seconds (3 s at
the defaults), point by point, to below 1e-5 of the RMS for the acceleration
and 5e-4 for the displacement, for orders 2-8 and cutoffs 0.5-5 Hz (6e-5 at
the defaults; measured, ``test_vib_chain`` checks it). Interior window
boundaries of a long segment get real data as margin, segment ends are
trimmed by the same amount.

Integration alternative (``integration='spectral'``): the displacement is the
inverse FFT of the filtered acceleration's spectrum times ``|H(f)|^4 / -(2 pi
f)^2`` (the same two extra zero-phase high-passes, but an exact integrator
instead of the trapezoid, which loses x/tan(x), x = pi f / fs, per
integration: 0.4 % at 26.7 Hz, 5 % at 100 Hz).

Spectrum cross-check (``check_spectrum``): band-limited mean square from a
Hann-windowed periodogram (Parseval) of the detrended, unfiltered window
interior, over ``[highpass_hz, fs/2]``; displacement weighted by
``(g0 / (2 pi f)^2)^2``. It shares no filter or integrator with the chain.
"""

import math
from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.signal
from scipy.integrate import cumulative_trapezoid

from haac.errors import UsageError
from haac.vib import G0_M_S2

MM_PER_M = 1000.0
MAX_WINDOW_N = 1 << 23   # block + 2 edges: 64 MB per array, the chain holds about seven (memory bound)
MAX_SECONDS = 1e6        # --settle-s, --min-rms-s: longer is no segment of a recording
MIN_HIGHPASS_NYQ = 1e-5  # lowest cutoff / Nyquist the filter design handles accurately
MAX_FS_HZ = 1e7          # sample rates above are not accelerometer recordings (and overflow sample counts)
# Slots of the sums a window returns (accumulated per segment).
N, SS_ACC, SS_DISP, SS_ACC_SPEC, SS_DISP_SPEC = range(5)
N_SUMS = 5


@dataclass(frozen=True)
class ChainConfig:
    """Everything that decides the numbers of a report (recorded in table.json)."""

    fs_hz: float = 800.0
    highpass_hz: float = 2.0       # Butterworth cutoff (-3 dB) of one pass
    order: int = 4                 # Butterworth order of one pass
    integration: str = "trapezoid"  # or "spectral"
    edge_s: float | None = None    # trimmed at window/segment edges; None: 1.5 * order / highpass_hz
    settle_s: float = 1.0          # dropped at each segment start (mechanical transient)
    min_rms_s: float = 2.0         # shortest RMS window a segment must leave
    block_s: float | None = None   # RMS block of one processing window; None: 2**19 samples
    check_spectrum: bool = False   # also compute the Parseval cross-check

    def validate(self):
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
        if self.integration not in ("trapezoid", "spectral"):
            raise UsageError(f"--integration must be trapezoid or spectral, got {self.integration!r}")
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
    def edge_auto_s(self):
        return 1.5 * self.order / self.highpass_hz

    @property
    def edge_n(self):
        s = self.edge_auto_s if self.edge_s is None else self.edge_s
        return int(math.ceil(s * self.fs_hz - 1e-6))

    @property
    def settle_n(self):
        return int(math.ceil(self.settle_s * self.fs_hz - 1e-6))

    @property
    def min_rms_n(self):
        return max(int(math.ceil(self.min_rms_s * self.fs_hz - 1e-6)), 1)

    @property
    def block_n(self):
        if self.block_s is None:
            return 1 << 19
        return int(round(self.block_s * self.fs_hz))

    @property
    def min_segment_n(self):
        """Samples a segment needs: settling + both edges + the minimum RMS window."""
        return self.settle_n + 2 * self.edge_n + self.min_rms_n

    def band(self):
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

    def as_dict(self):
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
        }


class Chain:
    """One configured chain; ``process`` is called once per window."""

    def __init__(self, cfg: ChainConfig):
        cfg.validate()
        self.cfg = cfg
        try:
            self._design(cfg)
        except (np.linalg.LinAlgError, ValueError, ZeroDivisionError) as e:
            raise UsageError(f"cannot design the order-{cfg.order} high-pass at {cfg.highpass_hz:g} Hz for "
                             f"fs = {cfg.fs_hz:g} Hz: {e}") from None

    def _design(self, cfg):
        fs = cfg.fs_hz
        self.hp = _double_zero_first(
            scipy.signal.butter(cfg.order, cfg.highpass_hz, btype="highpass", fs=fs, output="sos"))
        self.zi_hp = scipy.signal.sosfilt_zi(self.hp)
        # Displacement passes: backward [HP, HP] on the (reversed) acceleration,
        # then forward [I*HP, I*HP] where I*HP is the trapezoid integrator
        # merged with one high-pass section (its pole at z = 1 cancelled
        # against one of the high-pass zeros at z = 1, exactly): the same
        # transfer function as "integrate, then filter", without a marginally
        # stable section that would accumulate any DC before the filter.
        self.bwd_disp = np.vstack([self.hp, self.hp])
        self.zi_bwd_disp = scipy.signal.sosfilt_zi(self.bwd_disp)
        ihp = _merge_integrator(self.hp, fs, G0_M_S2 * MM_PER_M)
        self.fwd_disp = np.vstack([ihp, _merge_integrator(self.hp, fs, 1.0)])
        self.zi_fwd_disp = np.zeros((self.fwd_disp.shape[0], 2))
        b = self.hp[0, :3]
        # fold the detrend into the first pass's state when section 0 has a double zero at z = 1
        self._fold = bool(abs(b[0] + b[1] + b[2]) < 1e-12 * abs(b[0]) and abs(b[1] + 2 * b[2]) < 1e-12 * abs(b[0]))
        self._ramp = {}
        self._spec = {}
        self._hann = {}
        # The two acceleration passes use the direct form when it is exact enough (faster).
        self.tf_b, self.tf_a = scipy.signal.sos2tf(self.hp)
        self.zi_tf = scipy.signal.lfilter_zi(self.tf_b, self.tf_a)
        self._tf = False
        self._tf = self._direct_form_ok()

    # -- helpers cached by window length -----------------------------------
    def _centered_ramp(self, n):
        r = self._ramp.get(n)
        if r is None:
            r = np.arange(n, dtype=np.float64) - (n - 1) / 2.0
            if len(self._ramp) > 4:
                self._ramp.clear()
            self._ramp[n] = r
        return r

    def detrend(self, x):
        """x minus its least-squares line (new array)."""
        mean, slope = self._line(x)
        y = np.multiply(self._centered_ramp(len(x)), -slope)
        y += x
        y -= mean
        return y

    def _spectral_gain(self, nfft):
        g = self._spec.get(nfft)
        if g is None:
            f = scipy.fft.rfftfreq(nfft, 1.0 / self.cfg.fs_hz)
            _, h = scipy.signal.sosfreqz(self.hp, worN=f, fs=self.cfg.fs_hz)
            h2 = np.abs(h) ** 2
            w = 2 * np.pi * f
            g = np.zeros_like(f)
            g[1:] = -(G0_M_S2 * MM_PER_M) * h2[1:] ** 2 / w[1:] ** 2
            if len(self._spec) > 4:
                self._spec.clear()
            self._spec[nfft] = g
        return g

    def _hann_window(self, n):
        w = self._hann.get(n)
        if w is None:
            w = scipy.signal.get_window("hann", n, fftbins=True)
            nf = n  # rfft length
            f = scipy.fft.rfftfreq(nf, 1.0 / self.cfg.fs_hz)
            band = (f >= self.cfg.highpass_hz) & (f <= self.cfg.fs_hz / 2)
            c = np.where(band, 2.0, 0.0)
            c[0] = 1.0 if band[0] else 0.0
            if n % 2 == 0:
                c[-1] = 1.0 if band[-1] else 0.0
            wd = np.zeros_like(f)
            wd[1:] = (G0_M_S2 * MM_PER_M / (2 * np.pi * f[1:]) ** 2) ** 2
            norm = 1.0 / np.einsum("i,i->", w, w)  # sum over bins c|X|^2 / sum(w^2) = sum of squares
            w = (w, c * norm, c * wd * norm)
            if len(self._hann) > 4:
                self._hann.clear()
            self._hann[n] = w
        return w

    # -- the chain ---------------------------------------------------------
    def _line(self, x):
        """(mean, slope) of the least-squares line through x: line[k] = mean + slope * (k - (n - 1) / 2)."""
        n = len(x)
        mean = np.add.reduce(x) / n
        if n < 2:
            return mean, 0.0
        rr = n * (n * n - 1.0) / 12.0  # sum of the centred ramp squared
        return mean, np.einsum("i,i->", self._centered_ramp(n), x) / rr

    def _first_pass(self, x, need_y):
        """Detrend and the first forward high-pass: (y or None, u1).

        Detrending is folded into the initial state when the high-pass has a
        double zero at z = 1 (every Butterworth high-pass of order >= 2): it
        maps a line to exactly zero in steady state, so filtering x from the
        line's steady state (plus the usual step state for the first
        detrended sample) gives the same output as filtering x - line,
        without three passes over the window. Identical to rounding error
        (tested against the explicit path).
        """
        n = len(x)
        mean, slope = self._line(x)
        l0 = mean - slope * (n - 1) / 2.0  # the line at sample 0
        if need_y or not self._fold:
            y = np.multiply(self._centered_ramp(n), -slope)
            y += x
            y -= mean
            return y, self._hp_pass(y, y[0])
        return None, self._hp_pass(x, x[0] - l0, l0, slope)

    def _hp_pass(self, x, y0, l0=None, slope=0.0):
        """One forward high-pass pass from the steady state of the constant y0 (plus, with l0, of the
        line l[k] = l0 + slope k, which the filter maps to zero)."""
        if self._tf:
            b = self.tf_b
            zi = self.zi_tf * y0
            if l0 is not None:
                # DF-II transposed state under the line: zi[k-1] = sum_{j>=k} b_j l(k-1-j)
                m = len(b) - 1
                for k in range(1, m + 1):
                    zi[k - 1] += sum(b[j] * (l0 + slope * (k - 1 - j)) for j in range(k, m + 1))
            return scipy.signal.lfilter(b, self.tf_a, x, zi=zi)[0]
        zi = self.zi_hp * y0
        if l0 is not None:
            b0, _, b2 = self.hp[0, :3]
            zi[0, 0] -= b0 * l0            # section 0 under the line: z0[k] = -b0 l[k]
            zi[0, 1] += b2 * (l0 - slope)  # z1[k] = b2 l[k - 1]
        return scipy.signal.sosfilt(self.hp, x, zi=zi)[0]

    def _direct_form_ok(self):
        """Whether the direct form (b, a) of the high-pass matches its SOS cascade to 1e-7.

        scipy's ``lfilter`` runs a pass about 20 % faster than ``sosfilt``, but a
        direct form of high order or very low cutoff loses precision (order 4:
        4e-9 at 2 Hz, 6e-8 at 1 Hz, 2e-6 at 0.5 Hz, relative to the output's
        peak; the RMS agrees to 1e-10). Checked on a noisy ramp longer than
        the filter's memory; else the SOS cascade is used.
        """
        if self.cfg.order > 4:
            return False
        n = min(max(4 * self.cfg.edge_n, 4096), 1 << 16)
        x = np.random.default_rng(0).standard_normal(n) + np.linspace(1.0, 2.0, n)
        y1 = scipy.signal.sosfilt(self.hp, x, zi=self.zi_hp * x[0])[0]
        y2 = scipy.signal.lfilter(self.tf_b, self.tf_a, x, zi=self.zi_tf * x[0])[0]
        return bool(np.max(np.abs(y1 - y2)) <= 1e-7 * np.max(np.abs(y1)))

    def _run(self, x, need_y=False):
        """(y or None, acc reversed, disp): the chain on one window, edges not trimmed."""
        x = np.asarray(x, dtype=np.float64)
        y, u1 = self._first_pass(x, need_y)
        u1 = u1[::-1]  # backward passes run on the reversed signal
        acc_r = self._hp_pass(u1, u1[0])
        if self.cfg.integration == "spectral":
            acc = acc_r[::-1]
            nfft = scipy.fft.next_fast_len(2 * len(acc), real=True)
            disp = scipy.fft.irfft(scipy.fft.rfft(acc, nfft) * self._spectral_gain(nfft), nfft)[: len(acc)]
        else:
            w_r, _ = scipy.signal.sosfilt(self.bwd_disp, acc_r, zi=self.zi_bwd_disp * acc_r[0])
            disp, _ = scipy.signal.sosfilt(self.fwd_disp, w_r[::-1], zi=self.zi_fwd_disp)
        return y, acc_r, disp

    def filter_window(self, x, fold=True):
        """(detrended, acc_g, disp_mm) of a whole window, edges not trimmed.

        ``fold=False`` forces the explicit detrend (for tests); the detrended
        signal is returned either way.
        """
        saved = self._fold
        self._fold = self._fold and fold
        try:
            _, acc_r, disp = self._run(x)
        finally:
            self._fold = saved
        return self.detrend(np.asarray(x, dtype=np.float64)), acc_r[::-1], disp

    def process(self, x, left_n, right_n):
        """Sums over samples [left_n, len(x) - right_n) of one window.

        Returns a float64 array indexed by N, SS_ACC, SS_DISP, SS_ACC_SPEC,
        SS_DISP_SPEC (sums of squares; divide by N for the mean square).
        """
        out = np.zeros(N_SUMS)
        n = len(x)
        hi = n - right_n
        if hi <= left_n:
            return out
        y, acc_r, disp = self._run(x, need_y=self.cfg.check_spectrum)
        a = acc_r[right_n:n - left_n]  # contiguous: the same samples, reversed
        d = disp[left_n:hi]
        out[N] = hi - left_n
        out[SS_ACC] = np.einsum("i,i->", a, a)
        out[SS_DISP] = np.einsum("i,i->", d, d)
        if self.cfg.check_spectrum:
            seg = y[left_n:hi]
            w, ca, cd = self._hann_window(len(seg))
            p = np.abs(scipy.fft.rfft(seg * w)) ** 2
            out[SS_ACC_SPEC] = np.einsum("i,i->", ca, p)
            out[SS_DISP_SPEC] = np.einsum("i,i->", cd, p)
        return out


def _double_zero_first(sos):
    """The same cascade with a section that has a double zero at z = 1 first (if any).

    Sections of a cascade commute; odd orders put the first-order section
    first, which would disable the folded detrend (see ``_first_pass``).
    """
    sos = np.array(sos, dtype=np.float64)
    for i, b in enumerate(sos[:, :3]):
        if abs(b[0] + b[1] + b[2]) < 1e-12 * abs(b[0]) and abs(b[1] + 2 * b[2]) < 1e-12 * abs(b[0]):
            if i:
                sos = np.vstack([sos[i:i + 1], sos[:i], sos[i + 1:]])
            break
    return sos


def _merge_integrator(hp, fs_hz, gain):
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


def reference_chain(x, fs_hz, highpass_hz=2.0, order=4, padlen=None):
    """The literal chain, step by step with scipy (slow; for tests and docs).

    detrend (linear) -> sosfiltfilt -> cumulative_trapezoid -> sosfiltfilt ->
    cumulative_trapezoid -> sosfiltfilt. Returns (acc_g, vel_mm_s, disp_mm).
    ``padlen`` defaults to the chain's edge length; ends are still wrong within
    about that distance and must be trimmed.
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


def trapezoid_gain(f_hz, fs_hz):
    """Amplitude ratio trapezoid / exact integrator at f: x / tan(x), x = pi f / fs."""
    x = np.pi * np.asarray(f_hz, dtype=np.float64) / fs_hz
    return np.where(x == 0, 1.0, x / np.tan(np.where(x == 0, 1.0, x)))


def butter_gain(f_hz, fs_hz, highpass_hz=2.0, order=4):
    """|H(f)| of one pass of the digital Butterworth high-pass."""
    hp = scipy.signal.butter(order, highpass_hz, btype="highpass", fs=fs_hz, output="sos")
    _, h = scipy.signal.sosfreqz(hp, worN=np.atleast_1d(np.asarray(f_hz, dtype=np.float64)), fs=fs_hz)
    return np.abs(h)


_ALLOCATOR_TUNED = False


def tune_allocator():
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
