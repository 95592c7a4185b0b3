"""Argument builders shared by the subcommands (scenario options)."""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Callable, Sequence

from haac.errors import UsageError
from haac.plant import PLANTS
from haac.run.scenario import ADAPT_READINGS, CONTROLLERS, NUMERICS, PARAM, PRESETS, Scenario


def positive_float(lo: float, hi: float, what: str) -> Callable[[str], float]:
    """An argparse type: a float in [lo, hi], else a UsageError naming the option.

    Parameters
    ----------
    lo, hi : float
        The accepted range.
    what : str
        The option's name for the message.
    """
    def conv(s: str) -> float:
        try:
            v = float(s)
        except ValueError:
            raise UsageError(f"{what}: not a number: {s!r}") from None
        if not math.isfinite(v):
            raise UsageError(f"{what}: {s!r} is not a finite number (expected {lo:g}..{hi:g})")
        if not (lo <= v <= hi):
            raise UsageError(f"{what}: {v:g} is outside {lo:g}..{hi:g}")
        return v
    conv.__name__ = what
    return conv


def add_scenario_arguments(p: argparse.ArgumentParser, controllers: Sequence[str] = tuple(CONTROLLERS)) -> None:
    """The options that make a Scenario (controller, disturbance, rate, numeric backend, ...).

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    controllers : tuple of str
        The controllers the subcommand offers.
    """
    g = p.add_argument_group("scenario")
    g.add_argument("--controller", choices=controllers, default="haac", help="control law (default haac)")
    g.add_argument("--model", choices=list(PLANTS), default="arm2",
                   help="the drive's plant model and the simulated plant: " +
                        "; ".join(f"{m.name}: {m.summary}" for m in PLANTS.values()) + " (default arm2)")
    g.add_argument("--disturbance", type=int, choices=sorted({k for m in PLANTS.values() for k in m.disturbances}),
                   default=None, help="the arm: 0 none, 1 eq. (26) (= 25), 2 eq. (27), 3 eq. (28) (default 1); "
                                      "the rig: 0, its own (default)")
    g.add_argument("--duration", type=str, default="10", metavar="S", help="simulated seconds (default 10)")
    g.add_argument("--rate", type=str, default="800", metavar="HZ",
                   help="control rate, 800..10000 Hz (default 800)")
    g.add_argument("--numeric", choices=list(NUMERICS), default="float",
                   help="numeric backend of the controller (default float)")
    g.add_argument("--preset", choices=list(PRESETS), default="paper",
                   help="paper: the paper's cases; production: + saturation, anti-windup, projection, "
                        "semi-implicit super-twisting (default paper)")
    g.add_argument("--adapt", choices=list(ADAPT_READINGS), default="literal",
                   help="reading of eq. (9): literal = gain Gamma^-1 = 0.2, gamma = gain Gamma = 5 "
                        "(default literal)")
    g.add_argument("--substeps", type=str, default="4", metavar="N", help="RK4 substeps per period (default 4)")
    g.add_argument("--delay", action="store_true", help="one-period measurement delay")
    g.add_argument("--param", action="append", default=[], metavar="NAME[I]=VALUE",
                   help="override a controller parameter, e.g. kf[1]=150 (names: " + ", ".join(PARAM) +
                        "; elements and ranges: docs/protocol.md, Controller parameters)")
    w = p.add_argument_group("departures of the simulated world from the nominal one")
    w.add_argument("--plant-error", default="0,0,0", metavar="E1,E2,E3",
                   help="errors of the plant's p1, p2, p3 in %%: the simulated arm has P (1 + E/100), the "
                        "controller is not told; write a negative first error as --plant-error=-10,0,0 "
                        "(default 0,0,0)")
    w.add_argument("--q-noise", default="0", metavar="RAD",
                   help="standard deviation of white Gaussian noise on each measured q (default 0)")
    w.add_argument("--qdot-noise", default="0", metavar="RAD_S",
                   help="standard deviation of white Gaussian noise on each measured qdot (default 0)")
    w.add_argument("--seed", default="0", metavar="N", help="seed of the sensor noise (default 0)")


_PARAM_RE = re.compile(r"^([a-z0-9_]+)(?:\[(\d+)\])?=(.+)$")


def parse_param(item: str) -> tuple[str, int, float]:
    """'NAME[I]=VALUE' -> (name, index, value), checked against the parameter table
    (firmware/proto/haac_params.toml: names, elements, ranges) as the drive checks it."""
    from haac.proto.params import check

    m = _PARAM_RE.match(item)
    if not m or m.group(1) not in PARAM:
        raise UsageError(f"--param: expected NAME[I]=VALUE with a known name, got {item!r}")
    try:
        value = float(m.group(3))
    except ValueError:
        raise UsageError(f"--param {item}: not a number") from None
    index = int(m.group(2) or 0)
    try:
        check(m.group(1), index, value)
    except ValueError as e:
        raise UsageError(f"--param {e}") from None
    return m.group(1), index, value


def scenario_from_args(args: argparse.Namespace) -> Scenario:
    """The Scenario of the parsed options; a bad value is a UsageError naming the option.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    haac.run.scenario.Scenario
    """
    duration = positive_float(1e-3, 3600.0, "--duration")(args.duration)
    rate = positive_float(800.0, 10000.0, "--rate")(args.rate)
    try:
        substeps = int(args.substeps)
    except ValueError:
        raise UsageError(f"--substeps: not an integer: {args.substeps!r}") from None
    if not 1 <= substeps <= 64:
        raise UsageError(f"--substeps: {substeps} is outside 1..64")
    params = [parse_param(item) for item in args.param]
    parts = args.plant_error.split(",")
    if len(parts) != 3:
        raise UsageError(f"--plant-error: expected three percentages E1,E2,E3, got {args.plant_error!r}")
    plant_error = tuple(positive_float(-90.0, 900.0, "--plant-error")(x) for x in parts)
    q_noise = positive_float(0.0, 1.0, "--q-noise")(args.q_noise)
    qdot_noise = positive_float(0.0, 100.0, "--qdot-noise")(args.qdot_noise)
    try:
        seed = int(args.seed)
    except ValueError:
        raise UsageError(f"--seed: not an integer: {args.seed!r}") from None
    if not 0 <= seed < 2**63:
        raise UsageError(f"--seed: {seed} is outside 0..2^63-1")
    try:
        return Scenario(controller=args.controller, disturbance=args.disturbance, duration_s=duration,
                        rate_hz=rate, numeric=args.numeric, preset=args.preset, model=args.model, adapt=args.adapt,
                        substeps=substeps, delay=args.delay, params=params, plant_error_pct=plant_error,
                        q_noise_rad=q_noise, qdot_noise_rad_s=qdot_noise, seed=seed)
    except ValueError as e:
        raise UsageError(_option_message(str(e))) from None


def _option_message(text: str) -> str:
    """A Scenario's refusal in the command line's words (plant_error_pct: --plant-error, ...)."""
    for field_name, option in (("plant_error_pct", "--plant-error"), ("disturbance", "--disturbance")):
        if text.startswith(field_name):
            return option + text[len(field_name):]
    return text
