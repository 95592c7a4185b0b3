"""Vibration processing: accelerometer recordings to Table 2 / Fig. 11 style reports, severity, spectra, fleets.

Modules:

``chain``    the signal chain of one processing window (detrend, zero-phase
             Butterworth high-pass, integration, RMS) and a literal reference
             implementation it is tested against;
``kernels``  the chain's compiled passes (numba) and the Welch segment loops;
``spectrum`` Welch PSD per segment, peaks and orders, fixed-frequency lines,
             the trapezoid integrator's correction;
``severity`` velocity zones A-D (ISO 10816-1 / 20816-1 manner);
``readers``  chunked readers for recording CSV, candump logs (decoded through
             the DBC) and structured ``.npy`` arrays, with input validation;
``formats``  python-can logs (.asc, .blf, .trc), MDF4, Parquet;
``writers``  Parquet and MDF4 writers (``haac hil rig --format``);
``segments`` splitting a sample stream into constant-speed segments and
             processing each in bounded-memory windows;
``report``   per-speed rows, the mean/variance summary, and the output files;
``figures``  the report's figures; ``html`` report.html;
``fleet``    many recordings through ``haac.engine``: fleet.parquet, trends;
``validate`` the chain against analytic sines (``haac vib validate``);
``paper``    the paper's Table 2 numbers and the claim C7 verdict;
``synth``    synthetic recordings of known amplitude (tests and benchmark);
``bench``    the ``haac bench vib`` throughput/memory benchmark.

Units are in names: ``accel_g`` (standard gravity, 9.80665 m/s^2), ``vel_mm_s``, ``disp_mm``,
``speed_rpm`` (motor speed), ``fs_hz``, ``*_s`` seconds, ``*_n`` samples.
"""

G0_M_S2 = 9.80665  # standard gravity: 1 g in m/s^2 (the DBC and CSV use g)
