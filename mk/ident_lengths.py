"""How short the identification excitations can be (SIL): the issue 26 checks per length.

    .venv/bin/python mk/ident_lengths.py frf T:N [T:N ...]
    .venv/bin/python mk/ident_lengths.py dyn F:N:L:C:S [...]

frf T:N: `haac ident frf --period-s T --periods N` (plus one period of transient), nominal and
with the stiffness halved; the errors of the mode, of the halved mode's ratio times sqrt 2 and of
the halved mode against the model, seed 1 and the worst over the seeds. dyn F:N:L:C:S: an
excitation of fundamental F Hz, N periods, L harmonics (one start of the optimisation), the
estimator's cut-off C Hz and trim S s, the robustness sweep's largest noise; the worst error of
each parameter over the seeds and the widest 95 % half-interval. Prints one line per length and
the margin (2 % minus the worst error, in percentage points); a measurement, not a test
(docs/identification.md, "Over vcan").
"""

import math
import sys

import numpy as np

SEEDS = range(1, 9)


def frf_row(arg: str) -> str:
    """One length of ``haac ident frf`` over the seeds."""
    from haac.ident import frf
    from haac.link import SilLink

    period, periods = float(arg.split(":")[0]), int(arg.split(":")[1])
    p = frf.RigParams()
    half = p.with_(k_nm_per_rad=p.k_nm_per_rad / 2)
    errs = []
    for s in SEEDS:
        r0, _ = frf.identify(p, SilLink, period_s=period, periods=periods, progress=False, seed=s)
        r1, _ = frf.identify(half, SilLink, period_s=period, periods=periods, progress=False, seed=s)
        m0, m1 = r0["modes_hz"][0], r1["modes_hz"][0]
        errs.append((100 * (m0 / p.torsional_hz - 1), 100 * (m1 / m0 * math.sqrt(2) - 1),
                     100 * (m1 / half.torsional_hz - 1)))
    e = np.array(errs)
    return (f"frf {period:g} s x ({periods} + 1), {r0['run']['steps']} steps: seed 1 mode {e[0, 0]:+.3f} %, "
            f"ratio {e[0, 1]:+.3f} %, halved vs model {e[0, 2]:+.3f} %; worst {np.abs(e).max():.3f} %, "
            f"margin {2 - np.abs(e).max():.2f} pp")


def dyn_row(arg: str) -> str:
    """One length of ``haac ident dynamics`` over the seeds."""
    from haac.ident import dynamics, estimate, excitation as exmod
    from haac.plant.arm2 import P_TRUE

    f, n, L, c, trim = arg.split(":")
    lim = exmod.default_limits("arm2")
    s = estimate.Settings(cutoff_hz=float(c), trim_s=float(trim))
    exc = exmod.optimize("arm2", lim, float(f), int(L), int(n), starts=1)
    dynamics.check(exc, lim, "arm2", s, 1 / 800)
    P = np.array(P_TRUE)
    errs, half = [], []
    for seed in SEEDS:
        sc = dynamics.world("arm2", "haac", 800.0, "float", exc.duration_s, (0, 0, 0), 1e-4, 2e-2, seed)
        est = estimate.identify(dynamics.run_sil(exc, sc, lim, progress=False), "arm2", s)
        errs.append(100 * (est.p_hat - P) / P)
        half.append(100 * (est.ci95[:, 1] - est.ci95[:, 0]) / 2 / est.p_hat)
    w = np.abs(np.array(errs)).max(axis=0)
    return (f"dyn {f} Hz x {n}, L {L}, cut-off {c} Hz, trim {trim} s: {exc.duration_s:g} s, "
            f"{int(round(exc.duration_s * 800))} steps; worst {' / '.join(f'{x:.3f}' for x in w)} %, margin "
            f"{2 - w.max():.2f} pp, widest half-interval {np.max(half):.2f} %")


def main(argv: list) -> int:
    """Print one line per length given."""
    if len(argv) < 2 or argv[0] not in ("frf", "dyn"):
        print(__doc__)
        return 2
    for a in argv[1:]:
        print(frf_row(a) if argv[0] == "frf" else dyn_row(a), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
