"""The firmware's models as the identification sees them: Phi(q, q', v, a) with
D a + C v + G = Phi P, and D(q), vectorised over samples.

Written from docs/maths.md (section 2, the regressor (R)) and firmware/core/model_rig1.c's
definition, independently of the C code; ``firmware_regressor`` evaluates the firmware's own
regressor through the SIL library, and tests/host/test_ident.py checks that the two agree.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from haac.errors import UsageError
from haac.plant.arm2 import G1
from haac.run.scenario import MODELS


@dataclass(frozen=True)
class ModelInfo:
    """What the identification needs to know of a model.

    Parameters
    ----------
    name : str
        The drive's name of the model (haac.run.scenario.MODELS).
    n, m : int
        Joints and parameters.
    params : tuple of str
        Names of P's elements.
    units : tuple of str
        Their units.
    nominal : tuple of float
        The catalogue values (firmware/core/model_info.c), for checks and comparison only.
    rated_nm : tuple of float
        The drive's rated torque per joint (model_info.c).
    """
    name: str
    n: int
    m: int
    params: tuple
    units: tuple
    nominal: tuple
    rated_nm: tuple


INFO = {
    "arm2": ModelInfo("arm2", 2, 3, ("p1", "p2", "p3"), ("kg m^2",) * 3, (11.6052, 3.9570, 5.1441), (1500.0, 600.0)),
    "arm2-printed": ModelInfo("arm2-printed", 2, 3, ("p1", "p2", "p3"), ("kg m^2",) * 3, (11.6052, 3.9570, 5.1441),
                              (1500.0, 600.0)),
    "rig1": ModelInfo("rig1", 1, 3, ("J", "b", "g_r"), ("kg m^2", "N m s/rad", "N m"), (58.85, 20.0, 18.5),
                      (412.0,)),
}


def model_info(name: str, supported: tuple = tuple(INFO)) -> ModelInfo:
    """The model `name`, or a UsageError that says which models the drive runs.

    Parameters
    ----------
    name : str
        A model name.
    supported : tuple of str
        The models the caller accepts.
    """
    if name not in MODELS:
        raise UsageError(f"--model {name}: the drive runs no such model (it runs {', '.join(MODELS)})")
    if name not in supported:
        raise UsageError(f"--model {name}: this command identifies {', '.join(supported)}")
    return INFO[name]


def regressor(model: str, q, qdot, v, a) -> np.ndarray:
    """Phi(q, q', v, a) of `model` for N samples: shape (N, n, m).

    Parameters
    ----------
    model : str
        "arm2", "arm2-printed" or "rig1".
    q, qdot, v, a : array_like, shape (N, n)
        Positions, velocities, and the velocity and acceleration Phi multiplies (q' and q''
        for the inverse dynamics).
    """
    q, qdot, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qdot, v, a))
    n = len(q)
    if model == "rig1":
        phi = np.empty((n, 1, 3))
        phi[:, 0, 0] = a[:, 0]
        phi[:, 0, 1] = v[:, 0]
        phi[:, 0, 2] = np.cos(q[:, 0])
        return phi
    if model not in ("arm2", "arm2-printed"):
        raise ValueError(f"unknown model {model!r}")
    c1 = np.cos(q[:, 1] if model == "arm2-printed" else q[:, 0])
    c2, s2 = np.cos(q[:, 1]), np.sin(q[:, 1])
    c12 = np.cos(q[:, 0] + q[:, 1])
    a12 = a[:, 0] + a[:, 1]
    phi = np.zeros((n, 2, 3))
    phi[:, 0, 0] = a[:, 0] + G1 * c1
    phi[:, 0, 1] = a12
    phi[:, 0, 2] = c2 * (2 * a[:, 0] + a[:, 1]) - s2 * (qdot[:, 1] * v[:, 0] + (qdot[:, 0] + qdot[:, 1]) * v[:, 1]) \
        + G1 * c12
    phi[:, 1, 1] = a12
    phi[:, 1, 2] = c2 * a[:, 0] + s2 * qdot[:, 0] * v[:, 0] + G1 * c12
    return phi


def inertia(model: str, p, q) -> np.ndarray:
    """D(q) of `model` for parameters p at N positions: shape (N, n, n).

    Parameters
    ----------
    model : str
        A model name.
    p : array_like, shape (m,)
        Parameters.
    q : array_like, shape (N, n)
        Positions.
    """
    p = np.asarray(p, dtype=float)
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if model == "rig1":
        return np.full((len(q), 1, 1), p[0])
    c2 = np.cos(q[:, 1])
    d = np.empty((len(q), 2, 2))
    d[:, 0, 0] = p[0] + p[1] + 2 * p[2] * c2
    d[:, 0, 1] = d[:, 1, 0] = p[1] + p[2] * c2
    d[:, 1, 1] = p[1]
    return d


def firmware_regressor(model: str, q, qdot, v, a, numeric: str = "f32") -> np.ndarray:
    """The firmware's Phi (firmware/core/model_*.c) through the SIL library, shape (N, n, m).

    Parameters
    ----------
    model : str
        A model name.
    q, qdot, v, a : array_like, shape (N, n)
        As for `regressor` (passed as float32).
    numeric : {"f32", "q16"}
        The numeric backend.
    """
    from haac.drive.sil import library

    lib = library()
    fn = lib.sil_model_regressor
    f32p = ctypes.POINTER(ctypes.c_float)
    fn.argtypes = [ctypes.c_char_p, ctypes.c_int, f32p, f32p, f32p, f32p, f32p]
    info = INFO[model]
    arrs = [np.ascontiguousarray(np.atleast_2d(x), dtype=np.float32) for x in (q, qdot, v, a)]
    out = np.zeros((len(arrs[0]), info.n, info.m), dtype=np.float32)
    row = np.zeros(info.n * info.m, dtype=np.float32)
    for k in range(len(arrs[0])):
        xs = [np.ascontiguousarray(x[k]) for x in arrs]
        err = fn(numeric.encode(), MODELS[model], *(x.ctypes.data_as(f32p) for x in xs), row.ctypes.data_as(f32p))
        if err != 0:
            raise ValueError(f"sil_model_regressor: error {err}")
        out[k] = row.reshape(info.n, info.m)
    return out.astype(float)
