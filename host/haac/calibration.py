"""Calibration of the section IV rig against the paper's Table 2, and the C7
decision that follows (docs/rig.md, "Calibration").

Only PD-AC's row is fitted: its mean and variance of the per-speed RMS
acceleration and displacement over 300-1600 rpm. HAAC's row is then a
prediction of the same rig under the other controller.

The fit uses superposition. With PD-AC the closed loop is linear in the
excitation amplitudes (its adaptive terms are linear in the errors at
constant speed, the friction's sign does not change at the test speeds;
only the quantisers are not), so the processed acceleration and
displacement of a run with amplitudes theta are

    x(theta) = x_0 + sum_i theta_i d_i,

x_0 the run with every candidate excitation off, d_i the response to
candidate i per unit amplitude (a run at a reference amplitude, minus x_0).
The vibration chain is linear too, so per speed the mean square is the
quadratic form v^T G v, v = [1, theta], G the Gram matrix of the processed
signals. A fit of four amplitudes to the four numbers then costs no
simulation; the result is checked by a full run through `haac vib report`'s
own path.

Which four of the candidates? All four-element subsets are fitted; those
that come within the tolerance with every amplitude within its bound are
the physically sensible calibrations. The shipped one (RigParams' defaults)
is the one whose largest amplitude relative to its bound is smallest; the
others form the ensemble that tells whether the C7 verdict depends on the
choice.
"""

import itertools
import math
import tempfile
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from haac.plant.rig import CALIBRATED, MOTOR_RATED_NM, RigParams, RigPlant
from haac.vib import paper as vpaper

SPEEDS_PDAC = [float(s) for s in range(300, 1601, 100)]
SPEEDS_HAAC = [float(s) for s in range(600, 1601, 100)]
DWELL_S = 10.0
SEED = 1
TOLERANCE = 0.25       # |computed / paper - 1| allowed for PD-AC's four numbers
SIZE = 4               # amplitudes fitted at once: as many as numbers
SHIPPED_RTOL = 0.02    # the shipped defaults must equal the fit to this


@dataclass(frozen=True)
class Candidate:
    """A free excitation amplitude: the RigParams field, the amplitude of its
    basis run, and the largest physically sensible value (with the reason)."""

    name: str
    reference: float
    bound: float
    bound_why: str


_RIPPLE_BOUND = 0.05 * MOTOR_RATED_NM * RigParams().ratio
CANDIDATES = (
    Candidate("te_crank_arcsec", 30.0, 60.0, "1 arcmin: the order of a precision reducer's transmission accuracy"),
    Candidate("te_mesh_arcsec", 2.0, 10.0, "a sixth of the crank-order bound"),
    Candidate("te_input_arcsec", 5.0, 10.0, "60 um runout of the input gear (30 mm radius), seen through the 40:1 second stage"),
    Candidate("ripple_1_nm", 5.0, _RIPPLE_BOUND, "5 % of the motor's rated 3.2 N m, times N"),
    Candidate("ripple_2_nm", 5.0, _RIPPLE_BOUND, "5 % of the motor's rated 3.2 N m, times N"),
    Candidate("ripple_elec_nm", 5.0, _RIPPLE_BOUND, "5 % of the motor's rated 3.2 N m, times N"),
    Candidate("friction_pos", 0.2, 0.5, "the running torque varies by up to +-50 % over a crank turn"),
)
BY_NAME = {c.name: c for c in CANDIDATES}
QUANTITIES = vpaper.QUANTITIES  # mean_accel_g, var_accel_g2, mean_disp_mm, var_disp_mm2


def _check_candidates():
    calibrated = {f.name for f in fields(RigParams) if f.metadata.get("source") == CALIBRATED}
    assert calibrated == set(BY_NAME), (calibrated, set(BY_NAME))


_check_candidates()


def zeroed(params):
    """params with every candidate excitation off."""
    return params.with_(**{c.name: 0.0 for c in CANDIDATES})


# -- runs and their analysis --------------------------------------------------

def record(controller, params, speeds, dwell_s=DWELL_S, seed=SEED, numeric="float", ctrl_params=()):
    """One SIL rig run with the given plant parameters: the recording array.

    Parameters
    ----------
    controller : str
        The control law.
    params : RigParams
        The rig's parameters.
    speeds : sequence of float
        The motor speed of each segment, rpm.
    dwell_s : float
        Length of each segment, s.
    seed : int
        Seed of the rig's sensor noise.
    numeric : str
        "float" or "fixed".
    ctrl_params : sequence of (str, int, float)
        Controller parameters (name, index, value) sent after the preset.

    Returns
    -------
    numpy.ndarray
        haac.sim.rig.run_rig's recording: t_s, accel_g, speed_rpm, segment.
    """
    from haac.sim import rig
    from haac.link import SilLink
    from haac.run.scenario import Scenario

    link = SilLink(Scenario(controller=controller, model="rig1", numeric=numeric))
    h = Scenario(controller=controller, model="rig1").h
    rec, _ = rig.run_rig(controller, speeds, dwell_s, link, numeric=numeric, progress=False,
                         plant=RigPlant(params, seed=seed, period_s=h), ctrl_params=ctrl_params)
    return rec


