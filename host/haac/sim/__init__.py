"""Runs of the drive against the simulated plant: scenario, loop, metrics,
outputs. The same loop serves software-in-the-loop (the drive in-process) and
hardware-in-the-loop (the drive as a process on CAN)."""
