"""The run loop: plant <-> frames <-> drive, one control period at a time.

Lockstep: every step the host sends the sensor set of step k (SensorJ1/J2
with Seq = k mod 256) and waits for the Torque frame with that Seq before the
plant advances, so a run is deterministic and the same over any link.

Two implementations of the loop give the same run to the bit
(tests/host/test_fast_sil.py): the Python loop below, the reference, which
serves every link, the realtime mode and ``on_step`` callbacks (fault
injection, HIL); and the compiled loop of haac.run.fast (numba), which serves
the lockstep run over a plain ``SilLink`` when numba is installed and can
keep its cache, some 40 times faster (docs/performance.md). ``loop="auto"``
picks the compiled one where it applies.
"""

import importlib.util
import math
import os
import time

import numpy as np

from haac.proto import frames
from haac.errors import HaacError, UsageError
from haac.jitable import jitable
from haac.plant.arm2 import Arm2Plant
from haac.progress import Progress
from haac.run import LOOPS
from haac import link as linkmod
from haac.proto import telemetry_table
from haac.proto.frames import CONTROLLERS, PRESETS

# Command.Cmd numbers: haac.proto.frames, checked against the DBC's value table
CMD_ENABLE, CMD_DISABLE = frames.CMD_ENABLE, frames.CMD_DISABLE
CMD_SELECT, CMD_STREAM_ON = frames.CMD_SELECT_CONTROLLER, frames.CMD_START_STREAM
TWO_PI = 2.0 * math.pi

# run.csv: the host's own columns, then the telemetry's (firmware/proto/haac_telemetry.toml)
HOST_COLUMNS = ["t_s", "q1_rad", "q2_rad", "qd1_rad", "qd2_rad", "e1_rad", "e2_rad", "qdot1_rad_s",
                "qdot2_rad_s", "tau1_nm", "tau2_nm"]
TELEMETRY_COLUMNS = [name for name, _fid, _word in telemetry_table.COLUMNS]
COLUMNS = HOST_COLUMNS + TELEMETRY_COLUMNS


def telemetry_words():
    """{frame id: ((telemetry column, float32 word of the payload), ...)} of the table."""
    out = {}
    for c, (_name, fid, word) in enumerate(telemetry_table.COLUMNS):
        out.setdefault(fid, []).append((c, word))
    return {fid: tuple(v) for fid, v in out.items()}


CHUNK = 4096  # steps per block of sensor noise (and per call of the compiled loop)


@jitable
def desired(t):
    """Eq. (23): the reference the drive tracks, for the errors in run.csv."""
    return math.sin(TWO_PI * t), math.cos(TWO_PI * t)


class Measurement:
    """The plant's joint states as the sensors report them each step: now, or with the
    scenario's one-period measurement delay those of the step before (the first step reports
    the initial state). Both HIL protocols and the Python loop read it; run.fast has its twin.

    Parameters
    ----------
    plant : haac.plant.arm2.Arm2Plant
        The plant, read at every `read`.
    delay : bool
        One period of measurement delay (Scenario.delay).
    """

    __slots__ = ("_plant", "_delay", "_prev")

    def __init__(self, plant, delay):
        self._plant = plant
        self._delay = bool(delay)
        self._prev = (plant.q[0], plant.q[1], plant.qd[0], plant.qd[1])

    def read(self):
        """``(now, measured)``: (q1, q2, qdot1, qdot2) of the plant now, and what is reported."""
        q1, q2 = self._plant.q
        v1, v2 = self._plant.qd
        now = (q1, q2, v1, v2)
        if not self._delay:
            return now, now
        m, self._prev = self._prev, now
        return now, m


