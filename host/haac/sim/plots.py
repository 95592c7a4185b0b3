"""Figures in the style of the paper's Figs. 2-9 (matplotlib Figure objects, no pyplot state)."""

from matplotlib.figure import Figure

from haac.plant.arm2 import P_TRUE
from haac.run.runner import COLUMNS

I = {c: i for i, c in enumerate(COLUMNS)}


def _subplots(nrows, ncols, figsize):
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, sharex=True)


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def tracking(data, path, title=""):
    """Figs. 2-3: position and velocity tracking of both links."""
    t = data[:, I["t_s"]]
    fig, ax = _subplots(2, 2, (10, 6))
    for j in range(2):
        ax[0, j].plot(t, data[:, I[f"qd{j + 1}_rad"]], "k--", lw=1, label="desired")
        ax[0, j].plot(t, data[:, I[f"q{j + 1}_rad"]], lw=1, label="actual")
        ax[0, j].set_ylabel(f"q{j + 1} (rad)")
        ax[0, j].set_title(f"link {j + 1} position")
        ax[1, j].plot(t, data[:, I[f"qdot{j + 1}_rad_s"]], lw=1)
        ax[1, j].set_ylabel(f"q{j + 1}' (rad/s)")
        ax[1, j].set_xlabel("t (s)")
        ax[1, j].set_title(f"link {j + 1} velocity")
    ax[0, 0].legend(loc="upper right", fontsize=8)
    fig.suptitle(title)
    _save(fig, path)


def errors(runs, path, title="Position tracking errors"):
    """Fig. 4 / Fig. 9: e1, e2 of one or several runs ({label: data})."""
    fig, ax = _subplots(2, 1, (9, 6))
    for label, data in runs.items():
        t = data[:, I["t_s"]]
        for j in range(2):
            ax[j].plot(t, data[:, I[f"e{j + 1}_rad"]], lw=1, label=label)
    for j in range(2):
        ax[j].set_ylabel(f"e{j + 1} (rad)")
        ax[j].axhline(0, color="k", lw=0.5)
        ax[j].grid(alpha=0.3)
    ax[1].set_xlabel("t (s)")
    ax[0].legend(fontsize=8)
    fig.suptitle(title)
    _save(fig, path)


def params(runs, path, title="Parameter estimates"):
    """Fig. 5: P-hat of one or several runs against the true P."""
    fig, ax = _subplots(3, 1, (9, 7))
    for label, data in runs.items():
        t = data[:, I["t_s"]]
        for j in range(3):
            ax[j].plot(t, data[:, I[f"phat{j + 1}"]], lw=1, label=label)
    for j in range(3):
        ax[j].axhline(P_TRUE[j], color="k", ls="--", lw=1, label="true" if j == 0 else None)
        ax[j].set_ylabel(f"p{j + 1} (kg m^2)")
    ax[2].set_xlabel("t (s)")
    ax[0].legend(fontsize=8)
    fig.suptitle(title)
    _save(fig, path)


def torques(data, path, title="Control torques"):
    """Figs. 6-8: torque of both joints."""
    t = data[:, I["t_s"]]
    fig, ax = _subplots(2, 1, (9, 6))
    for j in range(2):
        ax[j].plot(t, data[:, I[f"tau{j + 1}_nm"]], lw=0.8)
        ax[j].set_ylabel(f"tau{j + 1} (N m)")
        ax[j].grid(alpha=0.3)
    ax[1].set_xlabel("t (s)")
    fig.suptitle(title)
    _save(fig, path)
