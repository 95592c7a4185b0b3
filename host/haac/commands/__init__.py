"""The subcommands of ``haac``, one module each, and their one-line summaries.

The table below is what ``haac --help`` shows; it imports no command module,
so the help is quick. A module is imported when its command runs (or shows its
own help): it has ``add_arguments(parser)``, ``run(args) -> int`` and
optionally ``DESCRIPTION`` (the command's help text).
"""

COMMANDS: dict[str, str] = {
    "sim": "simulate a plant (the 2-link arm, the section IV rig) with the firmware's controller (in-process, "
           "same frames as on CAN)",
    "sweep": "many SIL runs from SPEC.toml (grid, Monte-Carlo) into a Parquet table, locally or on Dask",
    "paper": "reproduce the paper's section III (cases 1-4, claims C1-C6) into a report",
    "hil": "run the firmware process against the plant over a CAN interface (lockstep or realtime)",
    "vib": "vibration reports from accelerometer recordings (Table 2 / Fig. 11 of the paper)",
    "rig": "the section IV test rig: its parameters, and their calibration against Table 2",
    "scope": "capture signals in the drive at the control rate (or its post-mortem record) into CSV, JSON, "
             "Parquet, PNG and a self-contained HTML page",
    "monitor": "a live view of the drives on a bus in the browser: state, faults, health, plots, parameters, "
               "recording",
    "ident": "identify the joint: dynamic parameters for HAAC's P-hat(0), the rig's frequency response",
    "image": "signed firmware images: keygen, sign, verify, info",
    "flash": "update drives over CAN with a signed image (DBC protocol), several in parallel",
    "bench": "benchmarks that print numbers: sim (real-time factor), sweep (runs/min), hil (CAN round trip), "
             "vib (throughput)",
}
