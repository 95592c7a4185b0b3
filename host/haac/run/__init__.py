"""Runs of the drive against the simulated plant, the same for SIL and HIL: ``scenario``
(what a run is), ``runner`` (the lockstep loop, the reference, over any haac.link.Link),
``fast`` (its compiled twin for a plain SilLink, numba)."""

LOOPS = ("auto", "compiled", "python")  # runner.run(loop=...): compiled where it applies, the compiled, the reference
