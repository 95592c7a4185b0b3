"""Simulated mechanics: the paper's 2-link arm (section III) and, later, the
section IV joint test rig. Independent of the firmware's C model on purpose:
the simulator checks the controller against physics written separately."""

from haac.plant.arm2 import Arm2Plant, DISTURBANCES  # noqa: F401
