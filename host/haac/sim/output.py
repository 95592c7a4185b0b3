"""Writing a run: run.csv, metrics.json, figures."""

import json

import numpy as np

from haac.sim import plots
from haac.run.runner import COLUMNS


def write_csv(path, data):
    """run.csv: one row per step, the runner's COLUMNS, 9 significant digits."""
    np.savetxt(path, data, delimiter=",", header=",".join(COLUMNS), comments="", fmt="%.9g")


def write_json(path, obj):
    """`obj` as indented JSON with sorted keys and a final newline."""
    with open(path, "w") as f:
        json.dump(obj, f, indent=2, sort_keys=True)
        f.write("\n")


def write_run(out, data, metrics, plot=True, title=""):
    """Write one run into an haac.outdir.OutputDir."""
    write_csv(out.file("run.csv"), data)
    write_json(out.file("metrics.json"), metrics)
    if plot:
        plots.tracking(data, out.file("tracking.png"), title)
        plots.errors({title or "run": data}, out.file("errors.png"), f"Position errors {title}")
        plots.params({title or "run": data}, out.file("params.png"), f"Parameter estimates {title}")
        plots.torques(data, out.file("torques.png"), f"Control torques {title}")
