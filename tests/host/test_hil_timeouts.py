"""The plant of a lockstep HIL run waits longer for a torque than the drive waits for a sensor frame."""

import pytest

from haac.commands.hil import lockstep_step_timeout_s


@pytest.mark.parametrize("rate_hz", [100.0, 800.0, 1000.0, 10000.0])
def test_the_plant_outwaits_the_drive_watchdog(rate_hz):
    wall_periods = 4000
    assert lockstep_step_timeout_s(wall_periods, rate_hz) > wall_periods / rate_hz


def test_realtime_keeps_the_short_timeout():
    assert lockstep_step_timeout_s(None, 800.0) == 2.0
