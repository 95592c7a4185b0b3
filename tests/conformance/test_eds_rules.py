"""The EDS against the rules of CiA 306 (v1.3) and CiA 301, and against what the image does:
the object lists and their counts, object types of the communication records, data types,
PDOMapping, AccessType, sub-object counts, $NODEID defaults (the pre-defined connection set),
limits, [DeviceInfo] (PDO counts, bit rates, LSS, granularity) and [Comments]. The rules are
read from the file itself (not through the generator, and not only through canopen's import);
the bit rates and LSS are checked against the in-process drive's own answers."""

from __future__ import annotations

import configparser
import re
import time
import uuid
from pathlib import Path

import can
import canopen
import pytest
from canopen import lss as cl

pytestmark = pytest.mark.area("EDS/OD")

EDS = Path(__file__).resolve().parents[2] / "firmware" / "proto" / "haac_drive.eds"

# CiA 306 table 1 / CiA 301 table 44: the static data types a device may declare, their sizes (bits)
SIZES = {0x0001: 1, 0x0002: 8, 0x0003: 16, 0x0004: 32, 0x0005: 8, 0x0006: 16, 0x0007: 32, 0x0008: 32,
         0x0009: None, 0x000A: None, 0x000B: None, 0x000F: None, 0x0010: 24, 0x0011: 64, 0x0012: 40,
         0x0013: 48, 0x0014: 56, 0x0015: 64, 0x0016: 24, 0x0018: 40, 0x0019: 48, 0x001A: 56, 0x001B: 64}
SIGNED = {0x0002, 0x0003, 0x0004, 0x0010, 0x0012, 0x0013, 0x0014, 0x0015}
ACCESS = {"ro", "wo", "rw", "rwr", "rww", "const"}
# CiA 301: the communication objects that are RECORDs (0x9) and ARRAYs (0x8)
RECORDS = [(0x1018, 0x1018), (0x1200, 0x12FF), (0x1400, 0x15FF), (0x1600, 0x17FF), (0x1800, 0x19FF),
           (0x1A00, 0x1BFF)]
ARRAYS = [0x1003, 0x1010, 0x1011, 0x1016]
# CiA 305 bit timing table index of each rate (kbit/s)
LSS_TABLE = {1000: 0, 800: 1, 500: 2, 250: 3, 125: 4, 50: 6, 20: 7, 10: 8}


def load(path: Path = EDS) -> configparser.ConfigParser:
    cp = configparser.ConfigParser(interpolation=None, strict=True)
    cp.optionxform = str  # keys as written
    cp.read_string(path.read_text())
    return cp


def num(text: str, node_id: int | None = None) -> int:
    """A number of the EDS (decimal, 0x hex, leading 0 octal; $NODEID+ with node_id)."""
    t = text.strip()
    if t.upper().startswith("$NODEID"):
        assert node_id is not None, f"{t}: $NODEID where it is not allowed"
        rest = t[len("$NODEID"):].strip()
        assert rest.startswith("+"), t
        return node_id + num(rest[1:])
    if t.lower().startswith("0x"):
        return int(t, 16)
    if len(t) > 1 and t.startswith("0") and t.isdigit():
        return int(t, 8)
    return int(t)


def objects(cp) -> dict[int, str]:
    """Index -> section name of every object section ([XXXX], not the sub-objects)."""
    return {int(s, 16): s for s in cp.sections() if re.fullmatch(r"[0-9A-Fa-f]{4}", s)}


def variables(cp):
    """(section, index, sub) of every VAR: the object sections of type 0x7 and every sub-object."""
    for s in cp.sections():
        m = re.fullmatch(r"([0-9A-Fa-f]{4})(?:sub([0-9A-Fa-f]{1,2}))?", s)
        if m and (m.group(2) is not None or num(cp[s].get("ObjectType", "0x7")) == 0x7):
            yield s, int(m.group(1), 16), int(m.group(2), 16) if m.group(2) else 0