def _chain():
    from haac.vib.chain import Chain, ChainConfig
    cfg = ChainConfig(fs_hz=800.0)
    return Chain(cfg), cfg


def processed(rec, speeds):
    """Per speed, the chain's acceleration (g) and displacement (mm) over the
    samples that count (settling dropped, edges trimmed), as in `haac vib
    report` for segments shorter than one processing window.

    Parameters
    ----------
    rec : numpy.ndarray
        A recording of `record`.
    speeds : sequence of float
        Its segments' speeds, rpm.

    Returns
    -------
    list of (numpy.ndarray, numpy.ndarray)
        Per speed, (acc_g, disp_mm).
    """
    chain, cfg = _chain()
    out = []
    for sp in speeds:
        x = rec[rec[:, 2] == sp, 1][cfg.settle_n:]
        if len(x) < cfg.min_segment_n - cfg.settle_n or len(x) > cfg.block_n:
            raise ValueError(f"segment at {sp:g} rpm has {len(x)} samples: outside the chain's one-window range")
        _, a, d = chain.filter_window(x)
        e = cfg.edge_n
        out.append((a[e:len(a) - e], d[e:len(d) - e]))
    return out


def report_doc(recordings):
    """`haac vib report --compare-paper` on recordings {label: rec}, in
    memory: the same reader, segment and report code on a temporary CSV."""
    from haac.sim import rig
    from haac.vib import report
    from haac.vib.chain import ChainConfig
    from haac.vib.recording import open_reader
    from haac.vib.segments import analyse

    cfg = ChainConfig(fs_hz=800.0)
    labelled = {}
    with tempfile.TemporaryDirectory(prefix="haac-rigcal-") as tmp:
        for label, rec in recordings.items():
            path = Path(tmp) / f"{label}.csv"
            rig.write_recording(path, rec)
            labelled[label] = [analyse(open_reader(str(path), "csv", None, 0.1, None), cfg)]
            labelled[label][0].path = f"{label}.csv"
    return report.build(labelled, cfg, compare_paper=True)


def row_of(doc, label):
    """The four Table 2 quantities of `label` in a vibration report `doc`.

    Parameters
    ----------
    doc : dict
        The report (haac.vib.report.build).
    label : str
        One of its labels.
    """
    s = doc["labels"][label]["summary"]
    return {k: s[k] for k in QUANTITIES}


def ratios(row, role="pdac"):
    """Each quantity of `row` divided by the paper's value for `role` (None where `row` has none).

    Parameters
    ----------
    row : dict
        The four Table 2 quantities.
    role : {"pdac", "haac"}
        Whose row of the paper's Table 2.
    """
    paper = vpaper.PAPER_TABLE2[role]
    return {k: (row[k] / paper[k] if row.get(k) is not None else None) for k in QUANTITIES}


def within(row, role="pdac", tol=TOLERANCE):
    """Whether every quantity of `row` is within `tol` (relative) of the paper's row for `role`.

    Parameters
    ----------
    row : dict
        The four Table 2 quantities.
    role : {"pdac", "haac"}
        Whose row of the paper's Table 2.
    tol : float
        The allowed |computed / paper - 1|.
    """
    r = ratios(row, role)
    return all(v is not None and abs(v - 1.0) <= tol for v in r.values())


def evaluate(params, progress=None):
    """PD-AC 300-1600 and HAAC 600-1600 rpm on the rig ``params``, through the
    report: {'doc', 'pdac', 'haac', 'verdicts'}.

    Parameters
    ----------
    params : RigParams
        The rig.
    progress : callable, optional
        Called after each of the two runs.
    """
    rp = record("pdac", params, SPEEDS_PDAC)
    if progress:
        progress()
    rh = record("haac", params, SPEEDS_HAAC)
    if progress:
        progress()
    doc = report_doc({"pdac": rp, "haac": rh})
    c7 = doc["paper"]["c7"]
    return {"doc": doc, "pdac": row_of(doc, "pdac"), "haac": row_of(doc, "haac"),
            "verdicts": vpaper.c7_three_ways(c7), "c7": c7}


# -- superposition ------------------------------------------------------------

