"""Section IV runs: the joint test rig at constant motor-speed segments.

The plant sends the encoder state (SensorJ1) and one accelerometer sample
(AccelIn, the virtual sensor's data-ready) per control period; the drive's
sampler returns the samples in AccelBatch frames, which become the recording:
t_s, accel_g, speed_rpm (the input of `haac vib report`). Each segment starts
with a TrajSet of the ramp rate (the reference stays continuous) and a
SegmentInfo frame, so a candump log of the bus is a recording too.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from haac import link as linkmod
from haac.errors import HaacError
from haac.link.base import Link
from haac.plant.base import TrajField
from haac.plant.rig import Ramp, RigPlant, joint_rate
from haac.proto import frames
from haac.proto.frames import CONTROLLERS
from haac.run import runner
from haac.run.base import columns
from haac.run.scenario import Scenario

__all__ = ["joint_rate", "parse_speeds", "run_rig", "write_recording"]


def parse_speeds(text: str) -> list[float]:
    """'300:1600:100' (inclusive) or '300,600,900' -> list of rpm."""
    max_speeds = 1000
    try:
        if ":" in text:
            a, b, s = (float(x) for x in text.split(":"))
            if not all(math.isfinite(x) for x in (a, b, s)) or s <= 0 or b < a:
                raise ValueError
            n = math.floor((b - a) / s + 1e-9) + 1
            if n > max_speeds:
                raise OverflowError(n)
            out = [a + i * s for i in range(int(n))]
        else:
            out = [float(x) for x in text.split(",")]
    except OverflowError as e:
        raise ValueError(f"speeds: {e.args[0]} speeds, at most {max_speeds}") from None
    except ValueError:
        raise ValueError(f"speeds: expected START:STOP:STEP or a comma list, got {text!r}") from None
    if len(out) > max_speeds:
        raise ValueError(f"speeds: {len(out)} speeds, at most {max_speeds}")
    if not out or any(not 1.0 <= x <= 6000.0 for x in out):
        raise ValueError("speeds: each speed must be within 1..6000 rpm")
    return out


class _Collector:
    """AccelBatch payloads -> (index, accel_g), decoded at the end with the vib readers' decoder
    (haac.vib.readers.BatchDecoder, the DBC's layout); the 16-bit Seq unwrapped."""

    def __init__(self) -> None:
        self.payloads: list[bytes] = []

    def add(self, data: bytes) -> None:
        self.payloads.append(bytes(data))

    def samples(self) -> tuple[np.ndarray, np.ndarray]:
        """(index int64[n], accel_g[n]) of the samples received, in order of arrival."""
        from haac.proto import load_db
        from haac.vib.readers import BatchDecoder

        if not self.payloads:
            return np.zeros(0, dtype=np.int64), np.zeros(0)
        dec = BatchDecoder(load_db())
        seq, raw = dec.decode_bytes(b"".join(self.payloads), raw=True)
        wraps = np.concatenate([[0], np.cumsum(np.diff(seq) < -dec.seq_modulo // 2)])
        first = seq + wraps * dec.seq_modulo
        index = (first[:, None] + np.arange(raw.shape[1])).ravel()
        raw = raw.ravel()
        keep = raw != frames.ACCEL_NO_SAMPLE
        return index[keep].astype(np.int64), raw[keep] * dec.fields["S0"][3]


def run_rig(controller: str, speeds: Sequence[float], dwell_s: float, link: Link, numeric: str = "float",
            rate_hz: float = 800.0, substeps: int = 4, seed: int = 1, progress: bool = True,
            plant: RigPlant | None = None,
            ctrl_params: Sequence[tuple[str, int, float]] = ()) -> tuple[np.ndarray, dict[str, Any]]:
    """Run the segments; returns (recording array [t_s, accel_g, speed_rpm, segment], info).

    The run loop of haac.run.runner with the rig's plant, a `Ramp` reference of one segment
    per speed, a SegmentInfo frame at each segment's start and the AccelBatch frames
    collected; after the last step the sampler is stopped and its open batch read.

    Parameters
    ----------
    controller : str
        The control law, a name of haac.proto.frames.CONTROLLERS.
    speeds : sequence of float
        The motor speed of each segment, rpm.
    dwell_s : float
        Length of each segment, s (rounded to whole control periods).
    link : Link
        The drive (SIL, a CAN bus, ...).
    numeric : str
        The drive's numeric backend, "float" or "fixed".
    rate_hz : float
        The control rate, Hz.
    substeps : int
        RK4 steps of the default plant per control period.
    seed : int
        Seed of the default plant's sensor noise.
    progress : bool
        Show a progress bar.
    plant : RigPlant or None
        The plant; None for a RigPlant with the shipped parameters. Its period must be the
        drive's.
    ctrl_params : sequence of (str, int, float)
        (name, index, value) controller parameters sent after the preset.

    Returns
    -------
    tuple of (numpy.ndarray, dict)
        The recording, one row per accelerometer sample received: t_s, accel_g, speed_rpm,
        segment; and the run's info (samples received and lost, tracking error and peak
        torque per segment, the plant's parameters, ...).
    """
    if controller not in CONTROLLERS:
        raise HaacError(f"unknown controller {controller}")
    h = Scenario(rate_hz=rate_hz).h
    per_seg = int(round(dwell_s / h))
    sc = Scenario(controller=controller, model="rig1", numeric=numeric, rate_hz=rate_hz, substeps=substeps,
                  duration_s=per_seg * len(speeds) * h, params=list(ctrl_params))
    plant = plant or RigPlant(substeps=substeps, seed=seed, period_s=h)
    if abs(plant.period_s - h) > 1e-12:
        raise HaacError(f"rig: the plant's period {plant.period_s} s differs from the drive's {h} s")
    ratio = plant.p.ratio
    starts = [s * per_seg for s in range(len(speeds))]
    reference = Ramp([joint_rate(rpm, ratio) for rpm in speeds], starts)
    segment_info = [(k, frames.SEGMENT_INFO_ID, frames.encode_segment_info(rpm, s, CONTROLLERS[controller]))
                    for s, (k, rpm) in enumerate(zip(starts, speeds))]
    col = _Collector()

    def on_frame(fid: int, data: bytes) -> None:
        if fid == frames.ACCEL_BATCH_ID:
            col.add(data)

    def configure(link: Link, sc: Scenario, telem_decimation: int, traj: Sequence[TrajField]) -> None:
        linkmod.command(link, frames.CMD_START_ACCEL)
        runner.configure(link, sc, telem_decimation, traj)

    data, run_info = runner.run(sc, link, progress=progress, telem_decimation=8, configure_fn=configure, plant=plant,
                                reference=reference, schedule=segment_info, on_frame=on_frame, finish=_stop_sampler(col))
    k = len(data)
    idx, acc = col.samples()
    expected = np.arange(k)
    lost = int(k - len(np.unique(idx)))
    dup = int(len(idx) - len(np.unique(idx)))
    if len(idx) and (idx.min() < 0 or idx.max() >= k):
        raise HaacError("rig: accelerometer sample indices outside the run")
    order = np.argsort(idx, kind="stable")
    idx, acc = idx[order], acc[order]
    keep = np.ones(len(idx), dtype=bool)
    keep[1:] = idx[1:] != idx[:-1]
    idx, acc = idx[keep], acc[keep]
    seg_of_step = np.repeat(np.arange(len(speeds), dtype=np.int32), per_seg)
    speeds_arr = np.asarray(speeds)
    rec = np.column_stack([idx * h, acc, speeds_arr[seg_of_step[idx]], seg_of_step[idx]])
    c = {name: i for i, name in enumerate(columns(1))}
    e = data[:, c["e1_rad"]].reshape(len(speeds), per_seg)
    tau = data[:, c["tau1_nm"]].reshape(len(speeds), per_seg)
    info = {
        "controller": controller, "numeric": numeric, "rate_hz": rate_hz, "dwell_s": dwell_s,
        "speeds_rpm": list(speeds), "steps": k, "samples_expected": int(len(expected)),
        "samples_received": int(len(idx)), "samples_lost": lost, "samples_duplicated": dup,
        "wall_time_s": run_info["wall_time_s"], "loop": run_info["loop"], "plant": plant.p.as_dict(),
        "rms_tracking_error_rad": [float(x) for x in np.sqrt(np.mean(e * e, axis=1))],
        "peak_torque_nm": [float(x) for x in np.max(np.abs(tau), axis=1)],
    }
    return rec, info


def _stop_sampler(col: _Collector) -> Any:
    """After the last step: stop sampling; the drive flushes its open batch, then acks."""
    def finish(link: Link) -> None:
        import time

        link.send(frames.COMMAND_ID, frames.encode_command(frames.CMD_STOP_ACCEL))
        end = time.monotonic() + 5.0
        while time.monotonic() < end:
            f = link.recv(0.5)
            if f is None:
                continue
            if f[0] == frames.ACCEL_BATCH_ID:
                col.add(f[1])
            elif f[0] == frames.ACK_ID and frames.decode_ack(f[1])[0] == frames.CMD_STOP_ACCEL:
                break
    return finish


def write_recording(path: Any, rec: np.ndarray) -> None:
    """The recording as CSV (t_s, accel_g, speed_rpm, segment), the input of `haac vib report`.

    Parameters
    ----------
    path : str or Path or file
        Where to write (anything numpy.savetxt takes).
    rec : numpy.ndarray
        The recording of `run_rig`, columns t_s, accel_g, speed_rpm, segment.
    """
    np.savetxt(path, rec, delimiter=",", header="t_s,accel_g,speed_rpm,segment", comments="",
               fmt=["%.6f", "%.7g", "%.1f", "%d"])
