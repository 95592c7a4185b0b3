"""Figures of merit of a run (metrics.json), as named in docs/results.md."""

import numpy as np

from haac.run.runner import COLUMNS

IDX = {c: i for i, c in enumerate(COLUMNS)}
TAIL_S = 2.0  # the end of a run for max_abs_error_last_2s_rad (claim C6)


def compute(data, info, scenario):
    """The metrics of a run: tracking errors, torques, P-hat, timing.

    Parameters
    ----------
    data : numpy.ndarray
        The run's rows, columns haac.run.runner.COLUMNS.
    info : dict
        What haac.run.runner.run returned with it.
    scenario : haac.run.scenario.Scenario
        The run.

    Returns
    -------
    dict
    """
    t = data[:, IDX["t_s"]]
    e = data[:, [IDX["e1_rad"], IDX["e2_rad"]]]
    tau = data[:, [IDX["tau1_nm"], IDX["tau2_nm"]]]
    half = len(t) // 2
    h = scenario.h
    over = np.nonzero(np.any(np.abs(e) > 0.01, axis=1))[0]
    settle = float(t[over[-1]] + h) if len(over) else 0.0
    dtau = np.abs(np.diff(tau[half:], axis=0))
    span = (len(t) - half) * h
    d2 = np.abs(np.diff(tau[half:], n=2, axis=0))
    p_hat = data[:, [IDX["phat1"], IDX["phat2"], IDX["phat3"]]]
    p_final = p_hat[-1]
    p_true = np.array(scenario.plant_p)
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
        "p_hat_abs_error_second_half": [float(np.mean(np.abs(p_hat[half:, j] - p_true[j]))) for j in range(3)],
        "max_abs_error_last_2s_rad": [float(x) for x in np.max(np.abs(e[-tail:]), axis=0)],
        "p_true": [float(x) for x in p_true],
        "wall_time_s": float(info["wall_time_s"]),
        "real_time_factor": float(len(t) * h / info["wall_time_s"]) if info["wall_time_s"] > 0 else None,
        "steps": int(len(t)),
        **realtime_figures(info),
    }


def realtime_figures(info):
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