class Basis:
    """Gram matrices of the processed PD-AC responses, per speed.

    ``Basis.simulate(params)`` makes the runs; ``Basis(names, speeds, sig0,
    resp)`` takes the processed signals.

    Parameters
    ----------
    names : sequence of str
        The candidates (RigParams fields), in the order of `resp`.
    speeds : sequence of float
        The speeds, rpm.
    sig0 : sequence of (numpy.ndarray, numpy.ndarray)
        sig0[s] = (acc, disp) of the run with every candidate off, at speed s.
    resp : sequence of sequence of (numpy.ndarray, numpy.ndarray)
        resp[i][s] = (acc, disp) per unit amplitude of candidate names[i].
    """

    def __init__(self, names, speeds, sig0, resp):
        self.names = list(names)
        self.speeds = list(speeds)
        m = len(self.names) + 1
        self.g_acc = np.zeros((len(self.speeds), m, m))
        self.g_disp = np.zeros((len(self.speeds), m, m))
        for s in range(len(self.speeds)):
            sa = np.vstack([sig0[s][0]] + [r[s][0] for r in resp])
            sd = np.vstack([sig0[s][1]] + [r[s][1] for r in resp])
            self.g_acc[s] = sa @ sa.T / sa.shape[1]
            self.g_disp[s] = sd @ sd.T / sd.shape[1]

    @classmethod
    def simulate(cls, base_params, progress=None):
        """PD-AC at the calibration speeds: every candidate off, then each
        alone at its reference amplitude (1 + len(CANDIDATES) runs).

        Parameters
        ----------
        base_params : RigParams
            The rig; its candidate amplitudes are replaced.
        progress : callable, optional
            Called after each run.
        """
        base = zeroed(base_params)
        speeds = list(SPEEDS_PDAC)
        sig0 = processed(record("pdac", base, speeds), speeds)
        if progress:
            progress()
        resp = []
        for c in CANDIDATES:
            sig = processed(record("pdac", base.with_(**{c.name: c.reference}), speeds), speeds)
            resp.append([((a - a0) / c.reference, (d - d0) / c.reference) for (a, d), (a0, d0) in zip(sig, sig0)])
            if progress:
                progress()
        return cls([c.name for c in CANDIDATES], speeds, sig0, resp)

    def vector(self, theta):
        """The coefficient vector (1, amplitudes...) of the amplitudes `theta` ({name: value})."""
        v = np.zeros(len(self.names) + 1)
        v[0] = 1.0
        for name, val in theta.items():
            v[1 + self.names.index(name)] = val
        return v

    def rms(self, theta):
        """(RMS acceleration, RMS displacement) per speed for amplitudes theta."""
        v = self.vector(theta)
        ms_a = np.einsum("i,sij,j->s", v, self.g_acc, v)
        ms_d = np.einsum("i,sij,j->s", v, self.g_disp, v)
        return np.sqrt(np.maximum(ms_a, 0.0)), np.sqrt(np.maximum(ms_d, 0.0))

    def row(self, theta, ddof=1):
        """The Table 2 row (means and variances over the speeds) for the amplitudes `theta`.

        Parameters
        ----------
        theta : dict of str to float
            The candidates' amplitudes (others 0).
        ddof : int
            Delta degrees of freedom of the variances.
        """
        a, d = self.rms(theta)
        return {"mean_accel_g": float(a.mean()), "var_accel_g2": float(a.var(ddof=ddof)),
                "mean_disp_mm": float(d.mean()), "var_disp_mm2": float(d.var(ddof=ddof))}


def fit(basis, subset, target=None):
    """Amplitudes of ``subset`` (names) that bring the predicted PD-AC row to
    ``target`` (the paper's): least squares on log(computed / target), each
    amplitude in [0, bound]; several starts, the best kept. Returns a dict.

    Parameters
    ----------
    basis : Basis
        The superposition basis.
    subset : sequence of str
        The candidates fitted.
    target : dict, optional
        The row to fit (default the paper's PD-AC row).
    """
    from scipy.optimize import least_squares

    paper = target or vpaper.PAPER_TABLE2["pdac"]
    cands = [BY_NAME[n] for n in subset]
    ub = np.array([c.bound for c in cands])

    def residual(x):
        row = basis.row(dict(zip(subset, x)))
        return np.array([math.log(max(row[k], 1e-300) / paper[k]) for k in QUANTITIES])

    best = None
    for frac in (0.1, 0.3, 0.6, 0.9):
        r = least_squares(residual, ub * frac, bounds=(np.zeros(len(ub)), ub), x_scale=ub, xtol=1e-12,
                          ftol=1e-12, gtol=1e-12)
        if best is None or r.cost < best.cost - 1e-15:
            best = r
    theta = {n: float(v) for n, v in zip(subset, best.x)}
    row = basis.row(theta)
    # an amplitude at its lower bound is no part of the calibration
    active = [c.name for c in cands if theta[c.name] > 1e-3 * c.bound]
    rat = {k: row[k] / paper[k] for k in QUANTITIES}
    return {"subset": list(subset), "active": active, "theta": {n: theta[n] for n in active}, "row": row,
            "ratios": rat, "feasible": all(abs(v - 1.0) <= TOLERANCE for v in rat.values()), "cost": float(best.cost),
            "extremity": max((theta[n] / BY_NAME[n].bound for n in active), default=0.0)}


