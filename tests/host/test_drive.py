"""The drive application's behaviour on the bus, in-process (the same code
runs in the Linux process of the HIL tests): state machine, watchdog,
validation of every received frame."""

import math

import numpy as np
import pytest

from haac.proto import frames
from haac.drive.sil import SYNC_SENSOR, SilDrive
from haac.run import runner
from haac.link import Link, SilLink, command, param_set
from haac.run.scenario import Scenario
from haac.errors import HaacError
from haac.proto import Codec

IDLE, RUN, FAULT = 1, 2, 3
codec = Codec()  # every frame below is the DBC's encoding (raw where a bad value is the point)


def acks(tx):
    out = []
    for i, d in tx:
        if i == frames.ACK_ID:
            a = codec.decode(i, d)[1]
            out.append((int(a["Cmd"]), int(a["Result"]), int(a["State"]), int(a["Arg"]), a["Value"]))
    return out


def cmd(drive, c, arg=0, value=0):
    drive.rx(*codec.encode("Command", Cmd=c, Arg=arg, Value=value))
    return acks(drive.pop_tx())[-1]


def sensor_set(drive, seq, q=(1.0, 0.1), qd=(0.0, 0.0)):
    drive.rx(0x100, frames.encode_sensor(q[0], qd[0], seq))
    drive.rx(0x101, frames.encode_sensor(q[1], qd[1], seq))
    return drive.pop_tx()


def torques(tx):
    return [frames.decode_torque(d) for i, d in tx if i == frames.TORQUE_ID]


@pytest.fixture
def drive():
    d = SilDrive(sync=SYNC_SENSOR, comm_timeout_periods=10)
    boot = d.pop_tx()
    assert any(i == frames.HEARTBEAT_ID and data[0] == IDLE for i, data in boot)
    return d


def test_health_frame_with_every_heartbeat():
    """DriveHealth follows each Heartbeat and decodes with the DBC (no CAN
    errors on the SIL bus; the drive counts what it could not send)."""
    from haac.proto import Codec
    codec = Codec()
    d = SilDrive(sync=SYNC_SENSOR, comm_timeout_periods=10)
    tx = d.pop_tx()
    for _ in range(200):  # 250 ms at 800 Hz: two more heartbeats
        d.tick()
        tx += d.pop_tx()
    ids = [i for i, _ in tx]
    assert ids.count(frames.HEARTBEAT_ID) == 3 and ids.count(frames.DRIVE_HEALTH_ID) == 3
    for k, i in enumerate(ids):
        if i == frames.HEARTBEAT_ID:
            assert ids[k + 1] == frames.DRIVE_HEALTH_ID
    health = [codec.decode(i, data) for i, data in tx if i == frames.DRIVE_HEALTH_ID]
    assert health[-1] == ("DriveHealth", {"Tec": 0, "Rec": 0, "CanState": 0, "ErrPassiveCount": 0,
                                          "BusOffCount": 0, "TxDrops": 0, "TorqueDrops": 0, "CtrlOverruns": 0})


def test_nothing_moves_before_enable(drive):
    assert torques(sensor_set(drive, 0)) == []
    assert drive.stats()["rx_ignored"] == 2
    assert drive.state == IDLE


def test_enable_step_disable(drive):
    assert cmd(drive, 1)[1] == 0 and drive.state == RUN
    t = torques(sensor_set(drive, 7))
    assert len(t) == 1 and t[0][2] == 7 and t[0][3] == RUN
    assert abs(t[0][0]) > 1.0  # HAAC's first torque at q(0) = (1, 0.1)
    c = cmd(drive, 2)
    assert c[1] == 0 and c[2] == IDLE


def test_watchdog_trips_after_configured_periods(drive):
    cmd(drive, 1)
    for k in range(5):
        drive.tick()
        sensor_set(drive, k)
    drive.pop_tx()  # the last valid set arrived just now
    for n in range(1, 20):
        drive.tick()
        tx = drive.pop_tx()
        if any(i == frames.DRIVE_FAULT_ID for i, _ in tx):
            break
    assert n == 10, n  # comm_timeout_periods = 10
    fault = [d for i, d in tx if i == frames.DRIVE_FAULT_ID][0]
    assert fault[0] == 1 and fault[1] == FAULT  # CommTimeout
    t = torques(tx)
    assert t and t[-1][0] == 0.0 and t[-1][1] == 0.0 and t[-1][6] == 1
    # latched: sensor data and Enable do nothing until ClearFault
    assert torques(sensor_set(drive, 6)) == []
    assert cmd(drive, 1)[1] != 0 and drive.state == FAULT
    assert cmd(drive, 3)[1] == 0 and drive.state == IDLE
    assert cmd(drive, 1)[1] == 0 and drive.state == RUN


