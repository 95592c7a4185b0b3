"""The object dictionary swept as CiA's tool sweeps it: every object read, every writable
sub-index written at its limits and one past them. The case list is made from the dictionary's
source (firmware/proto/haac_od.toml, through haac.proto.od, the generator of the EDS and of the
firmware's tables), never typed here.

Limits are the dictionary's min/max where it gives them, else the data type's range (a string's
capacity). Out of range: the CiA abort (0x06090031 high, 0x06090032 low, 0x06090030; a string
0x06070012) and the value unchanged. At a limit: accepted and read back the same, except where the
owner checks writes (``hook``): its domain is narrower than the type's (COB-IDs, transmission
types, mapping entries, parameters), so a refusal with a CiA value/state abort is also right and
is reported in the case's detail; the value read before is then written back and must be taken."""

from __future__ import annotations

import math
import struct

import pytest

from cohelp import abort_code
from haac.proto import od as od_source

pytestmark = pytest.mark.area("EDS/OD")

DICT = od_source.load()
OBJECTS = [o for o in DICT.objects]
WRITABLE = [o for o in OBJECTS if any(e.access in ("rw", "wo") and e.type != "DOMAIN" for e in o.entries)]

ABORT_WRITE_ONLY = 0x06010001
ABORT_NO_DATA = 0x08000024
ABORT_LEN_HIGH = 0x06070012
VALUE_HIGH = {0x06090031, 0x06090030}
VALUE_LOW = {0x06090032, 0x06090030}
# what an owner's check may answer to a value of the type's range outside its own domain
HOOK_REFUSALS = {0x06090030, 0x06090031, 0x06090032, 0x06090036, 0x06010000, 0x06040041, 0x06040042,
                 0x06040043, 0x08000020, 0x08000021, 0x08000022}
FLT_MAX = 3.4028234663852886e38
INT_FMT = {1: "b", 2: "h", 4: "i"}


def type_range(t: str) -> tuple[float, float]:
    """The range of a numeric CiA 301 data type."""
    if t == "REAL32":
        return -FLT_MAX, FLT_MAX
    bits = 8 * od_source.TYPES[t][1]
    if t in od_source.SIGNED:
        return -(1 << (bits - 1)), (1 << (bits - 1)) - 1
    return 0, (1 << bits) - 1


def encode(t: str, v) -> bytes:
    """v in the type's little-endian encoding."""
    if t == "REAL32":
        return struct.pack("<f", v)
    n = od_source.TYPES[t][1]
    return int(v).to_bytes(n, "little", signed=t in od_source.SIGNED)


def decode(t: str, b: bytes):
    """The value of the type's bytes."""
    if t == "REAL32":
        return struct.unpack("<f", b)[0]
    return int.from_bytes(b, "little", signed=t in od_source.SIGNED)


def _id(o) -> str:
    return f"0x{o.index:04X} {o.name}"


@pytest.mark.guest
@pytest.mark.parametrize("obj", OBJECTS, ids=_id)
def test_object_read(shared_target, obj, case):
    """Every sub-index of the object read by SDO upload: a constant gives the dictionary's value,
    a number as many bytes as its type, a string at most its capacity, a DOMAIN its bytes or, while it
    has none (no record stored), 0x08000024; a write-only one is refused with 0x06010001."""
    sdo = shared_target.node.sdo
    got = []
    for e in obj.entries:
        if e.access == "wo":
            code = abort_code(lambda: sdo.upload(e.index, e.sub))
            assert code == ABORT_WRITE_ONLY, f"sub {e.sub} (wo): 0x{code or 0:08X}"
            got.append(f"{e.sub}: wo")
            continue
        if e.type == "DOMAIN":
            code = abort_code(lambda: sdo.upload(e.index, e.sub))
            assert code in (None, ABORT_NO_DATA), f"sub {e.sub} (DOMAIN): 0x{code or 0:08X}"
            got.append(f"{e.sub}: DOMAIN, " + ("read" if code is None else "no data (0x08000024)"))
            continue
        data = sdo.upload(e.index, e.sub)
        size = od_source.TYPES[e.type][1]
        if e.type in od_source.STRINGS:
            assert len(data) <= max(e.size, len(e.value or "")), f"sub {e.sub}: {len(data)} bytes"
        else:
            assert len(data) == size, f"sub {e.sub}: {len(data)} bytes, the type has {size}"
        if e.access == "const" and e.value is not None:
            want = e.value.encode() if isinstance(e.value, str) else encode(e.type, e.value)
            assert data == want, f"sub {e.sub}: {data!r}, the dictionary says {want!r}"
        got.append(f"{e.sub}: {len(data)} B")
    case.detail(", ".join(got))