def test_object_lists_and_counts():
    """[MandatoryObjects], [OptionalObjects], [ManufacturerObjects]: SupportedObjects is the count
    of entries 1..n, every entry has its section and every object section is in exactly one list;
    the mandatory ones are 0x1000, 0x1001, 0x1018; optional ones are 0x1000-0x1FFF and 0x6000-
    0x9FFF, manufacturer ones 0x2000-0x5FFF."""
    cp = load()
    listed: dict[int, str] = {}
    for title in ("MandatoryObjects", "OptionalObjects", "ManufacturerObjects"):
        sec = cp[title]
        n = num(sec["SupportedObjects"])
        keys = [k for k in sec if k != "SupportedObjects"]
        assert sorted(keys, key=int) == [str(i) for i in range(1, n + 1)], title
        for k in keys:
            idx = num(sec[k])
            assert idx not in listed, f"0x{idx:04X} in {listed.get(idx)} and {title}"
            listed[idx] = title
    assert set(listed) == set(objects(load())), "object sections and the lists differ"
    assert {i for i, t in listed.items() if t == "MandatoryObjects"} == {0x1000, 0x1001, 0x1018}
    for i, t in listed.items():
        if t == "OptionalObjects":
            assert 0x1000 <= i <= 0x1FFF or 0x6000 <= i <= 0x9FFF, hex(i)
        if t == "ManufacturerObjects":
            assert 0x2000 <= i <= 0x5FFF, hex(i)


def test_object_types_of_the_communication_records():
    """0x1018, the SDO parameters, the PDO communication and mapping parameters are RECORDs
    (ObjectType=0x9), 0x1003, 0x1010, 0x1011, 0x1016 ARRAYs (0x8); every RECORD/ARRAY has
    SubNumber sub-objects [XXXXsubN], sub 0 UNSIGNED8 whose default (the highest sub-index)
    names an existing sub-object."""
    cp = load()
    objs = objects(cp)
    for idx, name in objs.items():
        ot = num(cp[name]["ObjectType"])
        if any(lo <= idx <= hi for lo, hi in RECORDS):
            assert ot == 0x9, f"0x{idx:04X} ObjectType 0x{ot:X}, CiA 301 has a RECORD"
        if idx in ARRAYS:
            assert ot == 0x8, f"0x{idx:04X} ObjectType 0x{ot:X}, CiA 301 has an ARRAY"
        subs = [s for s in cp.sections() if s.lower().startswith(name.lower() + "sub")]
        if ot in (0x8, 0x9):
            assert num(cp[name]["SubNumber"]) == len(subs), f"0x{idx:04X} SubNumber"
            sub0 = cp[f"{name}sub0"]
            assert num(sub0["DataType"]) == 0x0005, f"0x{idx:04X} sub 0 is UNSIGNED8"
            highest = num(sub0.get("DefaultValue", "0"))
            assert f"{name}sub{highest:X}".lower() in {s.lower() for s in subs} or highest == 0, hex(idx)
        else:
            assert ot == 0x7 and not subs and "SubNumber" not in cp[name], f"0x{idx:04X} a VAR has no sub-objects"


def test_data_types_access_and_pdo_mapping():
    """Every VAR: a static data type of CiA 306, an AccessType of CiA 306, PDOMapping 0 or 1, and 1
    only for a basic type of at most 64 bits that is readable (TPDO) or writable (RPDO); a DOMAIN
    has no DefaultValue; a default and the limits fit the type, the default is within the limits."""
    cp = load()
    n = 0
    for s, idx, sub in variables(cp):
        sec = cp[s]
        dt = num(sec["DataType"])
        assert dt in SIZES, f"[{s}] DataType 0x{dt:04X}"
        acc = sec["AccessType"].lower()
        assert acc in ACCESS, f"[{s}] AccessType {acc}"
        pm = num(sec.get("PDOMapping", "0"))
        assert pm in (0, 1), f"[{s}] PDOMapping {pm}"
        if pm:
            assert SIZES[dt] is not None and acc != "const", f"[{s}] mappable {acc} of type 0x{dt:04X}"
        if dt == 0x000F:
            assert "DefaultValue" not in sec and pm == 0, f"[{s}] a DOMAIN"
        bits = SIZES[dt]
        if bits is None or dt == 0x0001:
            continue
        lo_t, hi_t = (-(1 << (bits - 1)), (1 << (bits - 1)) - 1) if dt in SIGNED else (0, (1 << bits) - 1)
        if dt in (0x0008, 0x0011):
            continue  # REAL32/64
        nodeid = "$NODEID" in sec.get("DefaultValue", "").upper()
        values = {k: num(sec[k], 1 if nodeid else None) for k in ("DefaultValue", "LowLimit", "HighLimit")
                  if k in sec and sec[k].strip() != ""}
        for k, v in values.items():
            if dt in SIGNED and v > hi_t and v < (1 << bits):
                v -= 1 << bits  # written as the two's complement
                values[k] = v
            assert lo_t <= v <= hi_t, f"[{s}] {k} {v} outside the type"
        if "DefaultValue" in values:
            assert values.get("LowLimit", lo_t) <= values["DefaultValue"] <= values.get("HighLimit", hi_t), s
        n += 1
    assert n > 100