def fit_all(basis, size=SIZE):
    """Every ``size``-subset of the candidates fitted; fits that reduce to the
    same active amplitudes (one at its lower bound) are one calibration.

    Parameters
    ----------
    basis : Basis
        The superposition basis.
    size : int
        The candidates fitted at once.
    """
    seen = {}
    for sub in itertools.combinations(basis.names, size):
        f = fit(basis, sub)
        key = tuple(f["active"])
        if key not in seen or f["cost"] < seen[key]["cost"]:
            seen[key] = f
    return sorted(seen.values(), key=lambda f: (not f["feasible"], f["extremity"], f["active"]))


def choose(fits):
    """The shipped calibration: among the feasible fits the one whose
    largest amplitude relative to its bound is smallest."""
    ok = [f for f in fits if f["feasible"]]
    return min(ok, key=lambda f: (f["extremity"], f["active"])) if ok else None


def params_for(base_params, theta, digits=3):
    """base_params with the candidates set to theta (others off), rounded to
    ``digits`` significant digits as shipped.

    Parameters
    ----------
    base_params : RigParams
        The rig.
    theta : dict of str to float
        The candidates' amplitudes.
    digits : int
        Significant digits kept.
    """
    vals = {c.name: 0.0 for c in CANDIDATES}
    for k, v in theta.items():
        vals[k] = float(f"{v:.{digits}g}") if v else 0.0
    return base_params.with_(**vals)


def shipped_agrees(theta, shipped=None, rtol=SHIPPED_RTOL):
    """Whether RigParams' defaults are this calibration (each amplitude within
    rtol, or both below 1e-3 of its bound): (bool, {name: (fit, shipped)}).

    Parameters
    ----------
    theta : dict of str to float
        The fitted amplitudes.
    shipped : RigParams, optional
        The parameters to compare (default RigParams()).
    rtol : float
        Relative tolerance per amplitude.
    """
    shipped = shipped or RigParams()
    diff = {}
    ok = True
    for c in CANDIDATES:
        a, b = theta.get(c.name, 0.0), getattr(shipped, c.name)
        same = abs(a - b) <= rtol * max(abs(a), abs(b)) or max(abs(a), abs(b)) < 1e-3 * c.bound
        ok &= same
        diff[c.name] = (a, b)
    return ok, diff


# -- the C7 verdict around the calibration --------------------------------------

SENSITIVITY_FACTORS = (0.5, 1.5)
STRUCTURAL = ("j_motor_kgm2", "k_nm_per_rad", "damping_ratio", "current_bw_hz", "noise_g")


def sensitivity(params, names, factors=SENSITIVITY_FACTORS, progress=None):
    """The three verdicts and both rows with each parameter in ``names``
    scaled by each factor (the others as in params).

    Parameters
    ----------
    params : RigParams
        The rig.
    names : sequence of str
        RigParams fields to scale.
    factors : sequence of float
        The scale factors.
    progress : callable, optional
        Called after each run.
    """
    out = []
    for name in names:
        for f in factors:
            v = getattr(params, name) * f
            ev = evaluate(params.with_(**{name: v}), progress)
            out.append({"parameter": name, "factor": f, "value": v, "pdac": ev["pdac"], "haac": ev["haac"],
                        "pdac_within_tolerance": within(ev["pdac"]), "verdicts": ev["verdicts"],
                        "per_speed": _counts(ev["c7"])})
    return out


def ensemble(base_params, fits, progress=None):
    """Every feasible calibration, evaluated by full runs.

    Parameters
    ----------
    base_params : RigParams
        The rig.
    fits : sequence of dict
        The fits (`fit_all`); the infeasible are skipped.
    progress : callable, optional
        Called after each run.
    """
    out = []
    for f in fits:
        if not f["feasible"]:
            continue
        ev = evaluate(params_for(base_params, f["theta"]), progress)
        out.append({"active": f["active"], "theta": f["theta"], "extremity": f["extremity"], "pdac": ev["pdac"],
                    "haac": ev["haac"], "pdac_within_tolerance": within(ev["pdac"]), "verdicts": ev["verdicts"],
                    "per_speed": _counts(ev["c7"])})
    return out


def _counts(c7):
    """The numbers behind the three verdicts: per-speed counts and largest
    relative difference, variance ratios HAAC / PD-AC both ways."""
    ps = c7.get("computed_per_speed") or {}

    def ratio(key):
        v = c7.get(key) or {}
        out = {}
        for q, k in (("accel", "var_accel_g2"), ("disp", "var_disp_mm2")):
            pair = v.get(k) or {}
            out[q] = pair["haac"] / pair["pdac"] if pair.get("haac") is not None and pair.get("pdac") else None
        return out

    return {"n_speeds": ps.get("n_speeds"), "accel_haac": (ps.get("accel") or {}).get("haac"),
            "disp_haac": (ps.get("disp") or {}).get("haac"),
            "largest_relative_difference": ps.get("largest_relative_difference"),
            "var_ratio_paper_ranges": ratio("computed"), "var_ratio_common_speeds": ratio("computed_common_speeds")}


