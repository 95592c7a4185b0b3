"""Figures of merit of a run (metrics.json), as named in docs/results.md; per joint of the
run's plant (run.csv's columns, haac.run.base.columns)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from haac.run.base import columns, joints
from haac.run.scenario import Scenario

TAIL_S = 2.0  # the end of a run for max_abs_error_last_2s_rad (claim C6)


def compute(data: np.ndarray, info: dict[str, Any], scenario: Scenario) -> dict[str, Any]:
    """The metrics of a run: tracking errors, torques, P-hat, timing.

    Parameters
    ----------
    data : numpy.ndarray
        The run's rows, columns haac.run.base.columns(n) of its plant's n joints.
    info : dict
        What haac.run.runner.run returned with it.
    scenario : haac.run.scenario.Scenario
        The run.

    Returns
    -------
    dict
    """
    n = joints(data.shape[1])
    idx = {c: i for i, c in enumerate(columns(n))}
    t = data[:, idx["t_s"]]
    e = data[:, [idx[f"e{j + 1}_rad"] for j in range(n)]]
    tau = data[:, [idx[f"tau{j + 1}_nm"] for j in range(n)]]
    half = len(t) // 2
    h = scenario.h
    over = np.nonzero(np.any(np.abs(e) > 0.01, axis=1))[0]
    settle = float(t[over[-1]] + h) if len(over) else 0.0
    dtau = np.abs(np.diff(tau[half:], axis=0))
    span = (len(t) - half) * h
    d2 = np.abs(np.diff(tau[half:], n=2, axis=0))
    p_true = np.array(scenario.p_true)
    p_hat = data[:, [idx[f"phat{j + 1}"] for j in range(len(p_true))]]
    p_final = p_hat[-1]
    tail = int(round(TAIL_S / h))
    return {
        "scenario": scenario.as_dict(),
        "rms_error_rad": [float(x) for x in np.sqrt(np.mean(e[half:] ** 2, axis=0))],
        "max_abs_error_second_half_rad": [float(x) for x in np.max(np.abs(e[half:]), axis=0)],
        "settle_time_s": settle,
        "peak_torque_nm": [float(x) for x in np.max(np.abs(tau), axis=0)],
        "torque_tv_per_s": [float(x) for x in dtau.sum(axis=0) / span],
        "torque_chatter_nm": [float(x) for x in d2.mean(axis=0)],
        "p_hat_final": [float(x) for x in p_final],
        "p_hat_abs_error_second_half": [float(np.mean(np.abs(p_hat[half:, j] - p_true[j]))) for j in range(len(p_true))],
        "max_abs_error_last_2s_rad": [float(x) for x in np.max(np.abs(e[-tail:]), axis=0)],
        "p_true": [float(x) for x in p_true],
        "wall_time_s": float(info["wall_time_s"]),
        "real_time_factor": float(len(t) * h / info["wall_time_s"]) if info["wall_time_s"] > 0 else None,
        "steps": int(len(t)),
        **realtime_figures(info),
    }


def realtime_figures(info: dict[str, Any]) -> dict[str, Any]:
    """Round trip, jitter and deadline misses of a realtime run (else {})."""
    if "latency_s" not in info:
        return {}
    lat = info["latency_s"]
    ok = lat[np.isfinite(lat)] * 1e6
    late = info["lateness_s"] * 1e6
    q = (lambda p: float(np.percentile(ok, p))) if len(ok) else (lambda p: None)
    return {
        "realtime": {
            "round_trip_us": {"p50": q(50), "p99": q(99), "p99_9": q(99.9),
                              "max": float(ok.max()) if len(ok) else None},
            "start_jitter_us": {"std": float(np.std(late)), "p99": float(np.percentile(late, 99)),
                                "max": float(late.max())},
            "steps_on_time": int(len(ok)),
            "deadline_misses": int(info["deadline_misses"]),
            "late_torques": int(info["late_torques"]),
        }
    }


# metrics.json entries that become columns: name -> number of values (1: a scalar)
METRICS = {
    "rms_error_rad": 2, "max_abs_error_second_half_rad": 2, "settle_time_s": 1, "peak_torque_nm": 2,
    "torque_tv_per_s": 2, "torque_chatter_nm": 2, "p_hat_final": 3, "p_hat_abs_error_second_half": 3,
    "max_abs_error_last_2s_rad": 2,
}


def metric_columns() -> list[str]:
    """The metric columns of runs.parquet, in order (``name`` or ``name_1``, ``name_2``, ...)."""
    out = []
    for name, n in METRICS.items():
        out += [name] if n == 1 else [f"{name}_{j + 1}" for j in range(n)]
    return out


def flatten_metrics(m: dict[str, Any] | None) -> dict[str, float]:
    """metrics.json entries as the columns of a sweep's table (NaN for a run that failed)."""
    out: dict[str, float] = {}
    for name, n in METRICS.items():
        if n == 1:
            out[name] = float(m[name]) if m is not None else math.nan
        else:
            out.update({f"{name}_{j + 1}": float(m[name][j]) if m is not None else math.nan for j in range(n)})
    return out


def unflatten_metrics(row: dict[str, Any]) -> dict[str, Any]:
    """A row's metric columns back as metrics.json entries (lists per joint/parameter)."""
    out: dict[str, Any] = {}
    for name, n in METRICS.items():
        out[name] = row[name] if n == 1 else [row[f"{name}_{j + 1}"] for j in range(n)]
    return out