def test_zero_torque_is_repeated_with_the_heartbeat_while_in_fault(drive):
    """A lost zero-torque frame must not leave a host on its last torque: in
    FAULT the drive repeats DriveFault and a zero Torque every heartbeat."""
    cmd(drive, 1)
    sensor_set(drive, 0)
    drive.rx(0x100, frames.encode_sensor(1.0, 0.0, 30))  # a gap of 30 > 10 periods
    drive.rx(0x101, frames.encode_sensor(0.1, 0.0, 30))
    assert drive.state == FAULT
    drive.pop_tx()
    beats = zeros = 0
    for _ in range(3 * 80):  # 0.3 s at 800 Hz: three heartbeats
        drive.tick()
        tx = drive.pop_tx()
        beats += sum(i == frames.HEARTBEAT_ID for i, _ in tx)
        zeros += sum(t[:2] == (0.0, 0.0) and t[3] == FAULT and t[6] == 1 for t in torques(tx))
        assert all(t[:2] == (0.0, 0.0) for t in torques(tx))
    assert beats == 3 and zeros == 3, (beats, zeros)


def test_sets_assemble_in_any_order_and_stale_sequences_are_dropped(drive):
    cmd(drive, 1)
    drive.rx(0x101, frames.encode_sensor(0.1, 0.0, 3))
    assert torques(drive.pop_tx()) == []
    drive.rx(0x100, frames.encode_sensor(1.0, 0.0, 3))
    assert [t[2] for t in torques(drive.pop_tx())] == [3]
    # a replay of seq 3, then an older one: dropped
    assert torques(sensor_set(drive, 3)) == []
    assert torques(sensor_set(drive, 250)) == []
    assert drive.stats()["rx_stale_seq"] == 4
    # a duplicate inside a set is counted, the set still completes once
    drive.rx(0x100, frames.encode_sensor(1.0, 0.0, 4))
    drive.rx(0x100, frames.encode_sensor(1.0, 0.0, 4))
    drive.rx(0x101, frames.encode_sensor(0.1, 0.0, 4))
    assert [t[2] for t in torques(drive.pop_tx())] == [4]
    assert drive.stats()["rx_duplicate"] == 1


@pytest.mark.parametrize("frame, counter", [
    ((0x100, frames.encode_sensor(1.0, 0.0, 9)[:7]), "rx_bad_dlc"),          # wrong DLC
    ((0x100, frames.encode_sensor(1.0, 0.0, 9) + b"\0"), "rx_bad_dlc"),
    ((0x123, b"\0" * 8), "rx_unknown_id"),                                   # the drive's own telemetry id
    ((0x555, b"\1\2"), "rx_unknown_id"),                                     # unknown id
    ((0x100, frames.encode_sensor(2000.0, 0.0, 9)), "rx_bad_range"),        # |q| > q_limit (1000 rad)
    (codec.encode_raw("SensorJ1", Q=-2 ** 31, Qdot=0, Seq=9), "rx_bad_range"),   # raw outside the DBC range
    (codec.encode_raw("ParamSet", ParamId=12, Index=0, Value=math.nan), "rx_rejected"),  # NaN
    (codec.encode("ParamSet", ParamId=12, Index=0, Value=100.0), "rx_rejected"),     # refused in RUN
    (codec.encode("TrajSet", Joint=0, Field=1, Value=2.0), "rx_rejected"),           # amplitude in RUN
    (codec.encode_raw("Command", Cmd=99, Arg=0, Value=0), "rx_rejected"),            # unknown command
])
def test_bad_frames_are_counted_and_change_nothing(frame, counter):
    """A clean run and a run with the bad frame injected before every sensor
    set give the same trajectory to the bit."""

    class Inject(Link):
        def __init__(self, base):
            self.base = base

        def send(self, fid, data):
            if fid == 0x100:
                self.base.send(*frame)
            self.base.send(fid, data)

        def recv(self, timeout_s):
            return self.base.recv(timeout_s)

        def advance(self):
            self.base.advance()

    sc = Scenario(duration_s=0.5)
    clean, _ = runner.run(sc, SilLink(sc), progress=False)
    base = SilLink(sc)
    dirty, _ = runner.run(sc, Inject(base), progress=False)
    assert np.array_equal(clean, dirty)
    assert base.drive.stats()[counter] >= sc.steps


def test_parameters_are_set_in_idle_and_refused_in_run(drive):
    link = SilLink(Scenario())
    assert param_set(link, 12, 1, 150.0) == pytest.approx(150.0)  # kf[1]
    with pytest.raises(HaacError, match="refused"):
        param_set(link, 12, 0, -1.0)
    with pytest.raises(HaacError, match="refused"):
        param_set(link, 1, 0, 99.0)  # period below 100 us
    command(link, 1)
    with pytest.raises(HaacError, match="refused"):
        param_set(link, 12, 0, 100.0)


