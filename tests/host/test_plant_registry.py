"""haac.plant.PLANTS against the drive's models: a model added on one side only, a plant of the
wrong size or one that lacks a member of the Plant protocol is a test failure or a refused run,
never a silent one (issue 23, the host's plant interface; docs/plant-models.md)."""

import ctypes

import pytest

from haac.errors import UsageError
from haac.link import SilLink
from haac.plant import PLANTS, plant_model
from haac.plant.base import CompiledPlant, CompiledReference, Plant, Reference, lacks
from haac.proto import telemetry_table
from haac.proto.frames import MODELS, SENSOR_IDS
from haac.run import runner
from haac.run.base import columns
from haac.run.scenario import Scenario


class _ModelInfo(ctypes.Structure):
    # the leading members of model_info_t (firmware/core/model_info.h)
    _fields_ = [("name", ctypes.c_char_p), ("n", ctypes.c_uint8), ("m", ctypes.c_uint8)]


def _firmware_model(model_id):
    from haac.drive.sil import library

    fn = library().model_info
    fn.argtypes = [ctypes.c_int]
    fn.restype = ctypes.POINTER(_ModelInfo)
    p = fn(model_id)
    return None if not p else p.contents


def test_one_plant_per_drive_model_in_the_drive_order():
    assert list(PLANTS) == sorted(MODELS, key=MODELS.get)


@pytest.mark.parametrize("name", list(MODELS))
def test_plant_matches_the_firmware_model(name):
    info = _firmware_model(MODELS[name])
    assert info is not None, f"the drive has no model {MODELS[name]}"
    pm = PLANTS[name]
    p_true = pm.p_true(Scenario(model=name))
    assert (info.name.decode(), info.n, info.m) == (pm.name, pm.joints, len(p_true))
    assert len(p_true) <= sum(c[0].startswith("phat") for c in telemetry_table.COLUMNS)
    assert _firmware_model(len(MODELS)) is None


@pytest.mark.parametrize("name", list(PLANTS))
def test_row_gives_a_plant_and_reference_of_its_size(name):
    pm = PLANTS[name]
    assert pm.default_disturbance in pm.disturbances
    for dist in pm.disturbances:
        sc = Scenario(model=name, disturbance=dist, duration_s=0.01)
        plant, ref = pm.make(sc), pm.reference(sc)
        assert lacks(plant, Plant) == [] and lacks(ref, Reference) == []
        assert (plant.model, plant.n) == (name, pm.joints) and 1 <= plant.n <= len(SENSOR_IDS)
        assert len(plant.q) == len(plant.qd) == plant.n
        assert all(len(v) == plant.n for v in plant.sense())
        assert len(ref.at(0, sc.h)) == plant.n
        assert {j for j, _f, _v in ref.traj} <= set(range(len(SENSOR_IDS)))
        if isinstance(plant, CompiledPlant):
            assert len(plant.kernel().x) >= 1 + 2 * plant.n
        if isinstance(ref, CompiledReference):
            assert callable(ref.kernel()[0])


def test_unknown_model_names_the_drive_models():
    with pytest.raises(ValueError, match="the drive's models: arm2"):
        plant_model("no-such-model")


def test_model_of_the_drive_without_a_plant_is_refused(monkeypatch):
    monkeypatch.setitem(MODELS, "no-such-plant", len(MODELS))
    with pytest.raises(ValueError, match="no simulated plant"):
        Scenario(model="no-such-plant")


class _Incomplete:
    """A plant with everything but `sense`."""

    def __init__(self, plant):
        self._p = plant
        self.model, self.n, self.t = plant.model, plant.n, plant.t
        self.q, self.qd = plant.q, plant.qd

    def step(self, tau, h):
        self._p.step(tau, h)


def test_run_refuses_a_plant_that_lacks_a_member():
    sc = Scenario(duration_s=0.01)
    plant = _Incomplete(runner.make_plant(sc))
    with pytest.raises(UsageError, match=r"_Incomplete is not a haac.plant.base.Plant: it has no sense$"):
        runner.run(sc, SilLink(sc), progress=False, plant=plant)


def test_rig_runs_through_the_same_loop_with_its_own_columns():
    sc = Scenario(model="rig1", duration_s=0.05)
    data, info = runner.run(sc, SilLink(sc), progress=False)
    assert data.shape == (sc.steps, len(columns(1))) and info["loop"] == "python"


def test_plant_row_that_cannot_be_loaded_names_the_model():
    """A registry row whose plant is not there (a module or row missing) fails at import, naming it."""
    import haac.plant as plant_pkg
    with pytest.raises(ImportError, match=r"model 'no-such': its plant haac.plant.no_such:NO_SUCH \(haac_registry.toml\)"):
        plant_pkg._load("no-such", "haac.plant.no_such:NO_SUCH")
    with pytest.raises(ImportError, match=r"model 'rig1': haac.plant.arm2:ARM2 is not the PlantModel of 'rig1'"):
        plant_pkg._load("rig1", "haac.plant.arm2:ARM2")
