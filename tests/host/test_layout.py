"""The DBC protocol's identifiers per node (haac.proto.layout): base + node
from the DBC's NodeIdBits, on a DBC laid out that way, and the refusal of
one that is not (the present haac.dbc, docs/canopen.md)."""

import cantools
import pytest

from haac.proto import layout

DBC = '''VERSION ""

NS_ :

BS_:

BU_: Drive Host

BO_ 257 SensorJ1: 8 Host
 SG_ Q : 0|32@1- (1,0) [0|0] "" Drive

BO_ 321 Torque: 8 Drive
 SG_ TauA : 0|24@1- (1,0) [0|0] "" Host

BO_ 1793 Heartbeat: 8 Drive
 SG_ State : 0|8@1+ (1,0) [0|0] "" Host

BA_DEF_ "NodeIdBits" INT 1 7;
BA_DEF_DEF_ "NodeIdBits" 6;
BA_ "NodeIdBits" 6;
'''


@pytest.fixture()
def dbc(tmp_path):
    p = tmp_path / "node1.dbc"
    p.write_text(DBC)
    return p, cantools.database.load_file(str(p))


def test_bases_and_identifiers_of_a_node(dbc):
    _, db = dbc
    assert layout.node_bits(db) == 6 and layout.node_max(db) == 63
    assert layout.bases(db) == {"SensorJ1": 0x100, "Torque": 0x140, "Heartbeat": 0x700}
    assert layout.frame_id("Torque", 5, db) == 0x145
    assert layout.frame_id(0x701, 63, db) == 0x73F
    with pytest.raises(layout.LayoutError):
        layout.frame_id("Torque", 64, db)
    with pytest.raises(layout.LayoutError):
        layout.frame_id("Torque", 0, db)


def test_to_and_from_a_node():
    assert layout.to_node(0x101, 9, 6) == 0x109
    assert layout.from_node(0x109, 9, 6) == 0x101
    assert layout.from_node(0x109, 8, 6) is None  # another node's frame


def test_dbc_of_another_node_decodes_its_frames(dbc):
    path, _ = dbc
    db5 = cantools.database.load_string(layout.dbc_for_node(5, path))
    assert sorted(m.frame_id for m in db5.messages) == [0x105, 0x145, 0x705]
    assert db5.decode_message(0x145, bytes([0xFF, 0xFF, 0xFF, 0, 0, 0, 0, 0]))["TauA"] == -1


def test_header_has_every_base(dbc):
    _, db = dbc
    h = layout.render_header(db)
    assert "#define HAAC_CAN_NODE_BITS 6u" in h
    assert "#define HAAC_CAN_SENSOR_J1_BASE 0x100u" in h
    assert "#define HAAC_CAN_HEARTBEAT_BASE 0x700u" in h


def test_a_dbc_not_laid_out_per_node_is_refused(tmp_path):
    """An identifier whose node bits are not 1, or no NodeIdBits at all (the
    present haac.dbc), is refused with a message."""
    p = tmp_path / "bad.dbc"
    p.write_text(DBC.replace("BO_ 321 Torque", "BO_ 320 Torque"))
    with pytest.raises(layout.LayoutError, match="Torque"):
        layout.bases(cantools.database.load_file(str(p)))
    with pytest.raises(layout.LayoutError, match="NodeIdBits"):
        layout.node_bits()
