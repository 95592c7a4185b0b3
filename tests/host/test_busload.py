"""The bus load of several drives (haac.proto.busload, docs/protocol.md):
frame sizes, the frame sets taken from the DBC and from the dictionary's
default PDO mappings, and the largest number of drives."""

import pytest

from haac.proto import busload
from haac.proto import od as odmod
from haac.proto.codec import load_db

DB = load_db()
OD = odmod.load()


@pytest.mark.parametrize("dlc, bits, plain", [(0, 55, 47), (1, 65, 55), (5, 105, 87), (8, 135, 111)])
def test_frame_bits_with_worst_case_stuffing(dlc, bits, plain):
    assert busload.frame_bits(dlc) == bits
    assert busload.frame_bits(dlc, worst_stuffing=False) == plain


def test_canopen_set_is_the_default_mapping():
    """RPDO2/3/4 and TPDO2 carry 8 bytes each by default; SYNC is 0 bytes."""
    assert [busload._pdo_bytes(OD, 0x1600, n) for n in (1, 2, 3, 4)] == [3, 8, 8, 8]
    assert busload._pdo_bytes(OD, 0x1A00, 2) == 8
    per, shared = busload.canopen_sets(OD, 800)["CANopen CSP (encoder PDOs, target PDO)"]
    hb = 65 * busload.HEARTBEAT_HZ
    assert per == 4 * 135 * 800 + hb
    assert shared == 55 * 800 + hb


def test_dbc_set_follows_the_dbc():
    per, shared = busload.dbc_sets(DB, 800)["DBC"]
    status = sum(135 for m in DB.messages if m.name in ("Heartbeat", "DriveHealth")) * busload.HEARTBEAT_HZ
    assert per == 3 * 135 * 800 + status and shared == 0


@pytest.mark.parametrize("name", ["DBC", "CANopen CSP (encoder PDOs, target PDO)",
                                  "CANopen, encoder read by the drive"])
@pytest.mark.parametrize("limit", [0.5, 1.0])
def test_largest_is_the_last_that_fits(name, limit):
    per, shared = {**busload.dbc_sets(DB, 800), **busload.canopen_sets(OD, 800)}[name]
    n = busload.largest(per, shared, limit)
    assert n >= 1
    assert busload.load(per, shared, n) <= limit < busload.load(per, shared, n + 1)


def test_section_numbers():
    """At 800 Hz: 3 arm drives on the DBC protocol, 2 on CANopen with the
    encoder on the bus, each within 100 % of 1 Mbit/s."""
    text = "\n".join(busload.section(DB, OD))
    assert "at most 3 arm drives with the DBC protocol and 2 with CANopen" in text