# -- the whole calibration ---------------------------------------------------------

FORMAT = "haac-rig-calibration/1"


def calibrate(base_params=None, with_ensemble=False, with_sensitivity=False, progress=None, plan=None):
    """Fit, check the shipped defaults, evaluate them (full runs); optionally
    the ensemble of all sensible calibrations and the sensitivity sweep.
    ``progress()`` is called after each simulation run, ``plan(n)`` with the
    total number of runs once the fit has told it. Returns the document that
    ``render_md`` and calibration.json show.

    Parameters
    ----------
    base_params : RigParams, optional
        The rig (default RigParams(): the shipped calibration).
    with_ensemble : bool
        Also evaluate every sensible calibration.
    with_sensitivity : bool
        Also run the sensitivity sweep.
    progress : callable, optional
        Called after each simulation run.
    plan : callable, optional
        Called once with the number of runs.
    """
    shipped = base_params or RigParams()
    basis = Basis.simulate(shipped, progress)
    fits = fit_all(basis)
    chosen = choose(fits)
    if plan:
        plan(runs_needed(with_ensemble, with_sensitivity, shipped, sum(f["feasible"] for f in fits)))
    agree, diff = shipped_agrees(chosen["theta"] if chosen else {}, shipped)
    shipped_theta = {c.name: getattr(shipped, c.name) for c in CANDIDATES}
    predicted = basis.row({k: v for k, v in shipped_theta.items() if v})
    ev = evaluate(shipped, progress)
    doc = {
        "format": FORMAT,
        "target": dict(vpaper.PAPER_TABLE2["pdac"]),
        "tolerance": TOLERANCE,
        "setup": {"speeds_pdac_rpm": SPEEDS_PDAC, "speeds_haac_rpm": SPEEDS_HAAC, "dwell_s": DWELL_S, "seed": SEED,
                  "link": "sil", "numeric": "float", "fit_size": SIZE, "shipped_rtol": SHIPPED_RTOL},
        "candidates": [{"name": c.name, "reference": c.reference, "bound": c.bound, "bound_why": c.bound_why,
                        "what": _meta(c.name)["what"], "unit": _meta(c.name)["unit"]} for c in CANDIDATES],
        "fits": fits,
        "chosen": chosen,
        "shipped": shipped_theta,
        "shipped_agrees": agree,
        "shipped_vs_fit": {k: {"fit": a, "shipped": b} for k, (a, b) in diff.items()},
        "superposition_check": {"predicted": predicted, "full_run": ev["pdac"],
                                "relative_error": {k: predicted[k] / ev["pdac"][k] - 1.0 for k in QUANTITIES}},
        "evaluation": {"pdac": ev["pdac"], "pdac_ratios": ratios(ev["pdac"]), "pdac_within": within(ev["pdac"]),
                       "haac": ev["haac"], "haac_ratios": ratios(ev["haac"], "haac"),
                       "haac_within": within(ev["haac"], "haac"), "verdicts": ev["verdicts"], "c7": ev["c7"],
                       "rows": {lab: ev["doc"]["labels"][lab]["rows"] for lab in ("pdac", "haac")}},
    }
    if with_ensemble:
        doc["ensemble"] = ensemble(shipped, fits, progress)
    if with_sensitivity:
        names = [c.name for c in CANDIDATES if getattr(shipped, c.name)]
        doc["sensitivity"] = {"calibrated": sensitivity(shipped, names, progress=progress),
                              "structural": sensitivity(shipped, STRUCTURAL, progress=progress)}
        doc["deciding"] = deciding(doc["sensitivity"], ev["verdicts"])
    return doc


def runs_needed(with_ensemble, with_sensitivity, base_params=None, n_feasible=None):
    """Simulation runs ``calibrate`` makes (for a progress bar); before the fit
    the ensemble's size is not known and its worst case is counted.

    Parameters
    ----------
    with_ensemble, with_sensitivity : bool
        As for `calibrate`.
    base_params : RigParams, optional
        The rig (default RigParams()).
    n_feasible : int, optional
        The feasible fits, once known.
    """
    p = base_params or RigParams()
    n = 1 + len(CANDIDATES) + 2
    if with_ensemble:
        n += 2 * (math.comb(len(CANDIDATES), SIZE) if n_feasible is None else n_feasible)
    if with_sensitivity:
        n += 2 * len(SENSITIVITY_FACTORS) * (sum(1 for c in CANDIDATES if getattr(p, c.name)) + len(STRUCTURAL))
    return n


