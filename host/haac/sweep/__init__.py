"""Sweeps: many SIL runs from one specification, on this machine or a Dask cluster.

    spec.py    SPEC.toml -> the runs (grid x random samples), checked
    worker.py  one run in a worker: the `haac sim` run of the same inputs -> a row
    run.py     the row's metric columns; the fingerprint of the code that makes rows
    table.py   DIR/runs.parquet, always whole on disk; a rerun skips its runs
    report.py  DIR/summary.md, summary.json, figures

``sweep()`` ties them together over haac.engine (docs/sweeps.md).
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import Callable

import numpy as np
import pyarrow as pa

from haac import engine
from haac.errors import HaacError, UsageError, one_line
from haac.outdir import OutputDir
from haac.sweep import report
from haac.sim.metrics import metric_columns
from haac.sweep.run import fingerprint
from haac.sweep.spec import MAX_RUNS, Spec, load, option
from haac.sweep.table import ARROW_TYPES, RunTable

__all__ = ["sweep", "load", "Spec", "schema"]


def schema(spec: Spec) -> pa.Schema:
    """Columns of runs.parquet: run_id, sample ([random] only), the varying inputs, metrics,
    wall time, error."""
    fields = [pa.field("run_id", pa.string())]
    if spec.random_runs:
        fields.append(pa.field("sample", pa.int64()))
    for key in spec.varying:
        fields.append(pa.field(key, ARROW_TYPES[option(key, "").kind]))
    fields += [pa.field(c, pa.float64()) for c in metric_columns()]
    fields += [pa.field("wall_time_s", pa.float64()), pa.field("error", pa.string())]
    return pa.schema(fields)


class SweepProgress:
    """One line on stderr: runs done, runs/s, ETA, failures (every 0.5 s on a terminal,
    every 10 % otherwise).

    Parameters
    ----------
    total : int
        The runs to do.
    enabled : bool
        Show the line at all (never for no runs).
    stream : file, optional
        Where the line goes (default stderr).
    """

    def __init__(self, total: int, enabled: bool = True, stream=None):
        self.total = total
        self.enabled = enabled and total > 0
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.t0 = time.monotonic()
        self.last = 0.0
        self.decile = -1

    def update(self, done: int, failed: int) -> None:
        """Show ``done`` of the runs finished, ``failed`` of them failed.

        Parameters
        ----------
        done : int
            Runs finished so far.
        failed : int
            Of them, runs that failed.
        """
        if not self.enabled:
            return
        now = time.monotonic()
        frac = done / self.total
        if self.tty and now - self.last < 0.5 and done < self.total:
            return
        if not self.tty and int(frac * 10) == self.decile:
            return
        self.last, self.decile = now, int(frac * 10)
        rate = done / (now - self.t0) if now > self.t0 else 0.0
        eta = (self.total - done) / rate if rate > 0 else float("nan")
        line = (f"sweep: {done}/{self.total} runs ({frac * 100:5.1f} %), {rate:6.1f} runs/s, "
                f"eta {_hms(eta)}" + (f", {failed} failed" if failed else ""))
        self.stream.write(("\r" + line) if self.tty else line + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the progress line."""
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _hms(s: float) -> str:
    if not np.isfinite(s):
        return "--:--"
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


