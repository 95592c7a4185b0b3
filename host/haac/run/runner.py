"""The run loop: plant <-> frames <-> drive, one control period at a time.

Lockstep: every step the host sends the sensor set of step k (SensorJ1..n
with Seq = k mod 256) and waits for the Torque frame with that Seq before the
plant advances, so a run is deterministic and the same over any link.

The loop knows the mechanism only as a haac.plant.base.Plant (joints, state,
sensors, step) and what it tracks as a haac.plant.base.Reference; the scenario's
model names both (haac.plant.PLANTS), a caller may pass its own (the section IV
rig's segments, haac.sim.rig).

Two implementations of the loop give the same run to the bit
(tests/host/test_fast_sil.py): the Python loop below, the reference, which
serves every link, plant and reference, the realtime mode, ``on_step`` callbacks
(fault injection, HIL), scheduled frames and ``on_frame``; and the compiled loop
of haac.run.fast (numba), which serves the lockstep run over a plain ``SilLink``
of a plant and reference with compiled kernels when numba is installed and can
keep its cache, some 40 times faster (docs/performance.md). ``loop="auto"``
picks the compiled one where it applies.
"""

from __future__ import annotations

import importlib.util
import os
import time
from collections.abc import Callable, Mapping, Sequence
from operator import sub
from types import ModuleType
from typing import Any

import numpy as np

from haac import link as linkmod
from haac.errors import HaacError, UsageError
from haac.link.base import Link
from haac.plant import plant_model
from haac.plant.base import (Accelerometer, CompiledPlant, CompiledReference, Plant, Reference, Scheduled,
                             TrajField, lacks)
from haac.progress import Progress
from haac.proto import frames
from haac.proto.frames import CONTROLLERS, PRESETS
from haac.run import LOOPS
from haac.run.base import (CHUNK, TELEMETRY_COLUMNS, Measurement, SensorNoise, columns, merge_schedule,
                           telemetry_words)
from haac.run.scenario import Scenario

# Command.Cmd numbers: haac.proto.frames, checked against the DBC's value table
CMD_ENABLE, CMD_DISABLE = frames.CMD_ENABLE, frames.CMD_DISABLE
CMD_SELECT, CMD_STREAM_ON = frames.CMD_SELECT_CONTROLLER, frames.CMD_START_STREAM

# what brings the drive to RUN: (link, scenario, telemetry decimation, the reference's TrajSet fields)
ConfigureFn = Callable[[Link, Scenario, int, Sequence[TrajField]], None]


def make_plant(sc: Scenario) -> Plant:
    """The simulated plant of scenario `sc`: its model's (haac.plant.PLANTS) with the scenario's
    disturbance, substeps, plant errors and seed.

    Parameters
    ----------
    sc : haac.run.scenario.Scenario
        The run.
    """
    return plant_model(sc.model).make(sc)


def make_reference(sc: Scenario) -> Reference:
    """What the drive tracks in scenario `sc` unless the run says otherwise: its model's
    default reference (eq. (23) on the arm).

    Parameters
    ----------
    sc : haac.run.scenario.Scenario
        The run.
    """
    return plant_model(sc.model).reference(sc)


_compiled_ok: bool | None = None


def _writable(d: str) -> bool:
    """Whether d, or the nearest directory above it that exists, is writable."""
    d = os.path.abspath(d)
    while not os.path.isdir(d):
        parent = os.path.dirname(d)
        if parent == d:
            return False
        d = parent
    return os.access(d, os.W_OK)


def compiled_available() -> bool:
    """numba is installed and has a place for its cache (NUMBA_CACHE_DIR, or the __pycache__
    next to haac.run.fast). Without a cache every process would compile the loop again
    (seconds; minutes in the emulated HIL guest, whose tree is read-only): the Python loop,
    which gives the same run, is used instead. Checked without importing numba."""
    global _compiled_ok
    if _compiled_ok is None:
        cache = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(os.path.dirname(__file__), "__pycache__")
        _compiled_ok = importlib.util.find_spec("numba") is not None and _writable(cache)
    return _compiled_ok


def compiled_applies(link: Link, on_step: Callable[[int], None] | None = None, realtime: bool = False,
                     plant: Plant | None = None, reference: Reference | None = None,
                     schedule: Sequence[Scheduled] = (), on_frame: Callable[[int, bytes], None] | None = None) -> bool:
    """Whether the compiled loop can run this: a plain SilLink in lockstep, no callback, no
    scheduled frames, a plant and a reference with compiled kernels (haac.plant.base).

    Parameters
    ----------
    link, on_step, realtime, plant, reference, schedule, on_frame
        As `run`'s.
    """
    return (type(link) is linkmod.SilLink and on_step is None and not realtime and not schedule
            and on_frame is None and (plant is None or isinstance(plant, CompiledPlant))
            and (reference is None or isinstance(reference, CompiledReference)))