def test_nodeid_defaults_are_the_predefined_connection_set():
    """$NODEID appears only in the defaults of the node-ID and the COB-IDs: EMCY 0x1014 =
    $NODEID+0x80, SDO server 0x1200 sub 1/2 = $NODEID+0x600/0x580, RPDO n and TPDO n (n = 1..4)
    sub 1 = $NODEID + 0x200/0x180 + 0x100 (n-1), bit 31 (not valid) only on PDOs 3 and 4, bit 30
    (no RTR) on every TPDO; for every
    node-ID 1..127 each is a valid 11-bit identifier."""
    cp = load()
    found = {}
    for s in cp.sections():
        v = cp[s].get("DefaultValue", "")
        assert "$NODEID" not in cp[s].get("LowLimit", "").upper() + cp[s].get("HighLimit", "").upper(), s
        if "$NODEID" in v.upper():
            found[s.lower()] = num(v, 0)
    want = {"1014": 0x80, "1200sub1": 0x600, "1200sub2": 0x580, "2000": 0}
    for n in range(1, 5):
        invalid = 0x80000000 if n > 2 else 0
        want[f"{0x1400 + n - 1:04x}sub1"] = invalid + 0x200 + 0x100 * (n - 1)
        no_rtr = 0x40000000  # bit 30: TPDOs are not served by remote frames (issue 22 defect 13)
        want[f"{0x1800 + n - 1:04x}sub1"] = invalid + no_rtr + 0x180 + 0x100 * (n - 1)
    assert found == want
    for s, base in found.items():
        for node in (1, 127):
            assert (base & 0x7FF) + node <= 0x7FF and ((base + node) & 0x7FF) >= node, s


def test_device_info_counts_and_comments():
    """[DeviceInfo]: NrOfRXPDO/NrOfTXPDO are the PDO communication objects 0x1400-/0x1800- present
    (each with its mapping object); every BaudRate_* of CiA 306 is there as 0 or 1; Granularity 8
    (the stack maps whole bytes) and the boolean keys 0 or 1;
    [Comments] Lines is the count of LineN; they say block transfer and LSS."""
    cp = load()
    di = cp["DeviceInfo"]
    idx = set(objects(cp))
    rx = [i for i in idx if 0x1400 <= i <= 0x15FF]
    tx = [i for i in idx if 0x1800 <= i <= 0x19FF]
    assert all(i + 0x200 in idx for i in rx + tx)
    assert num(di["NrOfRXPDO"]) == len(rx) and num(di["NrOfTXPDO"]) == len(tx)
    for r in LSS_TABLE:
        assert di[f"BaudRate_{r}"] in ("0", "1"), r
    for k in ("SimpleBootUpMaster", "SimpleBootUpSlave", "DynamicChannelsSupported", "GroupMessaging",
              "LSS_Supported"):
        assert di[k] in ("0", "1"), k
    assert num(di["Granularity"]) == 8
    com = cp["Comments"]
    lines = num(com["Lines"])
    assert sorted(k for k in com if k != "Lines") == sorted(f"Line{i}" for i in range(1, lines + 1))
    text = " ".join(com[f"Line{i}"] for i in range(1, lines + 1))
    assert "block transfer" in text and "LSS" in text


