"""What the run loops share (the Python loop of haac.run.runner, the compiled one of
haac.run.fast, the CANopen loop of haac.hil.canopen_master): run.csv's columns for a plant of n
joints, the telemetry words, the blocks of sensor noise and the measurement of a step."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from haac.plant.base import Plant
from haac.proto import telemetry_table

CHUNK = 4096  # steps per block of sensor noise (and per call of the compiled loop)

# run.csv: the host's own columns per joint j = 1..n (grouped by quantity), then the telemetry's
# (firmware/proto/haac_telemetry.toml)
JOINT_QUANTITIES = ("q{j}_rad", "qd{j}_rad", "e{j}_rad", "qdot{j}_rad_s", "tau{j}_nm")
TELEMETRY_COLUMNS = [name for name, _fid, _word in telemetry_table.COLUMNS]


def host_columns(n: int) -> list[str]:
    """run.csv's host columns for `n` joints: t_s, then q, q_d, e, qdot, tau of each joint.

    Parameters
    ----------
    n : int
        The plant's joints.
    """
    return ["t_s"] + [name.format(j=j + 1) for name in JOINT_QUANTITIES for j in range(n)]


def columns(n: int) -> list[str]:
    """run.csv's columns for a plant of `n` joints: `host_columns`, then the telemetry's.

    Parameters
    ----------
    n : int
        The plant's joints.
    """
    return host_columns(n) + TELEMETRY_COLUMNS


def joints(width: int) -> int:
    """The joints of a run whose rows have `width` columns (the inverse of `columns`).

    Parameters
    ----------
    width : int
        Columns of run.csv (of the run's data array).
    """
    n, rest = divmod(width - 1 - len(TELEMETRY_COLUMNS), len(JOINT_QUANTITIES))
    if n < 1 or rest:
        raise ValueError(f"{width} columns are not a run's (1 + {len(JOINT_QUANTITIES)} n + "
                         f"{len(TELEMETRY_COLUMNS)})")
    return n


def telemetry_words() -> dict[int, tuple[tuple[int, int], ...]]:
    """{frame id: ((telemetry column, float32 word of the payload), ...)} of the table."""
    out: dict[int, list[tuple[int, int]]] = {}
    for c, (_name, fid, word) in enumerate(telemetry_table.COLUMNS):
        out.setdefault(fid, []).append((c, word))
    return {fid: tuple(v) for fid, v in out.items()}


class Measurement:
    """The plant's joint states each step, and what the sensors report: now, or with the
    scenario's one-period measurement delay those of the step before (the first step reports
    the initial state). The Python and the CANopen loops read it; run.fast has its twin.

    Parameters
    ----------
    plant : haac.plant.base.Plant
        The plant, read at every `read`.
    delay : bool
        One period of measurement delay (Scenario.delay).
    """

    __slots__ = ("_plant", "_delay", "_prev")

    def __init__(self, plant: Plant, delay: bool) -> None:
        self._plant = plant
        self._delay = bool(delay)
        self._prev = (*plant.q, *plant.qd)

    def read(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """``(now, measured)``: (q_1..q_n, qdot_1..qdot_n) of the plant now, and what the
        sensors report (`Plant.sense`, delayed)."""
        plant = self._plant
        now = (*plant.q, *plant.qd)
        q, qd = plant.sense()
        sensed = (*q, *qd)
        if not self._delay:
            return now, sensed
        m, self._prev = self._prev, sensed
        return now, m


class SensorNoise:
    """White Gaussian noise on the measured (q_1..q_n, qdot_1..qdot_n), in blocks of CHUNK
    steps from the scenario's seed, so that both loops add the same numbers.

    Parameters
    ----------
    sc : haac.run.scenario.Scenario
        Its q_noise_rad, qdot_noise_rad_s and seed.
    n : int
        The plant's joints.
    """

    def __init__(self, sc: Any, n: int) -> None:
        self.rng = np.random.default_rng(sc.seed)
        self.std = np.array([sc.q_noise_rad] * n + [sc.qdot_noise_rad_s] * n)

    def block(self, n: int) -> np.ndarray:
        """The next `n` rows of noise.

        Parameters
        ----------
        n : int
            Steps.
        """
        return self.rng.standard_normal((n, len(self.std))) * self.std


def merge_schedule(*schedules: Sequence[tuple[int, int, bytes]]) -> list[tuple[int, int, bytes]]:
    """Frames to send before the sensor frames of their step, in step order; frames of the
    same step keep the order of the arguments and within each."""
    return sorted((f for s in schedules for f in s), key=lambda f: f[0])
