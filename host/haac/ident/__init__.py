"""Identification of the joint by the drive (docs/identification.md).

- ``model``: the regressor Phi and D(q) of the firmware's models, written again in numpy from
  docs/maths.md and checked against the firmware's own (the SIL library's ``sil_model_regressor``);
- ``excitation``: the finite Fourier series the drive runs (TrajSet fields 6-16), its limits and
  the optimisation of its coefficients for the condition number of the stacked regressor;
- ``record``: the lockstep run that records what the drive measured and applied;
- ``estimate``: zero-phase filtering, the (weighted) least squares over the regressor rows, the
  95 % intervals and the physical-consistency check;
- ``dynamics``: ``haac ident dynamics`` end to end, ident.json and its figures;
- ``frf``: the drive's chirp torque excitation on the section IV rig, the closed-loop frequency response
  (H1 and the reference-based estimator) and its two-mass fit (``haac ident frf``).
"""
