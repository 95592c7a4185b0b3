"""Host tools of the HAAC joint drive.

Subpackages: ``plant`` (the simulated mechanics), ``drive`` (the firmware,
in-process through ctypes or over CAN), ``sim`` (runs and metrics), ``vib``
(vibration processing), ``commands`` (one module per CLI subcommand).
"""

__version__ = "0.1.0"
