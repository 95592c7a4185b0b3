"""The identification runs: the drive runs its excitation in lockstep against the simulated
plant over any link (in-process or CAN), and the host records, per control step, what the
drive measured (the sensor set as the wire carried it) and the torque it applied (its Torque
frame), with the plant's true state beside them for the figures.

One loop serves both plants: a `Source` gives the measured joint states, advances the plant
with the torque and may add frames of its own per step (the rig's accelerometer sample) and
take frames the drive sends besides its torque (the accelerometer batches).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from haac import link as linkmod
from haac.errors import HaacError
from haac.plant.arm2 import Arm2Plant, plant_p
from haac.progress import Progress
from haac.proto import frames
from haac.run.runner import Measurement, SensorNoise
from haac.run.scenario import Scenario


@dataclass
class Recording:
    """Per control step k (t = k h): what the drive measured and applied.

    Attributes
    ----------
    h : float
        The control period, s.
    q_rad, qdot_rad_s : numpy.ndarray, shape (N, n)
        The sensor set of step k as the drive received it.
    tau_nm : numpy.ndarray, shape (N, n)
        The torque of step k, as the drive's Torque frame carried it; applied over
        [t_k, t_k + h] (zero-order hold).
    q_true_rad, qdot_true_rad_s : numpy.ndarray, shape (N, n)
        The plant's state at t_k (simulation only).
    info : dict
        Wall time, steps, the link.
    """
    h: float
    q_rad: np.ndarray
    qdot_rad_s: np.ndarray
    tau_nm: np.ndarray
    q_true_rad: np.ndarray
    qdot_true_rad_s: np.ndarray
    info: dict = field(default_factory=dict)

    @property
    def t_s(self) -> np.ndarray:
        """Step times, s."""
        return np.arange(len(self.tau_nm)) * self.h


class ArmSource:
    """The 2-link arm as the drive's sensors see it: the world of scenario `sc` (plant errors,
    sensor noise, one period of delay), started at rest at q0.

    Parameters
    ----------
    sc : haac.run.scenario.Scenario
        The world (its disturbance, plant_error_pct, noise, delay, seed, substeps, model).
    q0 : sequence of float
        The initial position (the excitation's start), rad.
    """
    n = 2

    def __init__(self, sc: Scenario, q0) -> None:
        self.plant = Arm2Plant(disturbance=sc.disturbance, substeps=sc.substeps, p=plant_p(sc.plant_error_pct),
                               gravity="printed" if sc.model == "arm2-printed" else "corrected",
                               q0=(float(q0[0]), float(q0[1])), qd0=(0.0, 0.0))
        self._measure = Measurement(self.plant, sc.delay).read
        self._noise = SensorNoise(sc, self.n) if sc.noisy else None
        self._block: list = []
        self._now: tuple[float, ...] = (0.0,) * 4

    def read(self, k: int) -> tuple[tuple, tuple]:
        """(q, q') the sensors report at step k."""
        now, m = self._measure()
        self._now = now
        if self._noise is not None:
            if not self._block:
                self._block = self._noise.block(4096).tolist()[::-1]
            z = self._block.pop()
            m = (m[0] + z[0], m[1] + z[1], m[2] + z[2], m[3] + z[3])
        return (m[0], m[1]), (m[2], m[3])

    def truth(self) -> tuple[tuple, tuple]:
        """The plant's (q, q') at the last read."""
        q1, q2, v1, v2 = self._now
        return (q1, q2), (v1, v2)

    def step(self, tau, h: float) -> None:
        """Apply the drive's torque for h seconds.

        Parameters
        ----------
        tau : sequence of float
            The two joints' torques, N m.
        h : float
            The control period, s.
        """
        self.plant.step(tau, h)

    def extra_frames(self, k: int) -> list:
        """Frames to send with step k's sensors (none)."""
        return []

    def on_frame(self, fid: int, data: bytes) -> None:
        """A frame of the drive other than its torque (ignored).

        Parameters
        ----------
        fid : int
            Its identifier.
        data : bytes
            Its payload.
        """


def configure(link, controller: str, preset: str, params, traj) -> None:
    """Bring the drive from IDLE to RUN: controller and preset, then the parameters, then the
    trajectory fields, then Enable; each acknowledged (a refusal is a HaacError naming it).

    Parameters
    ----------
    link : Link
        The drive.
    controller : str
        The control law (a name of haac.proto.frames.CONTROLLERS).
    preset : str
        Its preset (a name of haac.proto.frames.PRESETS).
    params : iterable of (int, int, float)
        (ParamId, index, value) for ParamSet.
    traj : iterable of (int, int, float)
        (joint, field, value) for TrajSet.
    """
    linkmod.command(link, frames.CMD_SELECT_CONTROLLER, arg=frames.CONTROLLERS[controller],
                    value=frames.PRESETS[preset])
    for pid, index, value in params:
        linkmod.param_set(link, pid, index, value)
    for joint, fid, value in traj:
        linkmod.traj_set(link, joint, fid, value)
    linkmod.command(link, frames.CMD_ENABLE)


def lockstep(link, source, steps: int, h: float, progress: bool = True, label: str = "ident",
             step_timeout_s: float = 2.0) -> Recording:
    """Run `steps` control steps of the configured, enabled drive against `source` and disable it;
    returns the Recording. A fault of the drive, a control fault or a missing torque is a
    HaacError (the drive has then already stopped at zero torque).

    Parameters
    ----------
    link : Link
        The drive, configured and enabled (`configure`).
    source : ArmSource or haac.ident.frf.RigSource
        The plant as the drive's sensors see it.
    steps : int
        Control steps to run.
    h : float
        The control period, s.
    progress : bool
        Show a progress bar.
    label : str
        The progress bar's label.
    step_timeout_s : float
        How long each step waits for the drive's torque, s.
    """
    n = source.n
    qm = np.zeros((steps, n))
    vm = np.zeros((steps, n))
    tau = np.zeros((steps, n))
    qt = np.zeros((steps, n))
    vt = np.zeros((steps, n))
    enc = frames.encode_sensor
    wire = frames.sensor_wire_values
    dec_t = frames.decode_torque
    ids = frames.SENSOR_IDS
    bar = Progress(steps, label, enabled=progress)
    t0 = time.perf_counter()
    try:
        for k in range(steps):
            seq = k & 0xFF
            q, v = source.read(k)
            for fid, data in source.extra_frames(k):
                link.send(fid, data)
            for j in range(n):
                link.send(ids[j], enc(q[j], v[j], seq))
                qm[k, j], vm[k, j] = wire(q[j], v[j])
            tq, tv = source.truth()
            qt[k], vt[k] = tq, tv
            got = None
            until = time.perf_counter() + step_timeout_s
            while got is None:
                f = link.recv(max(0.0, until - time.perf_counter()))
                if f is None:
                    raise HaacError(f"step {k}: no torque from the drive within {step_timeout_s} s")
                fid, data = f
                if fid == frames.TORQUE_ID and len(data) == 8:
                    t1, t2, tseq, state, _s1, _s2, cfault = dec_t(data)
                    if state != frames.STATE_RUN or cfault:
                        raise HaacError(f"step {k}: the drive left RUN (state {state}, control fault {cfault})")
                    if tseq == seq:
                        got = (t1, t2)[:n]
                elif fid == frames.DRIVE_FAULT_ID:
                    raise HaacError(f"step {k}: the drive reported fault {data[0]} (detail in bus log)")
                elif fid == frames.ACK_ID and frames.decode_ack(data)[1] != 0:
                    raise HaacError(f"step {k}: the drive refused {linkmod.ack_text(*frames.decode_ack(data)[:3])}")
                else:
                    source.on_frame(fid, data)
            tau[k] = got
            source.step(got if n > 1 else got[0], h)
            link.advance()
            if (k & 255) == 0:
                bar.update(k)
    finally:
        bar.close()
    wall = time.perf_counter() - t0
    return Recording(h, qm, vm, tau, qt, vt, {"steps": steps, "wall_time_s": wall})


def load_recording(path: str) -> Recording:
    """A Recording from recording.csv (``haac ident dynamics`` writes it: t_s, q*_rad, qdot*_rad_s,
    tau*_nm); the plant's true state is unknown (NaN). UsageError naming what is wrong."""
    from haac.errors import UsageError

    try:
        with open(path) as f:
            header = f.readline().strip().split(",")
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except OSError as e:
        raise UsageError(f"--recording {path}: {e.strerror}") from None
    except ValueError as e:
        raise UsageError(f"--recording {path}: not a recording CSV ({e})") from None
    n = (len(header) - 1) // 3
    want = ["t_s"] + [f"q{j + 1}_rad" for j in range(n)] + [f"qdot{j + 1}_rad_s" for j in range(n)] + \
        [f"tau{j + 1}_nm" for j in range(n)]
    if n < 1 or header != want or data.shape[1] != len(want):
        raise UsageError(f"--recording {path}: expected the columns {','.join(want) if n else 't_s,q1_rad,...'}, "
                         f"got {','.join(header)}")
    if len(data) < 3 or not np.all(np.isfinite(data)):
        raise UsageError(f"--recording {path}: fewer than 3 rows or values that are not finite")
    dt = np.diff(data[:, 0])
    h = float(np.median(dt))
    if not h > 0 or np.abs(dt - h).max() > 1e-6 * max(1.0, h):
        raise UsageError(f"--recording {path}: t_s is not evenly spaced")
    nan = np.full((len(data), n), np.nan)
    return Recording(h, data[:, 1:1 + n], data[:, 1 + n:1 + 2 * n], data[:, 1 + 2 * n:], nan, nan.copy(),
                     {"steps": len(data), "link": "recording", "recording": str(path)})
