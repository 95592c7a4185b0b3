"""Simulated mechanics: the paper's 2-link arm (section III) and the section IV joint test rig.
Independent of the firmware's C models on purpose: the simulator checks the controller against
physics written separately.

``PLANTS`` has one row per firmware model (haac.proto.frames.MODELS, the drive's list): the
plant the host simulates for it, the disturbances, the default reference, the true parameters
(haac.plant.base.PlantModel), found where the model's registry row says (its ``plant``,
firmware/proto/haac_registry.toml). docs/plant-models.md says how to add one.
"""

import importlib

from haac.plant.arm2 import DISTURBANCES, Arm2Plant
from haac.plant.base import Plant, PlantModel, Reference
from haac.proto.frames import MODELS
from haac.proto.registry import plants


def _load(name: str, ref: str) -> PlantModel:
    module, attr = ref.split(":")
    try:
        row = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as e:
        raise ImportError(f"model {name!r}: its plant {ref} (haac_registry.toml) cannot be loaded: {e}") from e
    if not isinstance(row, PlantModel) or row.name != name:
        raise ImportError(f"model {name!r}: {ref} is not the PlantModel of {name!r}")
    return row


PLANTS: dict[str, PlantModel] = {name: _load(name, ref) for name, ref in plants().items()}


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