def configure(link: Link, sc: Scenario, telem_decimation: int = 1, traj: Sequence[TrajField] | None = None) -> None:
    """Bring the drive from IDLE to RUN with the scenario's settings. Every
    setting is sent explicitly (controller preset, parameters, the whole
    trajectory: `traj`, by default the model's reference's), so the run does not
    depend on what the drive held before.

    Parameters
    ----------
    link : haac.link.base.Link
        The drive, in IDLE.
    sc : haac.run.scenario.Scenario
        The run's settings.
    telem_decimation : int
        Telemetry every n-th step.
    traj : sequence of (joint, field id, value), optional
        The trajectory's fields (default: those of the model's reference).
    """
    linkmod.command(link, CMD_SELECT, arg=CONTROLLERS[sc.controller], value=PRESETS[sc.preset])
    for pid, index, value in sc.param_frames():
        linkmod.param_set(link, pid, index, value)
    for joint, field_id, value in (make_reference(sc).traj if traj is None else traj):
        linkmod.traj_set(link, joint, field_id, value)
    linkmod.command(link, CMD_STREAM_ON, value=telem_decimation)
    linkmod.command(link, CMD_ENABLE)


def configure_with_drive(link: Link, sc: Scenario, telem_decimation: int = 1, traj: Sequence[TrajField] | None = None,
                         timeout_s: float = 2.0) -> None:
    """`configure` through the public API (haac.drive.Drive over the link as a python-can bus):
    the same frames, by the DBC's names (``haac hil`` configures so; python-can and cantools load
    on the first call).

    Parameters
    ----------
    link, sc, telem_decimation, traj
        As `configure`'s.
    timeout_s : float
        How long each request waits for the drive's answer.
    """
    from haac.drive import Drive
    from haac.link.bus import LinkBus
    from haac.proto import load_db

    db = load_db()
    params: Mapping[int, object] = db.get_message_by_name("ParamSet").get_signal_by_name("ParamId").choices or {}
    fields: Mapping[int, object] = db.get_message_by_name("TrajSet").get_signal_by_name("Field").choices or {}
    bus = LinkBus(link)
    try:
        d = Drive(bus, timeout_s=timeout_s, db=db)
        d.select_controller(sc.controller, sc.preset)
        for pid, index, value in sc.param_frames():
            d.set(str(params[pid]), value, index)
        joints: list[dict[str, float]] = [{}, {}]
        for joint, field_id, value in (make_reference(sc).traj if traj is None else traj):
            joints[joint][str(fields[field_id])] = value
        d.load_trajectory(joints)
        d.start_telemetry(telem_decimation)
        d.enable()
    finally:
        bus.shutdown()


def _ack_of(fid: int, data: bytes) -> int | None:
    """The Ack.Cmd that answers frame (fid, data), or None for a frame the drive does not ack."""
    if fid == frames.COMMAND_ID:
        return data[0]
    return {frames.PARAM_SET_ID: frames.ACK_PARAM_SET, frames.TRAJ_SET_ID: frames.ACK_TRAJ_SET,
            frames.PARAM_GET_ID: frames.ACK_PARAM_GET}.get(fid)


def _sleep_until(t: float) -> None:
    """Sleep until perf_counter() >= t; the last 0.3 ms busy-waits."""
    while True:
        left = t - time.perf_counter()
        if left <= 0:
            return
        if left > 3e-4:
            time.sleep(left - 3e-4)


