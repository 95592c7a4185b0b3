"""One classical Runge-Kutta (RK4) step of a mechanism of two coordinates, for every plant.

``rk4_step`` advances q'' = f(q, q') by dt; the plant gives f as ``accel(args, u, q1, q2, v1,
v2)``, where ``u`` is what changes within the step, given at its start, midpoint and end (the
disturbance's time terms of the arm, the current loop's torque of the rig). It is ``@jitable``: the plants' Python code calls it, and
numba compiles the same source into the compiled loops (haac.run.fast, the rig's kernel).
"""

from collections.abc import Callable
from typing import Any

from haac.jitable import jitable


@jitable
def rk4_step(accel: Callable[..., tuple[float, float]], args: tuple[Any, ...], u0: Any, um: Any, ue: Any,
             q1: float, q2: float, v1: float, v2: float, dt: float) -> tuple[float, float, float, float]:
    """One RK4 step of dt seconds; returns (q1, q2, v1, v2) at its end.

    Parameters
    ----------
    accel : callable
        ``accel(args, u, q1, q2, v1, v2) -> (a1, a2)``, the accelerations.
    args : tuple
        Passed to `accel` unchanged.
    u0, um, ue : object
        `accel`'s `u` at the start, the midpoint and the end of the step.
    q1, q2, v1, v2 : float
        Positions and velocities at the start.
    dt : float
        The step, seconds.
    """
    half = 0.5 * dt
    a1, a2 = accel(args, u0, q1, q2, v1, v2)
    w1, w2 = v1 + half * a1, v2 + half * a2
    b1, b2 = accel(args, um, q1 + half * v1, q2 + half * v2, w1, w2)
    x1, x2 = v1 + half * b1, v2 + half * b2
    c1, c2 = accel(args, um, q1 + half * w1, q2 + half * w2, x1, x2)
    y1, y2 = v1 + dt * c1, v2 + dt * c2
    d1, d2 = accel(args, ue, q1 + dt * x1, q2 + dt * x2, y1, y2)
    sixth = dt / 6.0
    return (q1 + sixth * (v1 + 2.0 * w1 + 2.0 * x1 + y1), q2 + sixth * (v2 + 2.0 * w2 + 2.0 * x2 + y2),
            v1 + sixth * (a1 + 2.0 * b1 + 2.0 * c1 + d1), v2 + sixth * (a2 + 2.0 * b2 + 2.0 * c2 + d2))