def _limits(e):
    """(in-range values, [(out-of-range value, allowed aborts)]) of an entry."""
    if e.type in od_source.STRINGS:
        return [b"x" * e.size], [(b"x" * (e.size + 1), {ABORT_LEN_HIGH})]
    tlo, thi = type_range(e.type)
    lo = e.min if e.min is not None else tlo
    hi = e.max if e.max is not None else thi
    out = []
    if e.min is not None and e.min - 1 >= tlo:
        out.append((e.min - 1, VALUE_LOW))
    if e.max is not None and e.max + 1 <= thi:
        out.append((e.max + 1, VALUE_HIGH))
    return sorted({lo, hi}), out


def _same(t, a, b) -> bool:
    if t == "REAL32":
        return a == b or (math.isnan(a) and math.isnan(b))
    return a == b


@pytest.mark.parametrize("obj", WRITABLE, ids=_id)
def test_object_limits(shared_target, obj, case):
    """Every writable sub-index of the object written at its limits (accepted and read back;
    where the owner checks, refused with a CiA value/state abort instead) and one past each limit
    the dictionary gives (refused with 0x06090031/0x06090032/0x06090030, a string one byte over
    its capacity with 0x06070012; the value read is unchanged); the value read before is written
    back at the end and taken."""
    sdo = shared_target.node.sdo
    report = []
    for e in obj.entries:
        if e.access not in ("rw", "wo") or e.type == "DOMAIN":
            continue
        string = e.type in od_source.STRINGS
        before = sdo.upload(e.index, e.sub) if e.access == "rw" else None
        inside, outside = _limits(e)
        for v in inside:
            data = v if string else encode(e.type, v)
            code = abort_code(lambda: sdo.download(e.index, e.sub, data))
            shown = v if string else (f"{v:g}" if e.type == "REAL32" else v)
            if code is None:
                if e.access == "rw":
                    back = sdo.upload(e.index, e.sub)
                    want = data if string else decode(e.type, data)
                    if 0x1800 <= e.index < 0x1A00 and e.sub == 1:
                        want |= 0x40000000  # a TPDO's COB-ID says no RTR whatever is written (defect 13)
                    ok = back == want if string else _same(e.type, decode(e.type, back), want)
                    assert ok, f"sub {e.sub}: {shown} accepted, reads back {back!r}"
                report.append(f"{e.sub}={shown!s:.12}: ok")
            else:
                assert e.hook and code in HOOK_REFUSALS, f"sub {e.sub}: {shown} refused with 0x{code:08X}"
                report.append(f"{e.sub}={shown!s:.12}: 0x{code:08X}")
        for v, allowed in outside:
            data = v if string else encode(e.type, v)
            pre = sdo.upload(e.index, e.sub) if e.access == "rw" else None
            code = abort_code(lambda: sdo.download(e.index, e.sub, data))
            assert code in allowed, f"sub {e.sub}: {v!s:.12} out of range answered 0x{code or 0:08X}"
            if pre is not None:
                assert sdo.upload(e.index, e.sub) == pre, f"sub {e.sub}: changed by a refused write"
            report.append(f"{e.sub}={v!s:.12}: 0x{code:08X}")
        if before is not None and sdo.upload(e.index, e.sub) != before:
            code = abort_code(lambda: sdo.download(e.index, e.sub, before))
            assert code is None, f"sub {e.sub}: the value read before, written back, refused 0x{code:08X}"
    case.detail(", ".join(report))
