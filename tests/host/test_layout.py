"""The DBC protocol's identifiers per node (haac.proto.layout): base + node x
NodeIdStride from haac.dbc, node 1 being the identifiers the drive has always
had, every identifier of every node distinct; the generated C header fresh."""

import cantools
import pytest

from haac.proto import frames
from haac.proto import layout
from haac.proto.codec import DBC_PATH, load_db

DBC = '''VERSION ""

NS_ :

BS_:

BU_: Drive Host

BO_ 256 SensorJ1: 8 Host
 SG_ Q : 0|32@1- (1,0) [0|0] "" Drive

BO_ 272 Torque: 8 Drive
 SG_ TauA : 0|24@1- (1,0) [0|0] "" Host

BO_ 1793 Heartbeat: 8 Drive
 SG_ State : 0|8@1+ (1,0) [0|0] "" Host

BA_DEF_ "NodeIdStride" INT 1 2047;
BA_DEF_ "NodeIdMax" INT 1 127;
BA_DEF_DEF_ "NodeIdStride" 8;
BA_DEF_DEF_ "NodeIdMax" 4;
BA_ "NodeIdStride" 8;
BA_ "NodeIdMax" 4;
'''


def test_haac_dbc_layout():
    db = load_db()
    assert layout.node_stride(db) == 0x2C and layout.node_max(db) == 5
    b = layout.bases(db)  # raises on any collision or an id past 0x7FF
    assert b["Torque"] == 0x110 - 0x2C
    ids = [layout.frame_id(m.name, n, db) for m in db.messages for n in range(1, 6)
           if not layout.node_independent(m)] + list(layout.independent_ids(db).values())
    assert len(set(ids)) == len(ids) and max(ids) <= 0x7FF


def test_node_1_keeps_the_identifiers_of_the_drive():
    """Node 1's identifiers are haac.dbc's, which recorded logs and the
    host's hot path (haac.proto.frames) use."""
    db = load_db()
    for name, fid in [("SensorJ1", frames.SENSOR_IDS[0]), ("SensorJ2", frames.SENSOR_IDS[1]),
                      ("Torque", frames.TORQUE_ID), ("Heartbeat", frames.HEARTBEAT_ID),
                      ("DriveFault", frames.DRIVE_FAULT_ID), ("Command", frames.COMMAND_ID), ("Ack", frames.ACK_ID)]:
        assert layout.frame_id(name, 1, db) == fid == db.get_message_by_name(name).frame_id


def test_identifiers_of_other_nodes():
    db = load_db()
    assert layout.frame_id("Torque", 2, db) == 0x13C
    assert layout.frame_id("Heartbeat", 5, db) == 0x701 + 4 * 0x2C
    assert layout.frame_id(0x200, 3, db) == 0x258
    for bad in (0, 6):
        with pytest.raises(layout.LayoutError, match="outside 1..5"):
            layout.frame_id("Torque", bad, db)
    own, others = layout.node_maps(2, db)
    assert own[0x13C] == 0x110 and 0x110 in others and 0x13C not in others


def test_receive_blocks_stay_aligned():
    """The stride keeps each receive block aligned, so an MCU filters the
    sensor pair and Command..ParamGet of any node with one mask each."""
    db = load_db()
    for n in range(1, layout.node_max(db) + 1):
        assert layout.frame_id("SensorJ1", n, db) % 2 == 0
        assert layout.frame_id("Command", n, db) % 4 == 0


def test_dbc_of_another_node_decodes_its_frames():
    db3 = cantools.database.load_string(layout.dbc_for_node(3, DBC_PATH))
    assert db3.get_message_by_name("Torque").frame_id == 0x110 + 2 * 0x2C
    data = bytes([0x00, 0x01, 0, 0, 0, 0, 7, 0])
    assert db3.decode_message(0x168, data)["Tau1"] == 1.0


def test_generated_header_is_fresh():
    assert layout.LAYOUT_H.read_text() == layout.render_header(), "run `make gen`"
    h = layout.render_header()
    assert "#define HAAC_CAN_NODE_STRIDE 0x2Cu" in h and "#define HAAC_CAN_NODE_MAX 5u" in h