def run(sc: Scenario, link: Link, progress: bool = True, step_timeout_s: float = 2.0,
        on_step: Callable[[int], None] | None = None, realtime: bool = False, telem_decimation: int | None = None,
        maybe_timeout_s: float = 0.5, loop: str = "auto", configure_fn: ConfigureFn | None = None,
        plant: Plant | None = None, reference: Reference | None = None, schedule: Sequence[Scheduled] = (),
        on_frame: Callable[[int, bytes], None] | None = None,
        finish: Callable[[Link], None] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
    """Run scenario sc over link; returns (data array [steps x columns(plant.n)], info).

    loop: "python" (the reference), "compiled" (haac.run.fast; UsageError where it does not
    apply or numba is missing) or "auto" (compiled where it applies, else Python);
    info["loop"] says which ran. configure_fn: what brings the drive to RUN (default
    ``configure``; ``configure_with_drive`` for the public API), for either loop.

    plant, reference: the mechanism and what the drive tracks on it (default: the scenario's
    model's, `make_plant` and `make_reference`); the plant must be of the drive's model.
    schedule: (step, frame id, payload) sent before the sensor frames of that step, after the
    reference's own (its changes of the trajectory); the drive refusing one (its Ack) stops the
    run. on_frame(frame id, payload): each frame from the drive the loop does not read itself
    (AccelBatch, heartbeats, the Acks of frames on_step sent, ...). finish(link): after the last
    step, before the drive is disabled.

    Lockstep (default): each step waits for its torque (up to step_timeout_s).
    realtime: step k starts at t0 + k h on the wall clock; its torque must
    arrive before t0 + (k+1) h, else the step is a deadline miss and the
    previous torque is held (a late torque is discarded). info then carries
    the round-trip latencies (sensor sent -> torque received) and the start
    lateness of each step.

    Telemetry (s, P-hat, kappa2) comes every step in lockstep and every 8th
    step (100 Hz) in realtime, which keeps a real 1 Mbit/s bus under 50 %
    (docs/protocol.md); run.csv holds the last received values.

    Parameters
    ----------
    sc : haac.run.scenario.Scenario
        The run.
    link : haac.link.base.Link
        The drive, in IDLE.
    progress : bool
        Show a progress bar.
    step_timeout_s : float
        How long a lockstep step waits for its torque.
    on_step : callable, optional
        ``on_step(k)`` after each step k.
    realtime : bool
        Steps on the wall clock (above) instead of lockstep.
    telem_decimation : int, optional
        Telemetry every n-th step (default: 1 in lockstep, 8 in realtime).
    maybe_timeout_s : float
        How long a step waits for a torque the link cannot promise (the set may have been dropped).
    loop : str
        ``python``, ``compiled`` or ``auto`` (above).
    configure_fn : callable, optional
        What brings the drive to RUN (above).
    plant, reference : optional
        The mechanism and what the drive tracks on it (above).
    schedule : sequence of (step, frame id, payload)
        Frames sent at given steps (above).
    on_frame : callable, optional
        ``on_frame(frame id, payload)`` for the frames the loop does not read itself.
    finish : callable, optional
        ``finish(link)`` after the last step, before the drive is disabled.
    """
    if loop not in LOOPS:
        raise UsageError(f"loop: {loop!r} is not one of {', '.join(LOOPS)}")
    plant = make_plant(sc) if plant is None else plant
    reference = make_reference(sc) if reference is None else reference
    for obj, protocol in ((plant, Plant), (reference, Reference)):
        if gone := lacks(obj, protocol):
            raise UsageError(f"{type(obj).__name__} is not a haac.plant.base.{protocol.__name__}: it has no "
                             + ", ".join(gone))
    if plant.model != sc.model:
        raise UsageError(f"the plant is of model {plant.model}, the drive runs {sc.model}")
    if not 1 <= plant.n <= len(frames.SENSOR_IDS):
        raise UsageError(f"a plant of {plant.n} joints: the protocol carries 1..{len(frames.SENSOR_IDS)}")
    scheduled = merge_schedule(reference.frames(), schedule)
    fast = None
    if loop != "python" and compiled_applies(link, on_step, realtime, plant, reference, scheduled, on_frame):
        fast = _compiled_loop(loop)
    elif loop == "compiled":
        raise UsageError("loop compiled: only for a lockstep run over SilLink without on_step, schedule or "
                         "on_frame, of a plant and a reference with compiled kernels")
    if telem_decimation is None:
        telem_decimation = 8 if realtime else 1
    noise = SensorNoise(sc, plant.n) if sc.noisy else None
    (configure_fn or configure)(link, sc, telem_decimation, reference.traj)
    if fast is not None:
        assert isinstance(plant, CompiledPlant) and isinstance(reference, CompiledReference)
        steps = fast.load(plant, reference)  # before the progress bar: its delay is for the run, not the compiler
        bar = Progress(sc.steps, f"{sc.label()}", enabled=progress)
        out, info = fast.run_loop(steps, sc, link, plant, reference, noise, bar, step_timeout_s)
        if finish is not None:
            finish(link)
        linkmod.command(link, CMD_DISABLE)
        bar.update(sc.steps)
        bar.close()
        return out, info
    return _python_loop(sc, link, plant, reference, noise, progress, step_timeout_s, on_step, realtime,
                        maybe_timeout_s, scheduled, on_frame, finish)


def _compiled_loop(loop: str) -> ModuleType | None:
    """haac.run.fast, or None where numba is missing or has no cache and `loop` is "auto"."""
    if not compiled_available():
        if loop == "compiled":
            raise UsageError("loop compiled: numba is not installed or has no writable cache directory "
                             "(NUMBA_CACHE_DIR)")
        return None
    try:
        from haac.run import fast
    except ImportError as e:
        if not (e.name or "").startswith(("numba", "llvmlite")):
            raise
        if loop == "compiled":
            raise UsageError("loop compiled: numba is not installed") from None
        return None
    return fast


def _python_loop(sc: Scenario, link: Link, plant: Plant, reference: Reference, noise: SensorNoise | None,
                 progress: bool, step_timeout_s: float, on_step: Callable[[int], None] | None, realtime: bool,
                 maybe_timeout_s: float, scheduled: Sequence[Scheduled], on_frame: Callable[[int, bytes], None] | None,
                 finish: Callable[[Link], None] | None) -> tuple[np.ndarray, dict[str, Any]]:
    h = sc.h
    n = sc.steps
    nj = plant.n
    joints = range(nj)
    rows: list[tuple[float, ...]] = []
    record = rows.append
    enc = frames.encode_sensor
    dec_t = frames.decode_torque
    dec_p = frames.decode_pair
    bar = Progress(n, f"{sc.label()}", enabled=progress)
    measure = Measurement(plant, sc.delay).read
    at = reference.at
    accel = plant.accel_g if isinstance(plant, Accelerometer) else None
    tele = [0.0] * len(TELEMETRY_COLUMNS)
    tel_words = telemetry_words()
    sensor_ids = frames.SENSOR_IDS[:nj]
    sched = list(scheduled)
    next_sched = sched[0][0] if sched else n
    si = 0
    acks: dict[int, int] = {}  # Ack.Cmd of the scheduled frames not answered yet: how many
    t0 = time.perf_counter()
    recv = link.recv
    send = link.send
    run_state = frames.STATE_RUN
    tau_held: tuple[float, ...] = (0.0,) * nj
    latency = np.full(n, np.nan) if realtime else None
    lateness = np.zeros(n) if realtime else None
    misses = 0
    late_torques = 0
    foreign = 0
    nz: list[list[float]] = []
    t_start = deadline = maybe_until = 0.0
    for k in range(n):
        seq = k & 0xFF
        if realtime:
            assert lateness is not None
            target = t0 + 0.01 + k * h
            _sleep_until(target)
            t_start = time.perf_counter()
            lateness[k] = t_start - target
            deadline = target + h
        while next_sched == k:
            _, fid, data = sched[si]
            send(fid, data)
            ack = _ack_of(fid, data)
            if ack is not None:
                acks[ack] = acks.get(ack, 0) + 1
            si += 1
            next_sched = sched[si][0] if si < len(sched) else n
        now, m = measure()
        if noise is not None:
            if k % CHUNK == 0:
                nz = noise.block(min(CHUNK, n - k)).tolist()
            z = nz[k % CHUNK]
            m = tuple(m[j] + z[j] for j in range(2 * nj))
        if accel is not None:
            send(frames.ACCEL_IN_ID, frames.encode_accel_in(k, accel()))
        for j in joints:
            send(sensor_ids[j], enc(m[j], m[nj + j], seq))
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
                tau = (t1, t2) if nj == 2 else (t1,)
                if realtime:
                    assert latency is not None
                    latency[k] = time.perf_counter() - t_start
            elif fid in tel_words:
                w = dec_p(data)
                for c, i in tel_words[fid]:
                    tele[c] = w[i]
            elif fid == frames.DRIVE_FAULT_ID:
                raise HaacError(f"step {k}: the drive reported fault {data[0]} (detail in bus log)")
            elif fid == frames.ACK_ID and acks.get(data[0]):  # the answer to a scheduled frame
                acks[data[0]] -= 1
                if data[1] != 0:
                    raise HaacError(f"step {k}: the drive refused {linkmod.ack_text(*frames.decode_ack(data)[:3])}")
            elif on_frame is not None:
                on_frame(fid, data)
        t = k * h
        d = at(k, h)
        q = now[:nj]
        record((t, *q, *d, *map(sub, q, d), *now[nj:], *tau, *tele))
        if on_step is not None:
            on_step(k)
        tau_held = tau
        plant.step(tau, h)
        link.advance()
        if (k & 63) == 0:
            bar.update(k)
    wall = time.perf_counter() - t0
    if finish is not None:
        finish(link)
    # Disable before anything else: in realtime sync the drive's timer counts
    # the periods without a sensor set from here, and its watchdog trips
    # after comm_timeout of them (12.5 ms by default at 800 Hz)
    linkmod.command(link, CMD_DISABLE)
    bar.update(n)
    bar.close()
    out = np.array(rows, dtype=np.float64).reshape(n, len(columns(nj)))
    info: dict[str, Any] = {"wall_time_s": wall, "steps": n, "late_torques": late_torques, "foreign_frames": foreign,
                            "loop": "python"}
    if realtime:
        info.update(latency_s=latency, lateness_s=lateness, deadline_misses=misses)
    return out, info
