"""Software-in-the-loop: the firmware's controller against the Python plant."""

import struct
import time

import numpy as np
import pytest

from haac.proto import frames
from haac.errors import HaacError
from haac.run import runner
from haac.sim import metrics
from haac.link import Link, SilLink
from haac.run.base import columns
from haac.run.scenario import Scenario

COLUMNS = columns(2)
E = [COLUMNS.index("e1_rad"), COLUMNS.index("e2_rad")]
TAU = [COLUMNS.index("tau1_nm"), COLUMNS.index("tau2_nm")]


def sim(**kw):
    sc = Scenario(**kw)
    data, info = runner.run(sc, SilLink(sc), progress=False)
    return data, metrics.compute(data, info, sc)


# Per controller: RMS error and max |e| over the second half (3..6 s), peak torque. The values
# measured on every disturbance 0-3 (paper preset, float, 800 Hz) were at most
#   haac 0.0145 rad, 0.0376 rad, 1385 N m;  pdac 0.243, 0.352, 3306;  smac 0.0045, 0.0072, 1248;
# the bounds are 1.3 x those (the runs are deterministic: the margin is for legitimate changes
# of the arithmetic, not noise). HAAC at PD-AC's level, or SM-AC at HAAC's, fails.
BOUNDS = {"haac": (0.019, 0.049, 1800.0), "pdac": (0.32, 0.46, 4300.0), "smac": (0.0059, 0.0094, 1650.0)}


@pytest.mark.parametrize("controller", ["haac", "pdac", "smac"])
@pytest.mark.parametrize("dist", [0, 1, 2, 3])
def test_bounded_on_every_disturbance(controller, dist):
    """Errors and torques stay within their controller's measured level on every disturbance."""
    data, m = sim(controller=controller, disturbance=dist, duration_s=6.0)
    rms_max, late_max, tau_max = BOUNDS[controller]
    assert np.all(np.isfinite(data))
    assert max(m["rms_error_rad"]) < rms_max
    assert max(m["max_abs_error_second_half_rad"]) < late_max
    assert np.max(np.abs(data[:, TAU])) < tau_max


def test_haac_beats_pdac():
    _, h = sim(controller="haac")
    _, p = sim(controller="pdac")
    for j in range(2):
        assert h["rms_error_rad"][j] < p["rms_error_rad"][j]


def test_fixed_agrees_with_float():
    """The bound of the foundation issue (tests/unit/test_fixed_vs_float.c):
    |e_q16 - e_f32| <= 1e-3 rad in every sample of case 3."""
    f, _ = sim(controller="haac", numeric="float")
    q, _ = sim(controller="haac", numeric="fixed")
    de = np.max(np.abs(f[:, E] - q[:, E]))
    assert de <= 1e-3, de


def test_sil_is_deterministic():
    a, _ = sim(controller="haac", duration_s=2.0)
    b, _ = sim(controller="haac", duration_s=2.0)
    assert np.array_equal(a, b)


def test_measurement_delay_changes_the_run():
    a, _ = sim(controller="haac", duration_s=2.0)
    b, _ = sim(controller="haac", duration_s=2.0, delay=True)
    assert not np.array_equal(a, b)
    assert np.max(np.abs(b[:, E][-800:])) < 0.1


class _SilentDrive(Link):
    """Acknowledges every setting, then never answers a sensor set: only
    heartbeats come (a drive that restarted into IDLE, say)."""

    def __init__(self):
        self.queue = []
        self.heartbeats = 0

    def send(self, frame_id, data):
        if frame_id in (frames.COMMAND_ID, frames.PARAM_SET_ID, frames.TRAJ_SET_ID):
            cmd = {frames.COMMAND_ID: data[0], frames.PARAM_SET_ID: 241, frames.TRAJ_SET_ID: 242}[frame_id]
            self.queue.append((frames.ACK_ID, struct.pack("<BbBBf", cmd, 0, 1, 0, 0.0)))

    def recv(self, timeout_s):
        if self.queue:
            return self.queue.pop(0)
        if timeout_s <= 0:
            return None
        self.heartbeats += 1  # one comes within every wait (a busy bus)
        assert self.heartbeats < 2000, "the runner waited for a torque without end"
        time.sleep(min(timeout_s, 0.001))
        return frames.HEARTBEAT_ID, bytes([1, 0, 0, 0, 0, 0, 0, 0])


def test_a_step_times_out_although_other_frames_keep_coming():
    """The step timeout bounds the whole wait for the torque, not each frame's."""
    link = _SilentDrive()
    with pytest.raises(HaacError, match="no torque from the drive within 0.2 s"):
        runner.run(Scenario(duration_s=0.1), link, progress=False, step_timeout_s=0.2)
    assert 0 < link.heartbeats < 2000


def test_refusal_of_a_scheduled_frame_stops_the_run():
    """A ParamSet in RUN is refused (its Ack's result): the run stops with the drive's reason;
    a frame the drive takes in RUN (a TrajSet of a ramp's rate) lets it finish."""
    sc = Scenario(duration_s=0.05)
    bad = (10, frames.PARAM_SET_ID, frames.encode_param_set(12, 0, 100.0))
    with pytest.raises(HaacError, match=r"^step 10: the drive refused command ParamSet: EState"):
        runner.run(sc, SilLink(sc), progress=False, schedule=[bad])
    good = (10, frames.TRAJ_SET_ID, frames.encode_traj_set(0, frames.TRAJ_RATE, 0.5))
    data, _ = runner.run(sc, SilLink(sc), progress=False, schedule=[good])
    assert data.shape[0] == sc.steps
