"""What a run is: controller, disturbance, rate, numeric backend, options,
and the departures of the simulated world from the nominal one (plant
parameter errors, sensor noise, measurement delay)."""

import math
from dataclasses import asdict, dataclass, field

from haac.plant.arm2 import P_TRUE
from haac.proto.frames import CONTROLLERS, MODELS, PARAM, PRESETS

NUMERICS = ("float", "fixed")
NUMERIC_ID = {"float": "f32", "fixed": "q16"}

# The two readings of eq. (9): P-hat' = -Gamma^-1 Phi^T s (literal, gain 1/5)
# or -Gamma Phi^T s (gain 5).
ADAPT_READINGS = {"literal": 0.2, "gamma": 5.0}


def is_arm(p):
    """Whether P = (p1, p2, p3) is an arm's: D(q) positive definite for every q, i.e.
    det D = p1 p2 - p3^2 cos^2 q2 > 0 (point masses give p3^2 / (p1 p2) = m2 / (m1 + m2) < 1)."""
    return p[0] > 0 and p[1] > 0 and p[2] * p[2] < p[0] * p[1]


@dataclass
class Scenario:
    """One run: what the drive runs and the world it runs in; bad values raise ValueError.

    Parameters
    ----------
    controller : {"haac", "pdac", "smac"}
        The control law.
    disturbance : int
        0 none, 1-3 eqs. (26)-(28).
    duration_s, rate_hz : float
        Length of the run and control rate.
    numeric : {"float", "fixed"}
        The drive's numeric backend.
    preset : {"paper", "production"}
        The controller's parameter preset.
    model : {"arm2", "arm2-printed", "rig1"}
        The plant model.
    adapt : {"literal", "gamma"}
        The reading of eq. (9).
    substeps : int
        RK4 substeps per control period.
    delay : bool
        One period of measurement delay.
    params : list of (str, int, float)
        Extra parameters (name as ``haac sim --param``, index, value).
    plant_error_pct : tuple of float
        The plant's P is P_TRUE * (1 + error / 100); the controller is not told.
    q_noise_rad, qdot_noise_rad_s : float
        Standard deviations of white Gaussian noise on each measured sample.
    seed : int
        Seed of the noise.
    """
    controller: str = "haac"
    disturbance: int = 1
    duration_s: float = 10.0
    rate_hz: float = 800.0
    numeric: str = "float"
    preset: str = "paper"
    model: str = "arm2"
    adapt: str = "literal"          # reading of eq. (9)
    substeps: int = 4               # RK4 substeps per control period
    delay: bool = False             # one-period measurement delay
    params: list = field(default_factory=list)  # extra (name, index, value)
    # the plant's P = (p1, p2, p3) is P_TRUE * (1 + error / 100); the controller is not told
    plant_error_pct: tuple = (0.0, 0.0, 0.0)
    # white Gaussian noise added to each measured sample (standard deviations), drawn from seed
    q_noise_rad: float = 0.0
    qdot_noise_rad_s: float = 0.0
    seed: int = 0

    def __post_init__(self):
        if self.controller not in CONTROLLERS:
            raise ValueError(f"unknown controller {self.controller!r}")
        if self.numeric not in NUMERICS:
            raise ValueError(f"unknown numeric backend {self.numeric!r}")
        if self.preset not in PRESETS:
            raise ValueError(f"unknown preset {self.preset!r}")
        if self.adapt not in ADAPT_READINGS:
            raise ValueError(f"unknown reading of eq. (9) {self.adapt!r}")
        self.plant_error_pct = tuple(float(x) for x in self.plant_error_pct)
        if len(self.plant_error_pct) != 3 or not all(-90.0 <= x <= 900.0 for x in self.plant_error_pct):
            raise ValueError(f"plant_error_pct: three errors in -90..900 %, got {self.plant_error_pct!r}")
        if not is_arm(self.plant_p):
            raise ValueError(f"plant_error_pct {self.plant_error_pct!r}: p3^2 >= p1 p2, so D(q) is not positive "
                             "definite at q2 = 0: no arm has these parameters")
        for name in ("q_noise_rad", "qdot_noise_rad_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"{name}: a standard deviation >= 0, got {v!r}")
        if not 0 <= self.seed < 2**63:
            raise ValueError(f"seed: 0..2^63-1, got {self.seed!r}")

    @property
    def plant_p(self):
        """The simulated plant's (p1, p2, p3), kg m^2."""
        return tuple(p * (1.0 + e / 100.0) for p, e in zip(P_TRUE, self.plant_error_pct))

    @property
    def noisy(self):
        """Whether the measured samples get noise."""
        return self.q_noise_rad > 0.0 or self.qdot_noise_rad_s > 0.0

    @property
    def period_us(self):
        """The control period, microseconds (as the drive takes it)."""
        return int(round(1e6 / self.rate_hz))

    @property
    def h(self):
        """The control period, seconds."""
        return self.period_us * 1e-6

    @property
    def steps(self):
        """Control steps of the run."""
        return int(round(self.duration_s / self.h))

    def param_frames(self):
        """(param_id, index, value) to send after the preset, in order."""
        out = [(PARAM["period_us"], 0, float(self.period_us))]
        if self.controller != "smac":
            g = ADAPT_READINGS[self.adapt]
            out += [(PARAM["adapt_gain"], j, g) for j in range(3)]
        for name, index, value in self.params:
            out.append((PARAM[name], int(index), float(value)))
        return out

    def label(self):
        """A short name of the run (controller, disturbance, backend)."""
        return f"{self.controller}-d{self.disturbance}-{self.numeric}"

    def as_dict(self):
        """The scenario as JSON-ready values, with the derived period and adaptation gain."""
        d = asdict(self)
        d["period_us"] = self.period_us
        d["adapt_gain"] = ADAPT_READINGS[self.adapt]
        d["plant_error_pct"] = list(self.plant_error_pct)
        return d