def test_a_layout_with_colliding_identifiers_is_refused(tmp_path):
    """Stride 8 puts node 3's SensorJ1 on node 1's Torque (0x110)."""
    p = tmp_path / "bad.dbc"
    p.write_text(DBC)
    with pytest.raises(layout.LayoutError, match="share 0x110"):
        layout.bases(cantools.database.load_file(str(p)))
    p.write_text(DBC.replace("BA_ \"NodeIdStride\" 8;\n", "").replace("BA_DEF_DEF_ \"NodeIdStride\" 8;\n", "")
                 .replace("BA_DEF_ \"NodeIdStride\" INT 1 2047;\n", ""))
    with pytest.raises(layout.LayoutError, match="NodeIdStride"):
        layout.node_stride(cantools.database.load_file(str(p)))


def test_the_group_data_has_one_identifier_for_every_node():
    """UpdateGroupData (NodeIndependent = 1 in haac.dbc) is 0x7F0 on every node: not offset by the
    stride anywhere the identifiers are computed (frame_id, node_maps, the node DBC, the C header)."""
    db = load_db()
    m = db.get_message_by_name("UpdateGroupData")
    assert layout.node_independent(m) and not layout.node_independent(db.get_message_by_name("UpdateData"))
    assert {layout.frame_id("UpdateGroupData", n, db) for n in range(1, 6)} == {0x7F0}
    assert layout.independent_ids(db) == {"UpdateGroupData": 0x7F0} and "UpdateGroupData" not in layout.bases(db)
    for n in range(1, 6):
        own, others = layout.node_maps(n, db)
        assert own[0x7F0] == 0x7F0 and 0x7F0 not in others  # no drive drops it as another node's
    db3 = cantools.database.load_string(layout.dbc_for_node(3, DBC_PATH))
    assert db3.get_message_by_name("UpdateGroupData").frame_id == 0x7F0
    h = layout.render_header(db)
    assert "#define HAAC_CAN_INDEPENDENT_IDS {0x7F0u}" in h
    ids = h.split("#define HAAC_CAN_MESSAGE_IDS {")[1].split("}")[0]
    assert "0x7F0u" not in ids and "case 0x7F0u" not in h  # the drop list and haac_can_node_of skip it
    assert frames.UPDATE_GROUP_DATA_ID == 0x7F0


def test_a_node_independent_identifier_that_collides_is_refused(tmp_path):
    """A node-independent identifier on one of any node's is refused, and a node-offset applied to
    it (the attribute dropped) would move it: node 2's differs from node 1's."""
    group = ('BO_ 324 Group: 8 Host\n SG_ Seq : 0|8@1+ (1,0) [0|0] "" Drive\n\n')
    attrs = 'BA_DEF_ BO_ "NodeIndependent" INT 0 1;\nBA_DEF_DEF_ "NodeIndependent" 0;\n'
    text = DBC.replace("BO_ 1793", group + "BO_ 1793").replace('BA_ "NodeIdMax" 4;\n', 'BA_ "NodeIdMax" 4;\n' + attrs)
    p = tmp_path / "g.dbc"
    # 0x144 is node 3's Torque (0x110 + 2 * 0x1A) with stride 0x1A
    p.write_text(text.replace('BA_ "NodeIdStride" 8;', 'BA_ "NodeIdStride" 26;') + 'BA_ "NodeIndependent" BO_ 324 1;\n')
    with pytest.raises(layout.LayoutError, match=r"Group \(every node's\) and Torque of node 3 share 0x144"):
        layout.bases(cantools.database.load_file(str(p)))
    p.write_text(text.replace('BA_ "NodeIdStride" 8;', 'BA_ "NodeIdStride" 26;').replace("BO_ 324", "BO_ 2032")
                 + 'BA_ "NodeIndependent" BO_ 2032 1;\n')
    db = cantools.database.load_file(str(p))
    assert layout.bases(db) and layout.frame_id("Group", 4, db) == 0x7F0
    p.write_text(text.replace('BA_ "NodeIdStride" 8;', 'BA_ "NodeIdStride" 26;').replace("BO_ 324", "BO_ 2032"))
    db = cantools.database.load_file(str(p))  # without the attribute it is offset like any other
    assert layout.frame_id("Group", 2, db) == 0x7F0 + 26
    with pytest.raises(layout.LayoutError, match="not an 11-bit identifier"):
        layout.bases(db)
