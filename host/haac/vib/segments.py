"""Constant-speed segments, processed in bounded-memory windows.

A segment is a run of samples with the same speed (CSV: the ``speed_rpm``
column, rounded to the speed step; candump: the speed and segment number of
the last SegmentInfo). Per segment:

* the first ``settle_s`` are dropped (the transient after a speed change);
* the rest is cut into windows of ``block_n + 2 * edge_n`` samples that
  overlap by ``2 * edge_n``; each window goes through the chain and adds the
  sums of squares of its middle ``block_n`` samples, so the RMS blocks tile
  the segment without gaps or overlap and every RMS sample has at least
  ``edge_n`` real samples (or the segment edge, trimmed) on both sides;
* the first and last ``edge_n`` samples of the segment (after settling) are
  trimmed: they carry the filters' start-up transients;
* a segment must leave at least ``min_rms_n`` samples, else the file is
  rejected naming the segment's first line (or, with ``short='skip'``, the
  segment is listed as excluded);
* every sample after settling also feeds the segment's Welch spectrum
  (``haac.vib.spectrum.Welch``), which gives the peaks, the Campbell diagram
  and, for ``integration='corrected'``, the ratio that removes the
  trapezoid integrator's loss from the velocity and displacement.

Memory: one window buffer of ``block_n + 2 * edge_n`` float64 (4.2 MB at the
defaults), the chain's three work arrays of the window size (13 MB) and the
spectrum's sums (nperseg / 2 + 1 bins), independent of the segment's length.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, cast

import numpy as np
import numpy.typing as npt

from haac.errors import UsageError
from haac.vib import spectrum
from haac.vib.chain import (N, N_SUMS, SS_ACC, SS_ACC_SPEC, SS_DISP, SS_DISP_SPEC, SS_VEL, SS_VEL_SPEC, Chain,
                            ChainConfig)

if TYPE_CHECKING:
    from haac.vib.readers import Reader, SegmentMeta


@dataclass
class SegmentResult:
    """The chain's sums over one speed segment of a recording."""
    meta: SegmentMeta
    n_samples: int               # all samples of the segment
    sums: np.ndarray             # chain sums over the RMS samples
    excluded: str | None = None  # reason, or None when the segment counts
    psd: object = None           # spectrum.Psd of the samples after settling
    corr_vel: float = 1.0        # mean-square ratio exact / chain integrator (1 unless 'corrected')
    corr_disp: float = 1.0

    @property
    def n_rms(self) -> int:
        """The samples the RMS values are over."""
        return int(self.sums[N])

    def rms(self, slot: int) -> float:
        """The RMS of chain output `slot` (nan without samples).

        Parameters
        ----------
        slot : int
            The output (acceleration, velocity, displacement).
        """
        return float(np.sqrt(self.sums[slot] / self.sums[N])) if self.sums[N] > 0 else float("nan")


class SegmentProcessor:
    """Feeds one segment's samples through the chain, window by window.

    Parameters
    ----------
    chain : Chain
        The configured chain (its settings give the settling, edges, block and Welch sizes).
    meta : SegmentMeta
        The segment (its speed and first line).
    """

    def __init__(self, chain: Chain, meta: SegmentMeta) -> None:
        cfg = chain.cfg
        self.chain = chain
        self.meta = meta
        self.edge = cfg.edge_n
        self.settle_left = cfg.settle_n
        self.buf = np.empty(cfg.block_n + 2 * self.edge)
        self.fill = 0
        self.n = 0
        self.sums = np.zeros(N_SUMS)
        self.welch = spectrum.Welch(cfg.fs_hz, cfg.psd_nperseg)

    def feed(self, x: npt.NDArray[np.float64]) -> None:
        """Process the next samples of the segment.

        Parameters
        ----------
        x : numpy.ndarray
            Acceleration samples, g.
        """
        self.n += len(x)
        if self.settle_left:
            k = min(self.settle_left, len(x))
            self.settle_left -= k
            x = x[k:]
        if len(x):
            self.welch.feed(x)
        cap = len(self.buf)
        while len(x):
            k = min(cap - self.fill, len(x))
            self.buf[self.fill:self.fill + k] = x[:k]
            self.fill += k
            x = x[k:]
            if self.fill == cap:
                self.sums += self.chain.process(self.buf, self.edge, self.edge)
                keep = 2 * self.edge
                self.buf[:keep] = self.buf[cap - keep:cap]
                self.fill = keep

    def finish(self) -> SegmentResult:
        """Process what is buffered; returns the segment's result."""
        if self.fill > 2 * self.edge:
            self.sums += self.chain.process(self.buf[: self.fill], self.edge, self.edge)
        self.fill = 0
        psd = self.welch.finish()
        cv = cd = 1.0
        if self.chain.cfg.integration == "corrected":
            cv, cd = spectrum.correction(psd, self.chain.hp, self.chain.cfg.fs_hz)
        return SegmentResult(self.meta, self.n, self.sums, psd=psd, corr_vel=cv, corr_disp=cd)


class _Skipper:
    """An excluded segment: only counted."""

    def __init__(self, meta: SegmentMeta, reason: str) -> None:
        self.meta = meta
        self.reason = reason
        self.n = 0

    def feed(self, x: npt.NDArray[np.float64]) -> None:
        self.n += len(x)

    def finish(self) -> SegmentResult:
        return SegmentResult(self.meta, self.n, np.zeros(N_SUMS), excluded=self.reason)


