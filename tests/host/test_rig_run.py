"""The rig run's recording: AccelBatch frames back to samples (one decoder, the DBC's layout)."""

import numpy as np

from haac.proto import frames
from haac.proto import Codec
from haac.sim import rig
from haac.link import SilLink
from haac.run.scenario import Scenario

codec = Codec()


def batch(seq, *raw):
    return codec.encode_raw("AccelBatch", Seq=seq % 65536, S0=raw[0], S1=raw[1], S2=raw[2])[1]


def test_collector_unwraps_the_sequence_and_skips_empty_slots():
    col = rig._Collector()
    start = 65536 - 6  # the 16-bit Seq wraps in the third frame
    for k in range(4):
        col.add(batch(start + 3 * k, 100 * k, 100 * k + 1, 100 * k + 2))
    col.add(batch(start + 12, -5, frames.ACCEL_NO_SAMPLE, frames.ACCEL_NO_SAMPLE))  # the flushed last batch
    index, accel_g = col.samples()
    assert index.tolist() == list(range(start, start + 13))
    raw = [0, 1, 2, 100, 101, 102, 200, 201, 202, 300, 301, 302, -5]
    assert accel_g.tolist() == [r * 6.25e-5 for r in raw]


def test_rig_over_sil_records_every_sample_once():
    link = SilLink(Scenario(controller="haac", model="rig1"))
    rec, info = rig.run_rig("haac", [600.0, 900.0], 0.5, link, progress=False)
    assert info["steps"] == 800
    assert info["samples_received"] == info["steps"] and info["samples_lost"] == 0
    assert info["samples_duplicated"] == 0
    assert np.array_equal(rec[:, 0], np.arange(800) * 1.25e-3)
    assert rec[:400, 2].tolist() == [600.0] * 400 and rec[400:, 2].tolist() == [900.0] * 400
    assert np.all(np.abs(rec[:, 1]) < 2.047)  # no empty slot read as a sample (-2.048 g)
    assert np.std(rec[:, 1]) > 1e-3
