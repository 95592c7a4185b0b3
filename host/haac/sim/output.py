"""Writing a run: run.csv, metrics.json, figures."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from haac.outdir import OutputDir
from haac.run.base import columns, joints


def write_csv(path: str | Path, data: np.ndarray) -> None:
    """run.csv: one row per step, the columns of the run's joints (haac.run.base.columns), 9
    significant digits.

    Parameters
    ----------
    path : str or Path
        The file to write.
    data : numpy.ndarray
        The run, one row per step and one column per haac.run.base.columns name.
    """
    np.savetxt(path, data, delimiter=",", header=",".join(columns(joints(data.shape[1]))), comments="", fmt="%.9g")


def write_json(path: str | Path, obj: Any) -> None:
    """`obj` as indented JSON with sorted keys and a final newline.

    Parameters
    ----------
    path : str or Path
        The file to write.
    obj : object
        Anything json.dump takes (metrics.json's dict, a summary).
    """
    with open(path, "w") as f:
        json.dump(obj, f, indent=2, sort_keys=True)
        f.write("\n")


def write_run(out: OutputDir, data: np.ndarray, metrics: dict[str, Any], plot: bool = True, title: str = "") -> None:
    """Write one run into an haac.outdir.OutputDir (figures with matplotlib, imported here).

    Parameters
    ----------
    out : OutputDir
        Where run.csv, metrics.json and the figures go.
    data : numpy.ndarray
        The run, one row per step (run.csv's columns).
    metrics : dict
        The run's metrics (haac.sim.metrics.compute); its ``p_true``, if any, is the truth
        of the parameter figure.
    plot : bool
        Also write tracking.png, errors.png, params.png and torques.png.
    title : str
        The figures' title (also the run's label in their legends).
    """
    write_csv(out.file("run.csv"), data)
    write_json(out.file("metrics.json"), metrics)
    if plot:
        from haac.sim import plots

        p_true = metrics.get("p_true")
        plots.tracking(data, out.file("tracking.png"), title)
        plots.errors({title or "run": data}, out.file("errors.png"), f"Position errors {title}")
        plots.params({title or "run": data}, out.file("params.png"), f"Parameter estimates {title}", p_true=p_true)
        plots.torques(data, out.file("torques.png"), f"Control torques {title}")