def test_rate_change_restarts_the_tick():
    """10 kHz on a drive booted at 800 Hz: the ParamSet of the period takes effect at Enable, for
    the control law (the torques of a drive booted at 10 kHz, to the bit; the drive's own s of eq. (4)
    follows q_d at t = k * 100 us) and for the tick (heartbeats every 1000 ticks, uptime 100 ms each)."""

    class Heartbeats(Link):
        def __init__(self, base):
            self.base, self.beats = base, []

        def send(self, fid, data):
            self.base.send(fid, data)

        def recv(self, timeout_s):
            f = self.base.recv(timeout_s)
            if f is not None and f[0] == frames.HEARTBEAT_ID:
                self.beats.append(int(codec.decode(*f)[1]["UptimeMs"]))
            return f

        def advance(self):
            self.base.advance()

    sc = Scenario(duration_s=0.2, rate_hz=10000)
    booted_800 = Heartbeats(SilLink(Scenario(rate_hz=800)))
    booted_800.base.queue.clear()  # the boot heartbeat
    data, _ = runner.run(sc, booted_800, progress=False)
    ref, _ = runner.run(sc, SilLink(sc), progress=False)
    assert len(data) == 2000
    assert np.array_equal(data[:, 9:11], ref[:, 9:11])
    t = data[:, 0]
    w = 2 * np.pi
    qd_dot = np.stack([w * np.cos(w * t), -w * np.sin(w * t)], axis=1)
    lam = 5.0  # Lambda = diag(5, 5), the paper's
    s_host = (data[:, 7:9] - qd_dot) + lam * (data[:, 1:3] - data[:, 3:5])
    assert np.max(np.abs(data[:, 14:16] - s_host)) < 1e-3  # wire quantisation and float32
    assert booted_800.beats == [100, 200]


def test_sequence_gap_beyond_the_timeout_is_a_comm_fault(drive):
    """Lockstep-proof watchdog: a set arriving more than comm_timeout (10)
    sequence numbers after the last one means 10 periods passed without data."""
    cmd(drive, 1)
    assert torques(sensor_set(drive, 0))
    assert torques(sensor_set(drive, 10))  # 9 sets lost: tolerated
    tx = sensor_set(drive, 21)             # 10 lost: fault
    assert any(i == frames.DRIVE_FAULT_ID and d[0] == 1 for i, d in tx)
    assert drive.state == FAULT


def test_position_jump_is_detected(drive):
    cmd(drive, 1)
    sensor_set(drive, 0, q=(1.0, 0.1), qd=(0.5, 0.0))
    sensor_set(drive, 1, q=(1.0 + 0.5 / 800, 0.1), qd=(0.5, 0.0))  # consistent with its velocity
    assert drive.state == RUN
    tx = sensor_set(drive, 2, q=(2.0, 0.1), qd=(0.5, 0.0))           # a step of 1 rad
    fault = [d for i, d in tx if i == frames.DRIVE_FAULT_ID]
    assert fault and fault[0][0] == 3 and drive.state == FAULT       # SensorJump
    t = torques(tx)
    assert t[-1][0] == 0.0 and t[-1][1] == 0.0


def test_frozen_sensor_is_detected_only_while_moving(drive):
    cmd(drive, 1)
    for k in range(40):  # standing still: identical sets are legitimate
        sensor_set(drive, k, q=(1.0, 0.1), qd=(0.0, 0.0))
    assert drive.state == RUN
    faults = []
    for k in range(40, 70):  # a moving sensor that stopped updating
        faults += [d for i, d in sensor_set(drive, k, q=(1.0, 0.1), qd=(0.3, 0.0)) if i == frames.DRIVE_FAULT_ID]
        if faults:
            break
    assert faults and faults[0][0] == 4 and drive.state == FAULT     # SensorFrozen
    assert k - 40 == 20


def test_parameters_refused_in_fault(drive):
    cmd(drive, 1)
    for _ in range(12):
        drive.tick()  # watchdog: FAULT
    drive.pop_tx()
    assert drive.state == FAULT
    drive.rx(*codec.encode("ParamSet", ParamId=12, Index=0, Value=100.0))
    a = acks(drive.pop_tx())[-1]
    assert a[0] == 241 and a[1] != 0


def test_saturated_torque_keeps_its_sign_on_the_wire():
    """PD-AC (paper preset, no torque limit) far from the reference: the
    Q16.16 torque saturates at +32768 N m and must go out as +32768, not wrap
    to -32768 in the 24-bit field (found by the fuzzer)."""
    d = SilDrive(kind=1, sync=SYNC_SENSOR)
    d.pop_tx()
    cmd(d, 1)
    t = torques(sensor_set(d, 0, q=(-500.0, 0.1)))
    assert t[0][0] > 32000.0