def test_canopen_imports_every_object():
    """canopen's EDS import gives every object and sub-object of the file, with its data type."""
    cp = load()
    od = canopen.import_od(str(EDS), 1)
    for s, idx, sub in variables(cp):
        var = od[idx] if (idx in od and isinstance(od[idx], canopen.objectdictionary.ODVariable)) else od[idx][sub]
        assert var.data_type == num(cp[s]["DataType"]), s


def test_bit_rates_and_lss_are_what_the_drive_does(tmp_path, case):
    """BaudRate_*=1 are exactly the rates the drive takes: LSS configure bit timing with each
    index of CiA 305's table is answered 0 (taken) for those and 1 for every other, and so is an
    SDO write of 0x2005 (kbit/s); LSS_Supported=1 and the drive answers LSS; the image's 1 Mbit/s
    default is one of them."""
    cp = load()
    di = cp["DeviceInfo"]
    claimed = {r for r in LSS_TABLE if di[f"BaudRate_{r}"] == "1"}
    from haac.drive.silbus import SilNode

    channel = f"eds-{uuid.uuid4().hex}"
    drive = SilNode(can.Bus(interface="virtual", channel=channel), protocol="canopen", node_id=1,
                    store=tmp_path / "drive.store")
    net = canopen.Network()
    net.connect(interface="virtual", channel=channel)
    try:
        drive.start()
        time.sleep(0.1)
        node = net.add_node(canopen.RemoteNode(1, str(EDS)))
        net.lss.RESPONSE_TIMEOUT = 0.2
        net.lss.send_switch_state_global(net.lss.CONFIGURATION_STATE)
        assert (di["LSS_Supported"] == "1") == (_answers(lambda: net.lss.inquire_node_id()) == 1)
        taken = set()
        for rate, index in LSS_TABLE.items():
            try:
                net.lss.configure_bit_timing(index)
                taken.add(rate)
            except cl.LssError as e:
                assert "LSS Error: 1" in str(e), (rate, e)
        net.lss.send_switch_state_global(net.lss.WAITING_STATE)
        by_sdo = set()
        for rate in LSS_TABLE:
            try:
                node.sdo[0x2005].raw = rate
                by_sdo.add(rate)
            except canopen.SdoAbortedError:
                pass
        case.detail(f"EDS {sorted(claimed)}, LSS takes {sorted(taken)}, 0x2005 takes {sorted(by_sdo)}")
        assert claimed == taken == by_sdo
        assert num(cp["2005"]["DefaultValue"]) in claimed
    finally:
        net.disconnect()
        drive.close()


def bxcan_timing(pclk1_hz: int, bps: int) -> tuple[int, int] | None:
    """(BRP, time quanta) of an exact bxCAN bit timing as the MCU's driver chooses one (8..25 tq,
    BS1 <= 16, 1 <= BS2 <= 8; docs/mcu.md), None without one."""
    for brp in range(1, 1025):
        if pclk1_hz % (brp * bps) == 0 and 8 <= pclk1_hz // (brp * bps) <= 25:
            ntq = pclk1_hz // (brp * bps)
            bs1 = min(16, (ntq * 875 + 500) // 1000 - 1)
            if 1 <= ntq - 1 - bs1 <= 8:
                return brp, ntq
    return None


def test_bit_rates_have_a_bit_timing_on_the_mcus(case):
    """Every BaudRate_*=1 has an exact bit timing on the MCU images' CAN clocks (pclk1 42 MHz on the
    F405, 30 MHz on the F205) by the driver's rule; the rates without one are not claimed."""
    di = load()["DeviceInfo"]
    claimed = {r for r in LSS_TABLE if di[f"BaudRate_{r}"] == "1"}
    possible = {r for r in LSS_TABLE if r >= 125 and all(bxcan_timing(p, r * 1000) for p in (42_000_000, 30_000_000))}
    case.detail(f"EDS {sorted(claimed)}, exact on both MCUs {sorted(possible)}")
    assert claimed <= possible and 1000 in claimed


def _answers(fn):
    try:
        return fn()
    except cl.LssError:
        return None
