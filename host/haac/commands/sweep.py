"""haac sweep: many SIL runs from a specification, on the local cores or a Dask cluster."""

import argparse
from haac.errors import UsageError

DESCRIPTION = """Run the `haac sim` runs that SPEC.toml describes and write DIR/runs.parquet (one row
per run: the inputs that vary, run_id, seed, the metrics of metrics.json, wall time, error),
DIR/summary.md, DIR/summary.json and figures (metric against value for a 1-D grid, heatmaps for
2-D). SPEC: [base] fixed options (controller, disturbance, duration_s, rate_hz, numeric, preset,
adapt, substeps, delay, seed, plant.pN_error_pct, sensor.q_noise_rad, sensor.qdot_noise_rad_s,
param.NAME[I]); [grid] (or several [[grid]]) lists of values, run as their Cartesian product;
[random] runs = N, seed = S and distributions, e.g. plant.p_error_pct = 20 (each p uniform in
+-20 %), delay = {choice = [false, true]}, "sensor.q_noise_rad" = {uniform = [0, 1e-4]}.
Resumable: a rerun skips the runs already in the table; Ctrl-C leaves a valid table.
docs/sweeps.md has the details and how to run Dask workers on other machines."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of `haac sweep` on parser p."""
    p.add_argument("spec", metavar="SPEC.toml", help="the sweep specification")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (resumed if it holds runs.parquet)")
    p.add_argument("--workers", type=str, default=None, metavar="N",
                   help="worker processes of the local pool or LocalCluster (default: the cores)")
    p.add_argument("--scheduler", metavar="ADDRESS|local", default=None,
                   help="run on Dask: the address of a running `dask scheduler` (tcp://HOST:8786), or local "
                        "for a LocalCluster on this machine (default: a local process pool)")
    p.add_argument("--yes", action="store_true", help="allow more than 10^6 runs")
    p.add_argument("--quiet", action="store_true", help="no progress line")


def workers_arg(text: str | None) -> int | None:
    """--workers as an int (None when not given); UsageError outside 1..1024."""
    if text is None:
        return None
    try:
        n = int(text)
    except ValueError:
        raise UsageError(f"--workers: not an integer: {text!r}") from None
    if not 1 <= n <= 1024:
        raise UsageError(f"--workers: {n} is outside 1..1024")
    return n


def run(args: argparse.Namespace) -> int:
    """Run the sweep the arguments describe; returns the exit status."""
    from haac import sweep

    workers = workers_arg(args.workers)
    if workers is not None and args.scheduler not in (None, "local"):
        raise UsageError("--workers: a Dask scheduler's workers are started with `dask worker` (docs/sweeps.md)")
    spec = sweep.load(args.spec)
    log = (lambda s: None) if args.quiet else print
    s = sweep.sweep(spec, args.out, workers=workers, scheduler=args.scheduler, yes=args.yes,
                    progress=not args.quiet, log=log)
    log(f"sweep: {s['runs']} runs ({s['failed']} failed) in {args.out}/runs.parquet; "
        f"{s['runs_this_call']} run now at {s['runs_per_min']:.0f} runs/min -> {args.out}/summary.md")
    return 0
