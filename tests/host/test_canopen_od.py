"""The CANopen object dictionary is defined once (firmware/proto/haac_od.toml):
the committed C tables, EDS and object reference are fresh, the EDS loads in
the canopen package's importer and says what the source says, and the
parameter objects agree with the DBC protocol's value tables."""

from pathlib import Path

import canopen
import pytest

from haac.proto import od as odmod
from haac.proto.codec import load_db

REPO = Path(__file__).resolve().parents[2]
OD = odmod.load()


def test_generated_files_are_up_to_date(tmp_path):
    """`make gen` output equals the committed files."""
    paths = odmod.generate(tmp_path / "gen", tmp_path / "haac_drive.eds", tmp_path / "canopen-od.md")
    committed = [odmod.GEN_DIR / "haac_od.h", odmod.GEN_DIR / "haac_od.c", odmod.EDS_PATH, odmod.DOC_PATH]
    for new, old in zip(paths, committed):
        assert new.read_text() == old.read_text(), f"{old.relative_to(REPO)} is stale: run `make gen`"


@pytest.mark.parametrize("node_id", [1, 42, 127])
def test_eds_loads_and_matches_the_source(node_id):
    eds = canopen.objectdictionary.import_od(str(odmod.EDS_PATH), node_id=node_id)
    seen = 0
    for obj in OD.objects:
        co = eds[obj.index]
        assert co.name == obj.name
        for e in obj.entries:
            var = co if obj.kind == "var" else co[e.sub]
            assert var.data_type == e.code, f"0x{e.index:04X}:{e.sub}"
            assert var.pdo_mappable == bool(e.pdo), f"0x{e.index:04X}:{e.sub}"
            assert ("w" in var.access_type) == ("w" in e.access), f"0x{e.index:04X}:{e.sub}"
            want = e.value if e.access == "const" or e.loc == "inline" else e.default
            if isinstance(want, tuple):
                want = node_id + want[1]
            if want is not None and e.type not in odmod.STRINGS:
                assert var.default == want, f"0x{e.index:04X}:{e.sub}: {var.default} != {want}"
            if e.min is not None:
                assert var.min == e.min
            if e.max is not None:
                assert var.max == e.max
            seen += 1
    assert seen == len(OD.entries)
    info = eds.device_information
    assert info.product_name == OD.device["product_name"]
    assert info.nr_of_RXPDO == 4 and info.nr_of_TXPDO == 4
    assert eds[0x1400][1].default == 0x200 + node_id  # $NODEID resolved by the importer


def test_mandatory_objects_and_402_set():
    """CiA 301 mandatory objects, and the CiA 402 objects of the issue."""
    have = {o.index for o in OD.objects}
    for index in (0x1000, 0x1001, 0x1018, 0x1017):  # 0x1017: heartbeat, as a node without guarding
        assert index in have
    for index in (0x6040, 0x6041, 0x6060, 0x6061, 0x6064, 0x606C, 0x6071, 0x6077, 0x603F, 0x6502,
                  0x1010, 0x1011, 0x1003, 0x1014, 0x1016, 0x1005, 0x1019):
        assert index in have, hex(index)
    for index in (0x6064, 0x606C, 0x6071, 0x6077, 0x607A, 0x6076):
        assert index + 0x800 in have, f"axis 2 of 0x{index:04X}"


def test_parameter_objects_follow_the_dbc_value_tables():
    db = load_db()
    param_ids = db.get_message_by_name("ParamSet").get_signal_by_name("ParamId").choices
    fields = db.get_message_by_name("TrajSet").get_signal_by_name("Field").choices
    by_index = {o.index: o for o in OD.objects}
    for pid, name in param_ids.items():
        assert by_index[0x2100 + pid].name == str(name)
    assert not [o for o in OD.objects if 0x2100 < o.index < 0x2200 and o.index - 0x2100 not in param_ids]
    for fid, name in fields.items():
        assert by_index[0x2200 + fid].name == f"Trajectory {name}"


def test_pdo_defaults_resolve():
    """Every default mapping names a mappable object of its direction, within 64 bits."""
    by_key = {(e.index, e.sub): e for e in OD.entries}
    for base, way in ((0x1600, "r"), (0x1A00, "t")):
        for i in range(4):
            entries = by_key_values = [e for e in OD.entries if e.index == base + i]
            n = by_key[(base + i, 0)].default
            bits = 0
            for e in by_key_values[1:n + 1]:
                index, sub, length = e.default >> 16, (e.default >> 8) & 0xFF, e.default & 0xFF
                target = by_key[(index, sub)]
                assert target.pdo == way and target.size * 8 == length, hex(e.default)
                bits += length
            assert bits <= 64
            assert len(entries) == 9


@pytest.mark.parametrize("bad, message", [
    ('index = 0x1017\nname = "x"\nc = "x"\ntype = "UNSIGNED99"\naccess = "rw"\ndefault = 0', "unknown type"),
    ('index = 0x2050\nname = "x"\nc = "x"\ntype = "UNSIGNED8"\naccess = "rw"\ndefault = 300', "does not fit"),
    ('index = 0x2050\nname = "x"\nc = "x"\ntype = "UNSIGNED8"\naccess = "ro"\npdo = "r"\ndefault = 0',
     "RPDO-mappable"),
    ('index = 0x6041\nname = "x"\nc = "y"\ntype = "UNSIGNED8"\naccess = "rw"\ndefault = 0', "defined twice"),
])
def test_bad_sources_are_refused(tmp_path, bad, message):
    src = odmod.OD_SOURCE.read_text() + "\n[[object]]\n" + bad + "\n"
    p = tmp_path / "od.toml"
    p.write_text(src)
    with pytest.raises(odmod.OdError, match=message):
        odmod.load(p)