@dataclass
class FileResult:
    """The results of one recording: its segments, reader information and chain settings."""
    path: str
    reader_info: dict
    cfg: ChainConfig
    segments: list = field(default_factory=list)
    warnings: list = field(default_factory=list)   # one line each, "file[:line]: ..."

    @property
    def controller(self) -> Any:
        """The controller the recording names, or None."""
        return self.reader_info.get("controller")


def analyse(reader: Reader, cfg_template: ChainConfig, speed_range: tuple[float, float] | None = None,
            short: str = "error", progress: Callable[[int], None] | None = None) -> FileResult:
    """Run a reader's samples through segmentation and the chain.

    Parameters
    ----------
    reader : Reader
        The recording (haac.vib.recording.open_reader).
    cfg_template : ChainConfig
        Everything but the sample rate, which comes from the reader (given, inferred from
        t_s, or the DBC rate).
    speed_range : tuple of float, optional
        (lo, hi) in rpm, inclusive: the segments that count; segments at 0 rpm are always
        excluded (standstill).
    short : {"error", "skip"}
        A segment too short for the filter is an error, or is listed as excluded.
    progress : callable, optional
        Called with the bytes read so far after each block.

    Raises
    ------
    InputError
        Bad input, naming the file and line.
    """
    chain = None
    cfg: ChainConfig | None = None
    results: list[SegmentResult] = []
    cur_seg = None
    proc: _Skipper | SegmentProcessor | None = None

    def close() -> None:
        if proc is None:
            return
        assert cfg is not None  # set with the first block, before any segment
        res = proc.finish()
        if res.excluded is None and not np.all(np.isfinite(res.sums)):
            raise reader.error(f"segment at {res.meta.speed_rpm:g} rpm: the chain overflowed (non-finite sums of "
                               "squares): values too large", res.meta.line)
        if res.excluded is None and res.n_rms < cfg.min_rms_n:
            have = res.n_samples
            need = cfg.min_segment_n
            if short == "skip":
                res = SegmentResult(res.meta, res.n_samples, np.zeros(N_SUMS),
                                    excluded=f"too short: {have} samples, needs {need}")
            else:
                raise reader.error(
                    f"segment at {res.meta.speed_rpm:g} rpm has {have} samples ({have / cfg.fs_hz:.3g} s), "
                    f"too few for the filter: needs {need} (settle {cfg.settle_n / cfg.fs_hz:g} s + 2 x edge "
                    f"{cfg.edge_n / cfg.fs_hz:g} s + min RMS {cfg.min_rms_n / cfg.fs_hz:g} s); "
                    "see --settle-s, --edge-s, --min-rms-s, --short-segments", res.meta.line)
        results.append(res)

    for block in reader.blocks():
        if chain is None:
            cfg = _with_fs(cfg_template, cast(float, reader.fs_hz))  # the reader knows its rate by its first block
            try:
                chain = Chain(cfg)
            except UsageError as e:
                raise reader.error(f"sample rate {reader.fs_hz:g} Hz (from {reader.fs_source}): {e}") from None
        seg = block.seg
        cuts = np.flatnonzero(seg[1:] != seg[:-1]) + 1
        bounds = [0, *cuts.tolist(), len(seg)]
        for i0, i1 in zip(bounds[:-1], bounds[1:]):
            sid = int(seg[i0])
            if sid != cur_seg:
                close()
                cur_seg = sid
                meta = reader.segments[sid]
                reason = _exclusion(meta.speed_rpm, speed_range)
                proc = _Skipper(meta, reason) if reason else SegmentProcessor(chain, meta)
            assert proc is not None
            proc.feed(block.accel_g[i0:i1])
        if progress is not None:
            progress(reader.bytes_done)
    close()
    if cfg is None:
        raise reader.error("no samples", 1)
    fr = FileResult(str(reader.path), reader.info(), cfg, results, list(getattr(reader, "warnings", [])))
    slow = [r.meta.speed_rpm for r in results if r.excluded is None and r.meta.speed_rpm / 60.0 < cfg.highpass_hz]
    if slow:
        counted = len([r for r in results if r.excluded is None])
        fr.warnings.append(
            f"{reader.path}: {len(slow)} of {counted} counted segments ({min(slow):g}-{max(slow):g} rpm) turn slower "
            f"than the {cfg.highpass_hz:g} Hz high-pass (rpm / 60 < {cfg.highpass_hz:g} Hz): their rotation frequency "
            "is filtered out; is speed_rpm really in rpm? (rad/s gives 9.5 times smaller values)")
    return fr


def _with_fs(cfg: ChainConfig, fs_hz: float) -> ChainConfig:
    from dataclasses import replace

    return replace(cfg, fs_hz=float(fs_hz))


def _exclusion(speed_rpm: float, speed_range: tuple[float, float] | None) -> str | None:
    if speed_rpm == 0:
        return "standstill (0 rpm)"
    if speed_range is not None:
        lo, hi = speed_range
        if not (lo - 1e-9 <= speed_rpm <= hi + 1e-9):
            return f"outside --speed-range {lo:g}:{hi:g} rpm"
    return None


__all__ = ["SegmentProcessor", "SegmentResult", "FileResult", "analyse", "SS_ACC", "SS_VEL", "SS_DISP",
           "SS_ACC_SPEC", "SS_VEL_SPEC", "SS_DISP_SPEC", "N"]
