"""What a run is: controller, disturbance, rate, numeric backend, options,
and the departures of the simulated world from the nominal one (plant
parameter errors, sensor noise, measurement delay)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

from haac.drive.sil import NUMERIC_ID
from haac.plant import plant_model
from haac.proto.frames import CONTROLLERS, MODELS, PARAM, PRESETS
from haac.proto.registry import law_presets

NUMERICS = tuple(NUMERIC_ID)

# The two readings of eq. (9): P-hat' = -Gamma^-1 Phi^T s (literal, gain 1/5)
# or -Gamma Phi^T s (gain 5).
ADAPT_READINGS = {"literal": 0.2, "gamma": 5.0}

__all__ = ["ADAPT_READINGS", "CONTROLLERS", "MODELS", "NUMERICS", "PARAM", "PRESETS", "Scenario"]


@dataclass
class Scenario:
    """One run: what the drive runs and the world it runs in; bad values raise ValueError.

    Parameters
    ----------
    controller : {"haac", "pdac", "smac"}
        The control law.
    disturbance : int, optional
        A key of the model's disturbances (the arm: 0 none, 1-3 eqs. (26)-(28); the rig: 0,
        its own); default the model's (the arm: 1, the rig: 0).
    duration_s, rate_hz : float
        Length of the run and control rate.
    numeric : {"float", "fixed"}
        The drive's numeric backend.
    preset : {"paper", "production"}
        The controller's parameter preset.
    model : str
        The drive's plant model and the simulated plant (haac.proto.frames.MODELS,
        haac.plant.PLANTS): "arm2", "arm2-printed" or "rig1".
    adapt : {"literal", "gamma"}
        The reading of eq. (9).
    substeps : int
        RK4 substeps per control period.
    delay : bool
        One period of measurement delay.
    params : list of (str, int, float)
        Extra parameters (name as ``haac sim --param``, index, value).
    plant_error_pct : tuple of float
        The arm's P is P_TRUE * (1 + error / 100); the controller is not told.
    q_noise_rad, qdot_noise_rad_s : float
        Standard deviations of white Gaussian noise on each measured sample.
    seed : int
        Seed of the noise.
    """
    controller: str = "haac"
    disturbance: int = None  # type: ignore[assignment]  # None: the model's default (__post_init__)
    duration_s: float = 10.0
    rate_hz: float = 800.0
    numeric: str = "float"
    preset: str = "paper"
    model: str = "arm2"
    adapt: str = "literal"          # reading of eq. (9)
    substeps: int = 4               # RK4 substeps per control period
    delay: bool = False             # one-period measurement delay
    params: list[tuple[str, int, float]] = field(default_factory=list)  # extra (name, index, value)
    # the arm's P = (p1, p2, p3) is P_TRUE * (1 + error / 100); the controller is not told
    plant_error_pct: tuple[float, ...] = (0.0, 0.0, 0.0)
    # white Gaussian noise added to each measured sample (standard deviations), drawn from seed
    q_noise_rad: float = 0.0
    qdot_noise_rad_s: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        if self.controller not in CONTROLLERS:
            raise ValueError(f"unknown controller {self.controller!r}")
        if self.numeric not in NUMERICS:
            raise ValueError(f"unknown numeric backend {self.numeric!r}")
        if self.preset not in PRESETS:
            raise ValueError(f"unknown preset {self.preset!r}")
        have = law_presets()[self.controller]
        if self.preset not in have:
            raise ValueError(f"law {self.controller!r} has no preset {self.preset!r} (it has: {', '.join(have) or 'none'})"
                             f": give its [[law]] row in firmware/proto/haac_registry.toml presets.{self.preset} = "
                             "{...}, then make gen")
        if self.adapt not in ADAPT_READINGS:
            raise ValueError(f"unknown reading of eq. (9) {self.adapt!r}")
        pm = plant_model(self.model)
        if self.disturbance is None:
            self.disturbance = pm.default_disturbance
        if self.disturbance not in pm.disturbances:
            raise ValueError(f"disturbance {self.disturbance!r}: model {self.model} has "
                             + ", ".join(f"{k} ({v})" for k, v in pm.disturbances.items()))
        self.plant_error_pct = tuple(float(x) for x in self.plant_error_pct)
        pm.check(self)
        for name in ("q_noise_rad", "qdot_noise_rad_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"{name}: a standard deviation >= 0, got {v!r}")
        if not 0 <= self.seed < 2**63:
            raise ValueError(f"seed: 0..2^63-1, got {self.seed!r}")

    @property
    def p_true(self) -> tuple[float, ...]:
        """The true values of the model's parameters P in the simulated plant (the arm's
        (p1, p2, p3) with the plant errors, kg m^2)."""
        return plant_model(self.model).p_true(self)

    @property
    def noisy(self) -> bool:
        """Whether the measured samples get noise."""
        return self.q_noise_rad > 0.0 or self.qdot_noise_rad_s > 0.0

    @property
    def period_us(self) -> int:
        """The control period, microseconds (as the drive takes it)."""
        return int(round(1e6 / self.rate_hz))

    @property
    def h(self) -> float:
        """The control period, seconds."""
        return self.period_us * 1e-6

    @property
    def steps(self) -> int:
        """Control steps of the run."""
        return int(round(self.duration_s / self.h))

    def param_frames(self) -> list[tuple[int, int, float]]:
        """(param_id, index, value) to send after the preset, in order."""
        out: list[tuple[int, int, float]] = [(PARAM["period_us"], 0, float(self.period_us))]
        if self.controller != "smac":
            g = ADAPT_READINGS[self.adapt]
            out += [(PARAM["adapt_gain"], j, g) for j in range(3)]
        for name, index, value in self.params:
            out.append((PARAM[name], int(index), float(value)))
        return out

    def label(self) -> str:
        """A short name of the run (controller, disturbance, backend; the model unless arm2)."""
        name = f"{self.controller}-d{self.disturbance}-{self.numeric}"
        return name if self.model == "arm2" else f"{self.model}-{name}"

    def as_dict(self) -> dict[str, Any]:
        """The scenario as JSON-ready values, with the derived period and adaptation gain."""
        d = asdict(self)
        d["period_us"] = self.period_us
        d["adapt_gain"] = ADAPT_READINGS[self.adapt]
        d["plant_error_pct"] = list(self.plant_error_pct)
        return d
