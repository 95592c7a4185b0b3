"""haac.drive.Drive against the firmware in-process (haac.drive.silbus.SilBus,
a python-can bus): requests and refusals by the DBC's names, a lockstep run
equal to the simulator's, telemetry, the accelerometer, faults, and the
context manager that disables. tests/hil/test_python_api.py runs the same
class against the Linux drive on vcan."""

import numpy as np
import pytest

from haac.drive import Drive, DriveError
from haac.drive.silbus import SilBus
from haac.plant.arm2 import PAPER_TRAJ, Arm2Plant
from haac.proto import load_db
from haac.run import runner
from haac.link import SilLink
from haac.run.scenario import Scenario

DB = load_db()


@pytest.fixture
def bus():
    b = SilBus()
    yield b
    b.shutdown()


def choices(message, signal):
    return [str(v) for v in DB.get_message_by_name(message).get_signal_by_name(signal).choices.values()]


def test_parameters_by_the_dbc_names(bus):
    d = Drive(bus)
    assert d.parameter_names() == choices("ParamSet", "ParamId")
    assert d.get("Kf", 1) == 200.0                       # the paper's Kf = diag(200, 200)
    assert d.set("kf", 150.0, index=1) == 150.0          # snake case as in --param
    assert d.get("Kf", 1) == 150.0 and d.get("kf", 0) == 200.0
    assert d.get("PeriodUs") == 1250.0
    with pytest.raises(KeyError, match="nosuch"):
        d.set("nosuch", 1.0)
    with pytest.raises(ValueError, match="ParamSet"):
        d.set("Kf", 2e6)                                 # outside the DBC's range of ParamSet.Value
    with pytest.raises(DriveError) as e:
        d.set("Kf", -1.0)                                # the drive's own check
    assert (e.value.result, e.value.state) == ("ERange", "Idle")
    with pytest.raises(DriveError) as e:
        d.get("Kf", 5)                                   # Kf has two elements
    assert e.value.result == "EInval"


def test_refusals_carry_the_drive_s_reason(bus):
    d = Drive(bus)
    d.enable()
    with pytest.raises(DriveError) as e:
        d.set("Kf", 100.0)
    assert (e.value.result, e.value.state) == ("EState", "Run")
    assert "refused" in str(e.value) and "EState" in str(e.value)
    assert d.get("Kf") == 200.0                          # reading is allowed in RUN
    with pytest.raises(DriveError) as e:
        d.select_controller("pdac")
    assert e.value.result == "EState"
    d.disable()
    d.select_controller("PDAC")
    assert d.status().controller == "PDAC"


def test_a_lockstep_run_through_drive_equals_the_simulator_s():
    """Configured and stepped through Drive, the firmware computes the torques of `haac sim` to the bit."""
    sc = Scenario(duration_s=0.5)
    ref, _ = runner.run(sc, SilLink(sc), progress=False)
    bus = SilBus()
    d = Drive(bus)
    names = {k: str(v) for k, v in DB.get_message_by_name("ParamSet").get_signal_by_name("ParamId").choices.items()}
    fields = {k: str(v) for k, v in DB.get_message_by_name("TrajSet").get_signal_by_name("Field").choices.items()}
    d.select_controller(sc.controller, sc.preset)
    for pid, index, value in sc.param_frames():
        d.set(names[pid], value, index)
    traj = [{}, {}]
    for joint, fid, value in PAPER_TRAJ:
        traj[joint][fields[fid]] = value
    d.load_trajectory(traj)
    d.start_telemetry()
    d.enable()
    plant = Arm2Plant(disturbance=sc.disturbance, substeps=sc.substeps)
    taus = []
    for _ in range(sc.steps):
        t = d.step(plant.q, plant.qd)
        taus.append(t.tau_nm)
        plant.step(t.tau_nm, sc.h)
    d.disable()
    assert np.array_equal(np.array(taus), ref[:, 9:11])
    tel = list(d.telemetry(timeout_s=0))
    assert len(tel) == sc.steps and [r.seq for r in tel] == [k & 0xFF for k in range(sc.steps)]
    assert np.array_equal(np.array([r.p_hat[:3] for r in tel]), ref[:, 11:14].astype(np.float32))
    assert tel[-1].controller == "HAAC" and tel[-1].state == "Run"
    bus.shutdown()


def test_accelerometer_samples_in_order_with_their_index():
    bus = SilBus(model="rig1")
    d = Drive(bus)
    d.start_accel()
    values = [0.5 * np.sin(0.1 * i) for i in range(70000)]  # past the 16-bit wrap of AccelBatch.Seq
    got = []
    for i, a in enumerate(values):
        d.send_accel_in(i, a)
        bus.tick()                                       # one sample per period, as at 800 Hz
        if i % 3000 == 2999:
            got += list(d.accel(timeout_s=0))
    d.stop_accel()
    got += list(d.accel(timeout_s=0.01))
    assert [s.index for s in got] == list(range(len(values)))
    lsb = DB.get_message_by_name("AccelBatch").get_signal_by_name("S0").scale
    got_g = np.array([s.accel_g for s in got])
    assert np.all(np.abs(got_g - values) <= lsb / 2 + 1e-6)  # the LSB's rounding after AccelIn's 1 ug
    assert np.allclose(got_g / lsb, np.round(got_g / lsb), rtol=0, atol=1e-9)
    assert d.last_accel_status is not None and d.last_accel_status["Overruns"] == 0
    bus.shutdown()


