"""Vibration processing: accelerometer recordings to Table 2 / Fig. 11 style reports.

Modules:

``chain``    the signal chain of one processing window (detrend, zero-phase
             Butterworth high-pass, integration, RMS) and a literal reference
             implementation it is tested against;
``readers``  chunked readers for recording CSV, candump logs (decoded through
             the DBC) and structured ``.npy`` arrays, with input validation;
``segments`` splitting a sample stream into constant-speed segments and
             processing each in bounded-memory windows;
``report``   per-speed rows, the mean/variance summary, and the output files;
``paper``    the paper's Table 2 numbers and the claim C7 verdict;
``synth``    synthetic recordings of known amplitude (tests and benchmark);
``bench``    the ``haac bench vib`` throughput/memory benchmark.

Units are in names: ``accel_g`` (standard gravity, 9.80665 m/s^2), ``disp_mm``,
``speed_rpm`` (motor speed), ``fs_hz``, ``*_s`` seconds, ``*_n`` samples.
"""

G0_M_S2 = 9.80665  # standard gravity: 1 g in m/s^2 (the DBC and CSV use g)
