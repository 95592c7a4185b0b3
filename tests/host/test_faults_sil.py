"""The fault-injection scenarios with the drive in-process (fast); the same
scenarios run over CAN with the firmware process in tests/hil/test_faults.py."""

import pytest

from haac.sim import faults
from haac.run import runner
from haac.link import SilLink
from haac.run.scenario import Scenario

SC = Scenario(duration_s=1.0)


@pytest.fixture(scope="module")
def clean():
    data, _ = runner.run(SC, SilLink(SC), progress=False, telem_decimation=8)
    return data


@pytest.mark.parametrize("name", list(faults.SCENARIOS))
def test_fault_scenario_sil(name, clean):
    ok, observed, info = faults.run_scenario(name, lambda: SilLink(SC), SC, clean)
    print(f"{name}: expected {info['expected']}; observed {observed}")
    assert ok, observed
