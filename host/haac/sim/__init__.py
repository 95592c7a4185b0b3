"""What is made of runs (haac.run) of the drive against the simulated plant: metrics,
outputs and plots, the paper's reproduction, the robustness of its claims, the
section IV rig, the loop's performance."""
