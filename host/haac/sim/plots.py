"""Figures in the style of the paper's Figs. 2-9 (matplotlib Figure objects, no pyplot state), for
a run of any plant: one panel per joint (run.csv's columns, haac.run.base.columns)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from haac.plant.arm2 import P_TRUE
from haac.run.base import columns, joints


def _index(data: np.ndarray) -> tuple[int, dict[str, int]]:
    n = joints(data.shape[1])
    return n, {c: i for i, c in enumerate(columns(n))}


def _subplots(nrows: int, ncols: int, figsize: tuple[float, float]) -> tuple[Figure, Any]:
    fig = Figure(figsize=figsize)
    ax = fig.subplots(nrows, ncols, sharex=True, squeeze=False)
    return fig, ax


def _save(fig: Figure, path: str | Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def tracking(data: np.ndarray, path: str | Path, title: str = "") -> None:
    """Figs. 2-3: position and velocity tracking of every joint.

    Parameters
    ----------
    data : numpy.ndarray
        One run (run.csv's columns).
    path : str or Path
        The image to write.
    title : str
        The figure's title.
    """
    n, i = _index(data)
    t = data[:, i["t_s"]]
    fig, ax = _subplots(2, n, (5 * n, 6))
    for j in range(n):
        ax[0, j].plot(t, data[:, i[f"qd{j + 1}_rad"]], "k--", lw=1, label="desired")
        ax[0, j].plot(t, data[:, i[f"q{j + 1}_rad"]], lw=1, label="actual")
        ax[0, j].set_ylabel(f"q{j + 1} (rad)")
        ax[0, j].set_title(f"link {j + 1} position")
        ax[1, j].plot(t, data[:, i[f"qdot{j + 1}_rad_s"]], lw=1)
        ax[1, j].set_ylabel(f"q{j + 1}' (rad/s)")
        ax[1, j].set_xlabel("t (s)")
        ax[1, j].set_title(f"link {j + 1} velocity")
    ax[0, 0].legend(loc="upper right", fontsize=8)
    fig.suptitle(title)
    _save(fig, path)


def errors(runs: Mapping[str, np.ndarray], path: str | Path, title: str = "Position tracking errors") -> None:
    """Fig. 4 / Fig. 9: the joints' errors of one or several runs ({label: data}, the same plant).

    Parameters
    ----------
    runs : mapping of str to numpy.ndarray
        The runs by their label in the legend, all of the same number of joints.
    path : str or Path
        The image to write.
    title : str
        The figure's title.
    """
    n = joints(next(iter(runs.values())).shape[1])
    fig, ax = _subplots(n, 1, (9, 3 * n))
    for label, data in runs.items():
        _, i = _index(data)
        t = data[:, i["t_s"]]
        for j in range(n):
            ax[j, 0].plot(t, data[:, i[f"e{j + 1}_rad"]], lw=1, label=label)
    for j in range(n):
        ax[j, 0].set_ylabel(f"e{j + 1} (rad)")
        ax[j, 0].axhline(0, color="k", lw=0.5)
        ax[j, 0].grid(alpha=0.3)
    ax[n - 1, 0].set_xlabel("t (s)")
    ax[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    _save(fig, path)


def params(runs: Mapping[str, np.ndarray], path: str | Path, title: str = "Parameter estimates",
           p_true: Sequence[float] | None = None) -> None:
    """Fig. 5: P-hat of one or several runs against the true P (default the arm's P_TRUE).

    Parameters
    ----------
    runs : mapping of str to numpy.ndarray
        The runs by their label in the legend.
    path : str or Path
        The image to write.
    title : str
        The figure's title.
    p_true : sequence of float or None
        The true parameters, one panel each; None for the arm's P_TRUE (kg m^2).
    """
    truth = list(P_TRUE if p_true is None else p_true)
    m = len(truth)
    fig, ax = _subplots(m, 1, (9, 7 * m / 3))
    for label, data in runs.items():
        _, i = _index(data)
        t = data[:, i["t_s"]]
        for j in range(m):
            ax[j, 0].plot(t, data[:, i[f"phat{j + 1}"]], lw=1, label=label)
    for j in range(m):
        ax[j, 0].axhline(truth[j], color="k", ls="--", lw=1, label="true" if j == 0 else None)
        ax[j, 0].set_ylabel(f"p{j + 1}")
    ax[m - 1, 0].set_xlabel("t (s)")
    ax[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    _save(fig, path)


def torques(data: np.ndarray, path: str | Path, title: str = "Control torques") -> None:
    """Figs. 6-8: the torque of every joint.

    Parameters
    ----------
    data : numpy.ndarray
        One run (run.csv's columns).
    path : str or Path
        The image to write.
    title : str
        The figure's title.
    """
    n, i = _index(data)
    t = data[:, i["t_s"]]
    fig, ax = _subplots(n, 1, (9, 3 * n))
    for j in range(n):
        ax[j, 0].plot(t, data[:, i[f"tau{j + 1}_nm"]], lw=0.8)
        ax[j, 0].set_ylabel(f"tau{j + 1} (N m)")
        ax[j, 0].grid(alpha=0.3)
    ax[n - 1, 0].set_xlabel("t (s)")
    fig.suptitle(title)
    _save(fig, path)
