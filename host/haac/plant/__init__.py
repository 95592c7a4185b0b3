"""Simulated mechanics: the paper's 2-link arm (section III) and the section IV joint test rig.
Independent of the firmware's C models on purpose: the simulator checks the controller against
physics written separately.

``PLANTS`` has one row per firmware model (haac.proto.frames.MODELS, the drive's list): the
plant the host simulates for it, the disturbances, the default reference, the true parameters
(haac.plant.base.PlantModel). docs/plant-models.md says how to add one.
"""

from haac.plant.arm2 import ARM2, ARM2_PRINTED, DISTURBANCES, Arm2Plant
from haac.plant.base import Plant, PlantModel, Reference
from haac.plant.rig import RIG1
from haac.proto.frames import MODELS

PLANTS: dict[str, PlantModel] = {m.name: m for m in (ARM2, ARM2_PRINTED, RIG1)}


def plant_model(name: str) -> PlantModel:
    """The row of firmware model `name`; ValueError naming the models for another name.

    Parameters
    ----------
    name : str
        A name of haac.proto.frames.MODELS.
    """
    if name not in MODELS:
        raise ValueError(f"unknown model {name!r} (the drive's models: {', '.join(MODELS)})")
    if name not in PLANTS:
        raise ValueError(f"model {name!r}: the host has no simulated plant for it (haac.plant.PLANTS)")
    return PLANTS[name]


__all__ = ["DISTURBANCES", "PLANTS", "Arm2Plant", "Plant", "PlantModel", "Reference", "plant_model"]
