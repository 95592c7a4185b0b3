"""The telemetry frames and run.csv's telemetry columns.

Generated from firmware/proto/haac_telemetry.toml and firmware/proto/haac.dbc by `make gen`
(haac.proto.telemetry); do not edit. Plain data: the run loops import it without cantools."""

# the frames of one telemetry step, in send order: (message, frame id, length)
FRAMES = (
    ("TelemS", 0x120, 8),
    ("TelemPhatA", 0x121, 8),
    ("TelemPhatB", 0x122, 8),
    ("TelemKappa2", 0x123, 8),
    ("TelemStatus", 0x124, 8),
)
FRAME_IDS = tuple(f[1] for f in FRAMES)

# run.csv's telemetry columns, in order: (column, frame id, float32 word of the payload)
COLUMNS = (
    ("phat1", 0x121, 0),  # TelemPhatA.Phat1
    ("phat2", 0x121, 1),  # TelemPhatA.Phat2
    ("phat3", 0x122, 0),  # TelemPhatB.Phat3
    ("s1", 0x120, 0),  # TelemS.S1
    ("s2", 0x120, 1),  # TelemS.S2
    ("kappa2_1", 0x123, 0),  # TelemKappa2.Kappa2_1
    ("kappa2_2", 0x123, 1),  # TelemKappa2.Kappa2_2
)

# the decimation the bus-load tables count the frames at (docs/protocol.md)
DECIMATION_BUS_LOAD = 8
