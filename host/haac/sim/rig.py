"""Section IV runs: the joint test rig at constant motor-speed segments.

The plant sends the encoder state (SensorJ1) and one accelerometer sample
(AccelIn, the virtual sensor's data-ready) per control period; the drive's
sampler returns the samples in AccelBatch frames, which become the recording:
t_s, accel_g, speed_rpm (the input of `haac vib report`). Each segment starts
with a TrajSet of the ramp rate (the reference stays continuous) and a
SegmentInfo frame, so a candump log of the bus is a recording too.
"""

import math
import time

import numpy as np

from haac.proto import frames
from haac.errors import HaacError
from haac.plant.rig import RigPlant
from haac.progress import Progress
from haac import link as linkmod
from haac.run import runner
from haac.proto.frames import CONTROLLERS
from haac.run.scenario import Scenario

def joint_rate(rpm, ratio):
    """The joint's rate (rad/s) at motor speed `rpm` through a reducer of `ratio`."""
    return rpm * 2.0 * math.pi / 60.0 / ratio


def parse_speeds(text):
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

    def __init__(self):
        self.payloads = []

    def add(self, data):
        self.payloads.append(bytes(data))

    def samples(self):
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


def run_rig(controller, speeds, dwell_s, link, numeric="float", rate_hz=800.0, substeps=4, seed=1,
            progress=True, plant=None, ctrl_params=()):
    """Run the segments; returns (recording array [t_s, accel_g, speed_rpm, segment], info).

    ``plant``: a RigPlant (default: the shipped parameters); ``ctrl_params``:
    (name, index, value) controller parameters sent after the preset.
    """
    if controller not in CONTROLLERS:
        raise HaacError(f"unknown controller {controller}")
    sc = Scenario(controller=controller, model="rig1", numeric=numeric, rate_hz=rate_hz,
                  duration_s=len(speeds) * dwell_s, params=list(ctrl_params))
    h = sc.h
    plant = plant or RigPlant(substeps=substeps, seed=seed, period_s=h)
    if abs(plant.period_s - h) > 1e-12:
        raise HaacError(f"rig: the plant's period {plant.period_s} s differs from the drive's {h} s")
    ratio = plant.p.ratio
    per_seg = int(round(dwell_s / h))
    traj = [(0, 1, 0.0), (0, 2, 0.0), (0, 3, 0.0), (0, 4, 0.0), (0, 5, joint_rate(speeds[0], ratio)),
            (1, 1, 0.0), (1, 2, 0.0), (1, 3, 0.0), (1, 4, 0.0), (1, 5, 0.0)]
    linkmod.command(link, frames.CMD_START_ACCEL)
    runner.configure(link, sc, telem_decimation=8, traj=traj)
    col = _Collector()
    seg_of_step = np.zeros(per_seg * len(speeds), dtype=np.int32)
    err_sq = np.zeros(len(speeds))
    tau_abs = np.zeros(len(speeds))
    bar = Progress(per_seg * len(speeds), f"rig {controller}", enabled=progress)
    enc = frames.encode_sensor
    t0 = time.perf_counter()
    k = 0
    q_ref = 0.0
    for seg, rpm in enumerate(speeds):
        w = joint_rate(rpm, ratio)
        if seg > 0:
            link.send(frames.TRAJ_SET_ID, frames.encode_traj_set(0, frames.TRAJ_RATE, w))
        link.send(frames.SEGMENT_INFO_ID, frames.encode_segment_info(rpm, seg, CONTROLLERS[controller]))
        for _ in range(per_seg):
            seq = k & 0xFF
            q, qd = plant.encoder()
            link.send(frames.ACCEL_IN_ID, frames.encode_accel_in(k, plant.accel_g()))
            link.send(frames.SENSOR_IDS[0], enc(q, qd, seq))
            tau = None
            while tau is None:
                f = link.recv(2.0)
                if f is None:
                    raise HaacError(f"rig step {k}: no torque from the drive")
                fid, data = f
                if fid in (frames.TORQUE_ID, frames.ACCEL_BATCH_ID) and len(data) != 8:
                    continue  # a foreign frame with a protocol id
                if fid == frames.TORQUE_ID:
                    t1, _t2, tseq, state, _a, _b, cfault = frames.decode_torque(data)
                    if state != frames.STATE_RUN or cfault:
                        raise HaacError(f"rig step {k}: the drive left RUN (state {state})")
                    if tseq == seq:
                        tau = t1
                elif fid == frames.ACCEL_BATCH_ID:
                    col.add(data)
                elif fid == frames.ACK_ID and frames.decode_ack(data)[1] != 0:
                    raise HaacError(f"rig step {k}: the drive refused {linkmod.ack_text(*frames.decode_ack(data)[:3])}")
                elif fid == frames.DRIVE_FAULT_ID:
                    raise HaacError(f"rig step {k}: the drive reported fault {data[0]}")
            seg_of_step[k] = seg
            # tracking error against the continuous ramp the drive follows
            e = q - q_ref
            err_sq[seg] += e * e
            tau_abs[seg] = max(tau_abs[seg], abs(tau))
            q_ref += w * h
            plant.step(tau, h)
            link.advance()
            k += 1
            if (k & 255) == 0:
                bar.update(k)
    bar.close()
    wall = time.perf_counter() - t0
    # stop sampling: the drive flushes its open batch, then acks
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
    linkmod.command(link, frames.CMD_DISABLE)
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
    speeds_arr = np.asarray(speeds)
    rec = np.column_stack([idx * h, acc, speeds_arr[seg_of_step[idx]], seg_of_step[idx]])
    info = {
        "controller": controller, "numeric": numeric, "rate_hz": rate_hz, "dwell_s": dwell_s,
        "speeds_rpm": list(speeds), "steps": k, "samples_expected": int(len(expected)),
        "samples_received": int(len(idx)), "samples_lost": lost, "samples_duplicated": dup,
        "wall_time_s": wall, "plant": plant.p.as_dict(),
        "rms_tracking_error_rad": [float(math.sqrt(x / per_seg)) for x in err_sq],
        "peak_torque_nm": [float(x) for x in tau_abs],
    }
    return rec, info


def write_recording(path, rec):
    """The recording as CSV (t_s, accel_g, speed_rpm, segment), the input of `haac vib report`."""
    np.savetxt(path, rec, delimiter=",", header="t_s,accel_g,speed_rpm,segment", comments="",
               fmt=["%.6f", "%.7g", "%.1f", "%d"])