def test_a_fault_is_read_and_refuses_until_cleared(bus):
    d = Drive(bus)
    d.enable()
    d.step([1.0, 0.1], [0.0, 0.0])
    fault = d.faults(timeout_s=0.05)                     # 40 periods without sensors on the simulated clock
    assert fault is not None and (fault.code, fault.state) == ("CommTimeout", "Fault")
    with pytest.raises(DriveError, match="left RUN"):
        d.step([1.0, 0.1], [0.0, 0.0])
    assert d.status().state == "Fault" and d.status().fault == "CommTimeout"
    with pytest.raises(DriveError) as e:
        d.enable()
    assert (e.value.result, e.value.state) == ("EState", "Fault")
    d.clear_fault()
    assert d.status().state == "Idle"


def test_the_context_manager_always_disables(bus):
    with pytest.raises(RuntimeError, match="user code"):
        with Drive(bus) as d:
            d.enable()
            d.step([1.0, 0.1], [0.0, 0.0])
            raise RuntimeError("user code")
    assert Drive(bus).status().state == "Idle"
    with Drive(bus) as d:                                # in FAULT: the exit's Disable is refused, not raised
        d.enable()
        d.faults(timeout_s=0.05)
    assert d.status().state == "Fault"


def test_no_answer_is_an_error_naming_the_request():
    class Silent(SilBus):
        def send(self, msg, timeout=None):
            pass

    bus = Silent()
    with pytest.raises(DriveError, match="no acknowledgement .* Enable") as e:
        Drive(bus, timeout_s=0.05).enable()
    assert e.value.result is None and e.value.request == "Enable"
    bus.shutdown()


def test_health_is_the_drivehealth_frame(bus):
    d = Drive(bus)
    if "DriveHealth" not in {m.name for m in DB.messages}:
        with pytest.raises(DriveError, match="no DriveHealth"):
            d.health()
    else:
        h = d.health()
        assert h["CanState"] == "ErrorActive" and h["TxDrops"] == 0


def test_nodes_of_the_layout_only(bus):
    with pytest.raises(ValueError, match="node 6"):
        Drive(bus, node=6)


def test_another_node_is_not_this_drive(bus):
    """The in-process drive is node 1: a Drive of node 2 sends on node 2's
    identifiers and hears nothing back."""
    with pytest.raises(DriveError, match="no acknowledgement"):
        Drive(bus, node=2, timeout_s=0.05).get("Kf")
    assert Drive(bus).get("Kf") == pytest.approx(Drive(bus).get("Kf"))


def test_store_without_a_store_is_refused(bus):
    """The in-process drive has no non-volatile memory: Store answers EUnsupported."""
    with pytest.raises(DriveError, match="EUnsupported"):
        Drive(bus).store()


def test_the_documented_example_runs_in_process(monkeypatch, capsys):
    """docs/python-api.md's script, on the in-process drive instead of vcan0 (the HIL suite runs it on vcan)."""
    import re
    from pathlib import Path

    import can
    text = (Path(__file__).resolve().parents[2] / "docs" / "python-api.md").read_text()
    script = re.search(r"## Example.*?```python\n(.*?)```", text, re.S).group(1)
    monkeypatch.setattr(can, "Bus", lambda **kw: SilBus())
    exec(compile(script, "python-api.md", "exec"), {"__name__": "__main__"})
    out = capsys.readouterr().out
    assert "Kf[1] = 150.0 read back 150.0" in out and "refused: ERange in Idle" in out
    assert "telemetry: 100 records" in out and "accelerometer: 800 samples, last index 799" in out
    assert "state: Idle" in out
    rms = float(re.search(r"rms error joint 1 over the last 0.5 s: (\S+) rad", out).group(1))
    assert rms < 0.2  # from 1 rad at t = 0 (haac sim: 0.144 rad over the same span)


def test_drive_over_a_link_configures_as_the_runner_does():
    """Through LinkBus, Drive configures the drive of a SIL link with the same frames: the run is
    `haac sim`'s to the bit (runner.configure_with_drive, what `haac hil` configures with)."""
    sc = Scenario(controller="haac", duration_s=0.3, params=[("kf", 1, 150.0)])
    ref, _ = runner.run(sc, SilLink(sc), progress=False)
    data, _ = runner.run(sc, SilLink(sc), progress=False, configure_fn=runner.configure_with_drive)
    assert np.array_equal(data, ref)
