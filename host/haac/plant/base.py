"""What the run loops need of a simulated mechanism (`Plant`) and of what the drive tracks on it
(`Reference`), and how a firmware model gets its simulated twin (`PlantModel`).

The loops of haac.run take the number of joints, the state, the sensors, the reference and the
columns of run.csv from these, so a new mechanism is a plant class and a `PlantModel` row in
haac.plant.PLANTS (docs/plant-models.md). Two optional capabilities: `CompiledPlant` and
`CompiledReference` give the compiled loop (haac.run.fast) their numba-compilable kernels;
`Accelerometer` is a plant with the drive's accelerometer on it (AccelIn frames each step).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple, Protocol, runtime_checkable

if TYPE_CHECKING:
    import numpy as np

# (joint, TrajSet field, value): one TrajSet frame of the drive's trajectory
TrajField = tuple[int, int, float]
# (step, frame id, payload): a frame the loop sends before the sensor frames of that step
Scheduled = tuple[int, int, bytes]


@runtime_checkable
class Plant(Protocol):
    """A simulated mechanism, stepped once per control period with the drive's torques.

    Attributes
    ----------
    model : str
        The firmware model it pairs with (a name of haac.proto.frames.MODELS): the drive
        runs that model's regressor against this plant.
    n : int
        Joints: the sensor frames (SensorJ1, SensorJ2, ...) it sends and the torques it takes
        each step.
    t : float
        Simulated time, s.
    """

    model: str
    n: int
    t: float

    @property
    def q(self) -> Sequence[float]:
        """The joints' true positions now (rad), `n` of them: run.csv's q columns."""

    @property
    def qd(self) -> Sequence[float]:
        """The joints' true velocities now (rad/s): run.csv's qdot columns."""

    def sense(self) -> tuple[Sequence[float], Sequence[float]]:
        """(positions, velocities) as the joint sensors report them now, before the run's
        measurement delay and noise: the state itself for ideal sensors, an encoder's reading
        otherwise. Called once per step, before the sensor frames are sent."""

    def step(self, tau: Sequence[float], h: float) -> None:
        """Advance by `h` seconds with the joint torques `tau` (N m, `n` of them) held.

        Parameters
        ----------
        tau : sequence of float
            The drive's joint torques, N m, `n` of them.
        h : float
            The control period, s.
        """


def lacks(obj: object, protocol: type) -> list[str]:
    """The members of `protocol` (a Protocol class: its attributes, properties and methods, its
    protocol bases' too) that `obj` does not have, sorted: [] for an object that is one.

    Parameters
    ----------
    obj : object
        A plant, a reference, ...
    protocol : type
        Plant, Reference, ...
    """
    names: set[str] = set()
    for c in protocol.__mro__:
        if not getattr(c, "_is_protocol", False) or c is Protocol:
            continue
        names.update(k for k in getattr(c, "__annotations__", {}) if not k.startswith("_"))
        names.update(k for k, v in vars(c).items()
                     if not k.startswith("_") and (callable(v) or isinstance(v, property)))
    return sorted(k for k in names if not hasattr(obj, k))


class PlantKernel(NamedTuple):
    """A plant as the compiled loop runs it.

    Attributes
    ----------
    advance : callable
        ``advance(x, args, tau, h)``, marked ``@jitable``: one control period of `h` seconds
        with torques `tau` (float64[n]), updating `x` in place.
    args : tuple
        Its constant arguments (numbers, arrays: what numba types).
    x : numpy.ndarray
        The state, float64: ``[t, q_1..q_n, qdot_1..qdot_n, anything else]``; the sensors
        report ``x[1:1 + 2 n]`` (ideal sensors).
    """

    advance: Callable[..., None]
    args: tuple[Any, ...]
    x: np.ndarray


@runtime_checkable
class CompiledPlant(Plant, Protocol):
    """A plant the compiled loop can run: ideal sensors (`sense` is the state) and a kernel."""

    def kernel(self) -> PlantKernel:
        """The kernel and a copy of the state now."""

    def set_state(self, x: np.ndarray) -> None:
        """Take the state back from the kernel's `x` after a compiled run."""


@runtime_checkable
class Accelerometer(Protocol):
    """A plant carrying the drive's accelerometer: one AccelIn sample per step, sent before the
    sensor frames (the virtual sensor's data-ready)."""

    def accel_g(self) -> float:
        """The accelerometer's sample now, g (called after `sense`)."""


@runtime_checkable
class Reference(Protocol):
    """What the drive is told to track, and the host's own copy of it for run.csv's errors.

    Attributes
    ----------
    traj : sequence of (joint, field, value)
        The TrajSet frames that configure the drive's trajectory before the run.
    """

    traj: Sequence[TrajField]

    def at(self, k: int, h: float) -> tuple[float, ...]:
        """The desired joint positions (rad) at step `k` of period `h` s.

        Parameters
        ----------
        k : int
            The step (0 at the start of the run).
        h : float
            The control period, s.
        """

    def frames(self) -> Sequence[Scheduled]:
        """Frames that change the drive's trajectory during the run: (step, frame id, payload)."""


@runtime_checkable
class CompiledReference(Reference, Protocol):
    """A reference the compiled loop can evaluate."""

    def kernel(self) -> tuple[Callable[..., None], tuple[Any, ...]]:
        """``(fn, args)``: ``fn(args, k, h, out)``, marked ``@jitable``, writes `at(k, h)` into
        out (float64[n]) with the same arithmetic."""


class PlantSetup(Protocol):
    """What a `PlantModel` reads of a run (haac.run.scenario.Scenario is one)."""

    @property
    def model(self) -> str:
        """The model's name."""

    @property
    def disturbance(self) -> int:
        """The disturbance (a key of the model's `disturbances`)."""

    @property
    def substeps(self) -> int:
        """Integration substeps per control period."""

    @property
    def plant_error_pct(self) -> tuple[float, ...]:
        """Errors of the plant's parameters against the nominal ones, %."""

    @property
    def seed(self) -> int:
        """Seed of the sensor noise."""

    @property
    def h(self) -> float:
        """The control period, s."""


@dataclass(frozen=True)
class PlantModel:
    """A firmware model's simulated twin: one row of haac.plant.PLANTS.

    Attributes
    ----------
    name : str
        The firmware model's name (haac.proto.frames.MODELS).
    joints : int
        Its joints (the firmware's model_info: n).
    summary : str
        One line for ``--help``.
    disturbances : mapping of int to str
        The disturbances `make` simulates, with their descriptions.
    default_disturbance : int
        The one a run gets when it names none.
    make : callable
        ``make(setup) -> Plant``: the plant of a run.
    reference : callable
        ``reference(setup) -> Reference``: what the drive tracks unless the run says otherwise.
    p_true : callable
        ``p_true(setup) -> tuple``: the true values of the model's parameters P (the
        regressor's), for the metrics' P-hat errors.
    check : callable
        ``check(setup)``: raises ValueError for what the model cannot simulate.
    """

    name: str
    joints: int
    summary: str
    disturbances: Mapping[int, str]
    default_disturbance: int
    make: Callable[[PlantSetup], Plant]
    reference: Callable[[PlantSetup], Reference]
    p_true: Callable[[PlantSetup], tuple[float, ...]]
    check: Callable[[PlantSetup], None]