class SensorNoise:
    """White Gaussian noise on the measured (q1, q2, qdot1, qdot2), in blocks of CHUNK steps
    from the scenario's seed, so that both loops add the same numbers."""

    def __init__(self, sc):
        self.rng = np.random.default_rng(sc.seed)
        self.std = np.array([sc.q_noise_rad, sc.q_noise_rad, sc.qdot_noise_rad_s, sc.qdot_noise_rad_s])

    def block(self, n):
        """The next `n` rows of (q1, q2, qdot1, qdot2) noise.

        Parameters
        ----------
        n : int
            Steps.
        """
        return self.rng.standard_normal((n, 4)) * self.std


def make_plant(sc):
    """The simulated arm of scenario `sc` (disturbance, substeps, plant parameters, gravity).

    Parameters
    ----------
    sc : haac.run.scenario.Scenario
        The run.
    """
    return Arm2Plant(disturbance=sc.disturbance, substeps=sc.substeps, p=sc.plant_p,
                     gravity="printed" if sc.model == "arm2-printed" else "corrected")


_compiled_ok = None


def _writable(d):
    """Whether d, or the nearest directory above it that exists, is writable."""
    d = os.path.abspath(d)
    while not os.path.isdir(d):
        parent = os.path.dirname(d)
        if parent == d:
            return False
        d = parent
    return os.access(d, os.W_OK)


def compiled_available():
    """numba is installed and has a place for its cache (NUMBA_CACHE_DIR, or the __pycache__
    next to haac.run.fast). Without a cache every process would compile the loop again
    (seconds; minutes in the emulated HIL guest, whose tree is read-only): the Python loop,
    which gives the same run, is used instead. Checked without importing numba."""
    global _compiled_ok
    if _compiled_ok is None:
        cache = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(os.path.dirname(__file__), "__pycache__")
        _compiled_ok = importlib.util.find_spec("numba") is not None and _writable(cache)
    return _compiled_ok


def compiled_applies(link, on_step=None, realtime=False):
    """Whether the compiled loop can run this: a plain SilLink in lockstep, no callback."""
    return type(link) is linkmod.SilLink and on_step is None and not realtime


# eq. (23) as TrajSet fields (joint, field, value): amp, freq, phase, offset, rate
PAPER_TRAJ = [(j, field_id, value) for j, phase in ((0, 0.0), (1, math.pi / 2))
              for field_id, value in ((frames.TRAJ_AMP, 1.0), (frames.TRAJ_FREQ, 1.0), (frames.TRAJ_PHASE, phase),
                                      (frames.TRAJ_OFFSET, 0.0), (frames.TRAJ_RATE, 0.0))]


def configure(link, sc, telem_decimation=1, traj=PAPER_TRAJ):
    """Bring the drive from IDLE to RUN with the scenario's settings. Every
    setting is sent explicitly (controller preset, parameters, the whole
    trajectory), so the run does not depend on what the drive held before."""
    linkmod.command(link, CMD_SELECT, arg=CONTROLLERS[sc.controller], value=PRESETS[sc.preset])
    for pid, index, value in sc.param_frames():
        linkmod.param_set(link, pid, index, value)
    for joint, field_id, value in traj:
        linkmod.traj_set(link, joint, field_id, value)
    linkmod.command(link, CMD_STREAM_ON, value=telem_decimation)
    linkmod.command(link, CMD_ENABLE)


def configure_with_drive(link, sc, telem_decimation=1, traj=PAPER_TRAJ, timeout_s=2.0):
    """`configure` through the public API (haac.drive.Drive over the link as a python-can bus):
    the same frames, by the DBC's names (``haac hil`` configures so; python-can and cantools load
    on the first call)."""
    from haac.drive import Drive
    from haac.link.bus import LinkBus
    from haac.proto import load_db

    db = load_db()
    params = db.get_message_by_name("ParamSet").get_signal_by_name("ParamId").choices or {}
    fields = db.get_message_by_name("TrajSet").get_signal_by_name("Field").choices or {}
    bus = LinkBus(link)
    try:
        d = Drive(bus, timeout_s=timeout_s, db=db)
        d.select_controller(sc.controller, sc.preset)
        for pid, index, value in sc.param_frames():
            d.set(str(params[pid]), value, index)
        joints = [{}, {}]
        for joint, field_id, value in traj:
            joints[joint][str(fields[field_id])] = value
        d.load_trajectory(joints)
        d.start_telemetry(telem_decimation)
        d.enable()
    finally:
        bus.shutdown()