def deciding(sens, nominal):
    """Parameters whose change within the sweep changes a verdict: {way: [names]}.

    Parameters
    ----------
    sens : dict
        The sweep: {"calibrated": rows, "structural": rows} of `sensitivity`.
    nominal : dict
        The shipped calibration's three verdicts.
    """
    out = {}
    for way in ("paper_ranges", "common_speeds", "per_speed"):
        names = []
        for group in ("calibrated", "structural"):
            for r in sens[group]:
                if r["verdicts"][way] != nominal[way] and r["parameter"] not in names:
                    names.append(r["parameter"])
        out[way] = names
    return out


def _meta(name):
    return next(f.metadata for f in fields(RigParams) if f.name == name)


# -- rendering ----------------------------------------------------------------------

def _g(x, digits=4):
    return "n/a" if x is None else f"{x:.{digits}g}"


def _r(x):
    return "n/a" if x is None else f"{x:.3f}"


ROW_TITLES = (("mean_accel_g", "Average acceleration (g)"), ("mean_disp_mm", "Average displacement (mm)"),
              ("var_accel_g2", "Variance of acceleration (g^2)"), ("var_disp_mm2", "Variance of displacement (mm^2)"))


def _amps(theta):
    return ", ".join(f"{k} = {_g(v, 3)}" for k, v in theta.items()) or "none"


def _verdict_cells(v):
    return " | ".join(v[w] or "n/a" for w in ("paper_ranges", "common_speeds", "per_speed"))


def _ps(c):
    if c.get("n_speeds") is None:
        return "n/a"
    return f"{c['accel_haac']}/{c['n_speeds']}, {c['disp_haac']}/{c['n_speeds']}"


def _vr(c, key):
    v = c.get(key) or {}
    return f"{_r(v.get('accel'))}, {_r(v.get('disp'))}"


def _big(c):
    v = c.get("largest_relative_difference") or {}
    return ", ".join("n/a" if v.get(q) is None else f"{v[q] * 100:.1f} %" for q in ("accel", "disp"))


def _numbers(c):
    """Cells: variance ratios over the paper's ranges and the common speeds,
    per-speed counts, largest per-speed difference."""
    return f"{_vr(c, 'var_ratio_paper_ranges')} | {_vr(c, 'var_ratio_common_speeds')} | {_ps(c)} | {_big(c)}"


NUMBER_HEADS = ("var HAAC/PD-AC, paper ranges (accel, disp) | var HAAC/PD-AC, common speeds (accel, disp) | "
                "speeds where HAAC is smaller (accel, disp) | largest per-speed difference (accel, disp)")


def rows_table(ev):
    """Table 2: PD-AC (calibrated) and HAAC (predicted) against the paper."""
    pp, ph = vpaper.PAPER_TABLE2["pdac"], vpaper.PAPER_TABLE2["haac"]
    out = ["| | PD-AC paper | PD-AC calibrated | ratio | HAAC paper | HAAC predicted | ratio |",
           "|---|---:|---:|---:|---:|---:|---:|",
           "| Speed of motor (rpm) | 300-1600 | 300-1600 | | 600-1600 | 600-1600 | |"]
    for k, title in ROW_TITLES:
        out.append(f"| {title} | {_g(pp[k], 5)} | {_g(ev['pdac'][k], 5)} | {_r(ev['pdac_ratios'][k])} | "
                   f"{_g(ph[k], 5)} | {_g(ev['haac'][k], 5)} | {_r(ev['haac_ratios'][k])} |")
    return "\n".join(out) + "\n"


def verdict_lines(ev):
    """The Markdown lines of claim C7's three verdicts of an evaluation `ev`."""
    return vpaper.render_c7_md(ev["c7"])


def sensitivity_table(sens, nominal):
    """The Markdown table of the parameter sweep `sens` next to the `nominal` calibration.

    Parameters
    ----------
    sens : dict
        The sweep: {"calibrated": rows, "structural": rows}.
    nominal : dict
        The calibration's verdicts and per-speed numbers.
    """
    out = ["| parameter | factor | value | PD-AC within 25 % | C7 paper ranges | C7 common speeds | C7 per speed | "
           + NUMBER_HEADS + " |", "|---|---:|---:|---|---|---|---|---|---|---|---|",
           f"| (calibration) | 1 | | yes | {_verdict_cells(nominal['verdicts'])} | {_numbers(nominal['per_speed'])} |"]
    for group in ("calibrated", "structural"):
        for r in sens[group]:
            out.append(f"| {r['parameter']}{'' if group == 'calibrated' else ' (chosen)'} | {r['factor']:g} | "
                       f"{_g(r['value'], 4)} | {'yes' if r['pdac_within_tolerance'] else 'no'} | "
                       f"{_verdict_cells(r['verdicts'])} | {_numbers(r['per_speed'])} |")
    return "\n".join(out) + "\n"


