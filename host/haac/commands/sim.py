"""haac sim: one software-in-the-loop run of the firmware's controller."""

import argparse
from haac.commands.common import add_scenario_arguments, scenario_from_args
from haac.outdir import OutputDir, check_writable_parent
from haac.run import LOOPS

DESCRIPTION = """Run the firmware's control code (built as a library) against a Python plant, in
lockstep, exchanging the same CAN frames as a HIL run: --model names the drive's model and the
simulated plant (arm2: the paper's 2-link arm; rig1: the section IV test rig, one joint on a ramp).
Writes DIR/run.csv (t, then q, q_d, e, qdot, tau of each joint, P-hat, s, kappa2 per step),
DIR/metrics.json and figures in the style of the paper's Figs. 2-8."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``haac sim``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    add_scenario_arguments(p)
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created; replaced files only)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--loop", choices=LOOPS, default="auto",
                   help="the host loop: compiled (numba, the fast one), python (the reference; the same run "
                        "to the bit) or auto (compiled where numba is installed; default)")


def run(args: argparse.Namespace) -> int:
    """``haac sim``: one run against the in-process drive into run.csv, metrics and plots.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    # imported here, not for --help: numpy, the drive library and matplotlib take seconds
    from haac.link import SilLink
    from haac.run import runner
    from haac.sim import metrics as metricsmod
    from haac.sim import output

    sc = scenario_from_args(args)
    check_writable_parent(args.out)
    with OutputDir(args.out) as out:  # created first: an unwritable DIR fails before the run
        link = SilLink(sc)
        data, info = runner.run(sc, link, progress=not args.quiet, loop=args.loop)
        m = metricsmod.compute(data, info, sc)
        m["link"] = "sil"
        m["loop"] = info["loop"]
        output.write_run(out, data, m, plot=not args.no_plots, title=sc.label())
    if not args.quiet:
        rms = ", ".join(f"{x:.3g}" for x in m["rms_error_rad"])
        peak = ", ".join(f"{x:.0f}" for x in m["peak_torque_nm"])
        print(f"{sc.label()}: rms error {rms} rad; peak torque {peak} N m; "
              f"{m['real_time_factor']:.1f}x real time ({info['loop']} loop) -> {args.out}")
    return 0