def _sleep_until(t):
    """Sleep until perf_counter() >= t; the last 0.3 ms busy-waits."""
    while True:
        left = t - time.perf_counter()
        if left <= 0:
            return
        if left > 3e-4:
            time.sleep(left - 3e-4)


def run(sc, link, progress=True, step_timeout_s=2.0, on_step=None, realtime=False, telem_decimation=None,
        maybe_timeout_s=0.5, loop="auto", configure_fn=None):
    """Run scenario sc over link; returns (data array [steps x COLUMNS], info).

    loop: "python" (the reference), "compiled" (haac.run.fast; UsageError where it does not
    apply or numba is missing) or "auto" (compiled where it applies, else Python);
    info["loop"] says which ran. configure_fn: what brings the drive to RUN (default
    ``configure``; ``configure_with_drive`` for the public API), for either loop.

    Lockstep (default): each step waits for its torque (up to step_timeout_s).
    realtime: step k starts at t0 + k h on the wall clock; its torque must
    arrive before t0 + (k+1) h, else the step is a deadline miss and the
    previous torque is held (a late torque is discarded). info then carries
    the round-trip latencies (sensor sent -> torque received) and the start
    lateness of each step.

    Telemetry (s, P-hat, kappa2) comes every step in lockstep and every 8th
    step (100 Hz) in realtime, which keeps a real 1 Mbit/s bus under 50 %
    (docs/protocol.md); run.csv holds the last received values.
    """
    if loop not in LOOPS:
        raise UsageError(f"loop: {loop!r} is not one of {', '.join(LOOPS)}")
    fast = None
    if loop != "python" and compiled_applies(link, on_step, realtime):
        if not compiled_available():
            if loop == "compiled":
                raise UsageError("loop compiled: numba is not installed or has no writable cache directory "
                                 "(NUMBA_CACHE_DIR)")
        else:
            try:
                from haac.run import fast
            except ImportError as e:
                if not (e.name or "").startswith(("numba", "llvmlite")):
                    raise
                if loop == "compiled":
                    raise UsageError("loop compiled: numba is not installed") from None
    elif loop == "compiled":
        raise UsageError("loop compiled: only for a lockstep run over SilLink without on_step")
    if telem_decimation is None:
        telem_decimation = 8 if realtime else 1
    plant = make_plant(sc)
    noise = SensorNoise(sc) if sc.noisy else None
    (configure_fn or configure)(link, sc, telem_decimation)
    if fast is not None:
        fast.load()  # before the progress bar: its delay is for the run, not for the compiler
        bar = Progress(sc.steps, f"{sc.label()}", enabled=progress)
        out, info = fast.run_loop(sc, link, plant, noise, bar, step_timeout_s)
        linkmod.command(link, CMD_DISABLE)
        bar.update(sc.steps)
        bar.close()
        return out, info
    return _python_loop(sc, link, plant, noise, progress, step_timeout_s, on_step, realtime, maybe_timeout_s)