def ensemble_table(ens):
    """The Markdown table of the ensemble of sensible calibrations `ens`."""
    out = ["| calibration (fitted amplitudes) | largest / bound | PD-AC within 25 % (full run) | C7 paper ranges | "
           "C7 common speeds | C7 per speed | " + NUMBER_HEADS + " |", "|---|---:|---|---|---|---|---|---|---|---|"]
    for e in ens:
        out.append(f"| {_amps(e['theta'])} | {e['extremity']:.2f} | {'yes' if e['pdac_within_tolerance'] else 'no'} | "
                   f"{_verdict_cells(e['verdicts'])} | {_numbers(e['per_speed'])} |")
    return "\n".join(out) + "\n"


def render_md(doc):
    """calibration.md: the whole calibration document `doc` as Markdown."""
    ev = doc["evaluation"]
    s = doc["setup"]
    w = []
    w.append("# Rig calibration against the paper's Table 2\n")
    w.append(f"Generated by `haac rig calibrate`. Fitted: PD-AC's row of Table 2 (mean and variance of the per-speed "
             f"RMS acceleration and displacement over {s['speeds_pdac_rpm'][0]:g}-{s['speeds_pdac_rpm'][-1]:g} rpm), "
             f"within {doc['tolerance'] * 100:g} %. HAAC's row is a prediction. Runs: SIL, {s['numeric']} controller, "
             f"{s['dwell_s']:g} s per speed, plant seed {s['seed']}; the vibration chain of `haac vib report` at its "
             "defaults. docs/rig.md explains the model and the method.\n")
    w.append("## Candidates (the free excitation amplitudes)\n")
    w.append("| parameter | what | unit | basis run at | bound | why the bound |\n|---|---|---|---:|---:|---|")
    for c in doc["candidates"]:
        w.append(f"| {c['name']} | {c['what']} | {c['unit']} | {_g(c['reference'])} | {_g(c['bound'])} | {c['bound_why']} |")
    w.append("")
    w.append(f"## Fits (every {s['fit_size']} of the candidates; predicted by superposition)\n")
    w.append("| fitted amplitudes | mean accel | var accel | mean disp | var disp | within 25 % | largest / bound |")
    w.append("|---|---:|---:|---:|---:|---|---:|")
    for f in doc["fits"]:
        r = f["ratios"]
        w.append(f"| {_amps(f['theta'])} | {_r(r['mean_accel_g'])} | {_r(r['var_accel_g2'])} | {_r(r['mean_disp_mm'])} | "
                 f"{_r(r['var_disp_mm2'])} | {'yes' if f['feasible'] else 'no'} | {f['extremity']:.2f} |")
    w.append("\n(ratios computed / paper)\n")
    ch = doc["chosen"]
    w.append("## Shipped calibration\n")
    if ch is None:
        w.append("No fit reaches the tolerance with every amplitude within its bound.\n")
    else:
        w.append(f"Chosen: the sensible fit whose largest amplitude relative to its bound is smallest "
                 f"({ch['extremity']:.2f}). Shipped in `RigParams` (host/haac/plant/rig.py), to three digits: "
                 f"**{'agrees' if doc['shipped_agrees'] else 'DIFFERS'}** (tolerance {s['shipped_rtol'] * 100:g} %).\n")
        w.append("| parameter | fitted | shipped |\n|---|---:|---:|")
        for k, v in doc["shipped_vs_fit"].items():
            w.append(f"| {k} | {_g(v['fit'], 4)} | {_g(v['shipped'], 4)} |")
        w.append("")
    sc = doc["superposition_check"]["relative_error"]
    w.append("## PD-AC calibrated, HAAC predicted (full runs through the report)\n")
    w.append(rows_table(ev))
    w.append("Superposition against the full PD-AC run: " + ", ".join(
        f"{k} {v * 100:+.2f} %" for k, v in sc.items()) + ".\n")
    w.append("## Claim C7, three ways\n")
    w.append(verdict_lines(ev))
    w.append(tally_text(doc) + "\n")
    if "ensemble" in doc:
        w.append("## Every sensible calibration (the ensemble)\n")
        w.append(ensemble_table(doc["ensemble"]))
    if "sensitivity" in doc:
        w.append("## Sensitivity (each parameter x0.5 and x1.5, full runs of both controllers)\n")
        w.append(sensitivity_table(doc["sensitivity"], {"verdicts": ev["verdicts"],
                                                        "per_speed": _counts(ev["c7"])}))
        w.append(deciding_text(doc["deciding"]) + "\n")
    return "\n".join(w)


def deciding_text(dec):
    """One line naming the parameters that decide C7, per way of judging it (`dec`)."""
    parts = []
    for way, title in (("paper_ranges", "over the paper's ranges"), ("common_speeds", "over the common speeds"),
                       ("per_speed", "per speed")):
        names = dec[way]
        parts.append(f"{title}: {', '.join(names) if names else 'none'}")
    return "Parameters whose change within the sweep changes a verdict: " + "; ".join(parts) + "."


