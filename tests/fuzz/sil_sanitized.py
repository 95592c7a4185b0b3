#!/usr/bin/env python3
"""Short SIL sessions through the sanitizer build of the drive library.

`make sanitize` runs this with LD_PRELOAD of the ASan runtime and the path of
$(BUILD)/host-asan/libhaac_sil.so: the host's own simulation loop
(haac.run.runner over SilLink, i.e. sil_exchange with the frames the host
encodes) drives every controller on both numeric backends and both models,
then a burst of random frames goes through sil_rx. An ASan or UBSan report
ends the process with a non-zero status (halt_on_error); the runs must also
stay bounded, as in tests/host/test_sil.py.

usage: sil_sanitized.py LIBRARY
"""

import random
import struct
import sys
import time
from pathlib import Path

import numpy as np

import haac.drive.sil as silmod


def main():
    lib = Path(sys.argv[1]).resolve()
    if not lib.exists():
        sys.exit(f"sil_sanitized: {lib} missing (make sanitize-build)")
    silmod.LIB_PATH = lib  # before the first SilDrive: library() loads LIB_PATH once
    from haac.run import runner
    from haac.link import SilLink
    from haac.run.scenario import Scenario

    t0 = time.monotonic()
    runs = 0
    for numeric in ("float", "fixed"):
        for controller in ("haac", "pdac", "smac"):
            for preset in ("paper", "production"):
                sc = Scenario(controller=controller, numeric=numeric, preset=preset, duration_s=0.25)
                data, _ = runner.run(sc, SilLink(sc), progress=False)
                assert len(data) == sc.steps, (controller, numeric, preset, len(data))
                assert np.all(np.isfinite(data)), (controller, numeric, preset)
                assert np.max(np.abs(data[:, 1:3])) < 10.0, (controller, numeric, preset)
                runs += 1

    # random frames on the bus of an enabled drive, then a tick each
    rnd = random.Random(1)
    frames = 0
    for numeric in ("f32", "q16"):
        d = silmod.SilDrive(numeric=numeric, sync=silmod.SYNC_SENSOR)
        d.rx(0x200, struct.pack("<BBI", 1, 0, 0))
        for _ in range(3000):
            fid = rnd.choice([0x100, 0x101, 0x200, 0x201, 0x202, 0x141, 0x300, rnd.randrange(0x800)])
            data = bytes(rnd.randrange(256) for _ in range(rnd.randrange(9)))
            d.rx(fid, data)
            if rnd.random() < 0.3:
                d.tick()
            d.pop_tx()
            frames += 1
    lib_loaded = silmod.library()._name
    assert Path(lib_loaded).resolve() == lib, lib_loaded
    print(f"sil_sanitized: {runs} SIL runs and {frames} random frames through {lib.name} "
          f"(ASan+UBSan) in {time.monotonic() - t0:.1f} s, no report")


if __name__ == "__main__":
    main()