def _python_loop(sc, link, plant, noise, progress, step_timeout_s, on_step, realtime, maybe_timeout_s):
    h = sc.h
    n = sc.steps
    rows = []
    record = rows.append
    enc = frames.encode_sensor
    dec_t = frames.decode_torque
    dec_p = frames.decode_pair
    bar = Progress(n, f"{sc.label()}", enabled=progress)
    measure = Measurement(plant, sc.delay).read
    tele = [0.0] * len(TELEMETRY_COLUMNS)
    tel_words = telemetry_words()
    t0 = time.perf_counter()
    recv = link.recv
    send = link.send
    id1, id2 = frames.SENSOR_IDS
    run_state = frames.STATE_RUN
    tau_held = (0.0, 0.0)
    latency = np.full(n, np.nan) if realtime else None
    lateness = np.zeros(n) if realtime else None
    misses = 0
    late_torques = 0
    foreign = 0
    for k in range(n):
        seq = k & 0xFF
        if realtime:
            target = t0 + 0.01 + k * h
            _sleep_until(target)
            t_start = time.perf_counter()
            lateness[k] = t_start - target
            deadline = target + h
        (q1, q2, v1, v2), m = measure()
        if noise is not None:
            if k % CHUNK == 0:
                nz = noise.block(min(CHUNK, n - k)).tolist()
            z = nz[k % CHUNK]
            m = (m[0] + z[0], m[1] + z[1], m[2] + z[2], m[3] + z[3])
        send(id1, enc(m[0], m[2], seq))
        send(id2, enc(m[1], m[3], seq))
        expect = link.torque_expected()
        tau = None if expect else tau_held
        if expect is None:  # the set may have been dropped by the drive: wait briefly
            tau = None
            maybe_until = time.perf_counter() + maybe_timeout_s
        step_until = time.perf_counter() + step_timeout_s  # for the step, not per frame: heartbeats keep coming
        while tau is None:
            if expect is None:
                left = maybe_until - time.perf_counter()
                f = recv(left) if left > 0 else None
                if f is None:
                    tau = tau_held
                    break
            elif realtime:
                # past the deadline, still read what is queued: a late host
                # must notice a fault frame or a torque that did arrive
                f = recv(max(0.0, deadline - time.perf_counter()))
                if f is None:
                    misses += 1
                    tau = tau_held
                    break
            else:
                f = recv(max(0.0, step_until - time.perf_counter()))
                if f is None:
                    raise HaacError(f"step {k}: no torque from the drive within {step_timeout_s} s")
            fid, data = f
            if len(data) != 8:
                foreign += 1  # not the drive's frame (the drive's have DLC 8): someone else on the bus
                continue
            if fid == frames.TORQUE_ID:
                t1, t2, tseq, state, _s1, _s2, cfault = dec_t(data)
                if state != run_state or cfault:
                    raise HaacError(f"step {k}: drive left RUN (state {state}, control fault {cfault})")
                if tseq != seq:
                    if ((seq - tseq) & 0xFF) < 128:  # an older step's torque, arriving late
                        late_torques += 1
                        continue
                    raise HaacError(f"step {k}: torque for sequence {tseq}, expected {seq}")
                tau = (t1, t2)
                if realtime:
                    latency[k] = time.perf_counter() - t_start
            elif fid in tel_words:
                w = dec_p(data)
                for c, j in tel_words[fid]:
                    tele[c] = w[j]
            elif fid == frames.DRIVE_FAULT_ID:
                raise HaacError(f"step {k}: the drive reported fault {data[0]} (detail in bus log)")
        t = k * h
        d1, d2 = desired(t)
        record((t, q1, q2, d1, d2, q1 - d1, q2 - d2, v1, v2, tau[0], tau[1], *tele))
        if on_step is not None:
            on_step(k)
        tau_held = tau
        plant.step(tau, h)
        link.advance()
        if (k & 63) == 0:
            bar.update(k)
    wall = time.perf_counter() - t0
    # Disable before anything else: in realtime sync the drive's timer counts
    # the periods without a sensor set from here, and its watchdog trips
    # after comm_timeout of them (12.5 ms by default at 800 Hz)
    linkmod.command(link, CMD_DISABLE)
    bar.update(n)
    bar.close()
    out = np.array(rows, dtype=float).reshape(n, len(COLUMNS))
    info = {"wall_time_s": wall, "steps": n, "late_torques": late_torques, "foreign_frames": foreign,
            "loop": "python"}
    if realtime:
        info.update(latency_s=latency, lateness_s=lateness, deadline_misses=misses)
    return out, info