def tally_text(doc):
    """How often each way reproduces C7 over the ensemble and the sweep (one paragraph)."""
    ev = doc["evaluation"]
    groups = []
    if "ensemble" in doc:
        groups.append(("sensible calibrations", [e["verdicts"] for e in doc["ensemble"]]))
    if "sensitivity" in doc:
        groups.append(("cases of the sensitivity sweep", [r["verdicts"] for g in ("calibrated", "structural")
                                                          for r in doc["sensitivity"][g]]))
    parts = []
    for way, title in (("paper_ranges", "over the paper's ranges"), ("common_speeds", "over the common speeds"),
                       ("per_speed", "per speed")):
        cells = [f"{sum(v[way] == 'reproduced' for v in vs)} of {len(vs)} {name}" for name, vs in groups]
        parts.append(f"{title} in {' and '.join(cells)}" if cells else title)
    head = (f"With the shipped calibration C7 is {ev['verdicts']['paper_ranges']} over the paper's ranges, "
            f"{ev['verdicts']['common_speeds']} over the common speeds and {ev['verdicts']['per_speed']} per speed. ")
    text = head + ("C7 is reproduced " + "; ".join(parts) + "." if groups else "")
    if "ensemble" in doc:
        ens = doc["ensemble"]
        cr = [e["per_speed"]["var_ratio_common_speeds"] for e in ens]
        acc = [c["accel"] for c in cr if c["accel"] is not None]
        disp = [c["disp"] for c in cr if c["disp"] is not None]
        if acc and disp:
            none = not any(e["verdicts"]["common_speeds"] == "reproduced" for e in ens)
            text += (f" Over the common speeds the variance ratio HAAC / PD-AC of the sensible calibrations spans "
                     f"{min(acc):.3f}-{max(acc):.3f} (acceleration) and {min(disp):.3f}-{max(disp):.3f} "
                     "(displacement)" + (": no physically sensible calibration of this rig makes both of HAAC's "
                                          "variances smaller there." if none else "."))
    return text


DOCS_BEGIN = "<!-- haac rig calibrate --docs: begin -->"
DOCS_END = "<!-- haac rig calibrate --docs: end -->"


def render_docs_block(doc):
    """The C7 part of docs/results.md."""
    ev = doc["evaluation"]
    w = [DOCS_BEGIN, "## Section IV: claim C7 on the simulated rig\n",
         "Generated by `haac rig calibrate --ensemble --sensitivity --docs docs/results.md` (`make rig-results`); "
         "do not edit by hand. The rig model and the calibration method: docs/rig.md. PD-AC's row is fitted to the "
         f"paper's within {doc['tolerance'] * 100:g} %; HAAC's row is predicted (same rig, same excitations).\n",
         rows_table(ev), verdict_lines(ev), tally_text(doc) + "\n"]
    if "ensemble" in doc:
        w += ["### Every sensible calibration\n",
              "Each row is a different set of four free amplitudes fitted to PD-AC's row, each amplitude within its "
              "physical bound (docs/rig.md); the shipped calibration is the first.\n", ensemble_table(doc["ensemble"])]
    if "sensitivity" in doc:
        w += ["### Sensitivity\n", sensitivity_table(doc["sensitivity"], {"verdicts": ev["verdicts"],
                                                                          "per_speed": _counts(ev["c7"])}),
              deciding_text(doc["deciding"]) + "\n"]
    w.append(DOCS_END)
    return "\n".join(w) + "\n"


def replace_docs_block(text, block):
    """``text`` with its generated C7 block replaced by ``block`` (appended when absent).

    Parameters
    ----------
    text : str
        The document (docs/results.md).
    block : str
        The new block, markers included (`render_docs_block`).
    """
    i, j = text.find(DOCS_BEGIN), text.find(DOCS_END)
    if i >= 0 and j > i:
        return text[:i] + block + text[j + len(DOCS_END):].lstrip("\n")
    return text.rstrip("\n") + "\n\n" + block


def docs_block_of(text):
    """The generated C7 block of ``text``, or None."""
    i, j = text.find(DOCS_BEGIN), text.find(DOCS_END)
    return text[i:j + len(DOCS_END)] + "\n" if i >= 0 and j > i else None


def params_table_md(params=None):
    """The parameter table of docs/rig.md: value, unit, source of every field."""
    p = params or RigParams()
    out = ["| parameter | what | value | unit | source |", "|---|---|---:|---|---|"]
    for f in fields(RigParams):
        v = getattr(p, f.name)
        out.append(f"| `{f.name}` | {f.metadata['what']} | {_g(v, 4)} | {f.metadata['unit']} | {f.metadata['source']} |")
    return "\n".join(out) + "\n"