def sweep(spec: Spec, out: str | Path, *, workers: int | None = None, scheduler: str | None = None,
          yes: bool = False, progress: bool = True, log: Callable[[str], None] = print,
          checkpoint_s: float = 2.0, on_row: Callable[[dict], None] | None = None) -> dict:
    """Run the sweep into ``out`` (created; resumed if it holds runs.parquet); returns the summary.
    The table on disk is rewritten at most every ``checkpoint_s`` seconds while runs finish;
    ``on_row(row)`` is called with every row once it is in the table.

    Parameters
    ----------
    spec : Spec
        The sweep (haac.sweep.spec.load).
    out : str or Path
        The output directory: runs.parquet, summary.md, summary.json, figures.
    workers : int, optional
        Worker processes (default: the machine's cores; haac.engine.run_tasks).
    scheduler : str, optional
        None for the local process pool, ``"local"`` for a Dask LocalCluster, else a Dask
        scheduler's address.
    yes : bool
        Allow more than 10^6 runs.
    progress : bool
        Show the progress line on stderr.
    log : callable
        Where the one-line messages go.
    checkpoint_s : float
        The least time between two rewrites of the table on disk, s.
    on_row : callable, optional
        Called with every row once it is in the table.

    Raises
    ------
    UsageError
        More than 10^6 runs without ``yes``; ``out`` holds another sweep's table.
    HaacError
        A worker with another SIL library or other sources (its rows would differ), the
        engine lost runs (after writing what is done), a full disk.
    """
    n = spec.n_runs
    if n > MAX_RUNS and not yes:
        raise UsageError(f"{spec.path}: {n:,} runs: more than 10^6 need --yes")
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{out}: exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(f"{out}: cannot create the output directory: {e.strerror}") from None
    mine = fingerprint()
    table = RunTable(out / "runs.parquet", schema(spec), min_interval_s=checkpoint_s, fingerprint=mine)
    runs = list(spec.runs())
    ids = {r["run_id"] for r in runs}
    stray = len(table.done - ids)
    if stray:
        raise UsageError(f"{out / 'runs.parquet'}: holds {stray} runs that {spec.path} does not make "
                         "(another spec?): use another --out")
    todo, seen = [], set()
    for r in runs:
        if r["run_id"] not in table.done and r["run_id"] not in seen:
            seen.add(r["run_id"])
            todo.append(r)
    dupes = len(runs) - len(ids)
    if table.done:
        log(f"sweep: {len(table.done)} of {len(ids)} runs already in {out / 'runs.parquet'}; {len(todo)} to go")
    varying = spec.varying
    bar = SweepProgress(len(todo), enabled=progress)
    failed = 0
    lost: list[str] = []
    walls: list[float] = []
    t0 = time.monotonic()
    interrupted = False
    try:
        from haac.sweep.worker import run_one  # loads the compiled loop (see there)
        for i, res in engine.run_tasks(run_one, todo, workers=workers, scheduler=scheduler):
            if isinstance(res, BaseException):
                lost.append(one_line(f"{type(res).__name__}: {res}"))
                continue
            assert isinstance(res, dict)
            if res["fingerprint"] != mine:
                raise HaacError(f"worker {res['worker']}: its SIL library or haac sources differ from this "
                                "machine's: give every worker the same checkout built with `make` "
                                "(docs/sweeps.md)")
            row = res["row"]
            inputs = todo[i]["inputs"]
            row.update({k: inputs.get(k) for k in varying})
            failed += row["error"] is not None
            walls.append(row["wall_time_s"])
            table.add(row)
            bar.update(len(walls), failed)
            if on_row is not None:
                on_row(row)
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        bar.close()
        table.write()
        if interrupted:
            log(f"sweep: interrupted; {len(table)} runs in {out / 'runs.parquet'}: the same command goes on")
    wall = time.monotonic() - t0
    if lost:
        raise HaacError(f"{len(lost)} runs were lost by the engine (first: {lost[0]}); "
                        f"{len(table)} rows are in {out / 'runs.parquet'}: run the same command again to redo them")
    stats = {"wall_s": wall, "runs_this_call": len(walls),
             "runs_per_min": 60.0 * len(walls) / wall if walls and wall > 0 else 0.0,
             "median_run_s": float(np.median(walls)) if walls else 0.0, "duplicates": dupes,
             "engine": scheduler or f"process pool, {workers or os.cpu_count()} workers"}
    with OutputDir(out) as o:
        summary = report.write(o, spec, table.table(), stats)
        spec_text = Path(spec.path).read_text() if Path(spec.path).is_file() else ""
        if spec_text:
            Path(o.file("spec.toml")).write_text(spec_text)
    return summary
