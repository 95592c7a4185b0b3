"""What the trace samples is made from the telemetry table and the dictionary (haac.proto.trace):
the generated C is fresh, every telemetry signal and RAM number of the dictionary resolves by its
names, the scales are the DBC's and the dictionary units', and unknown names are refused."""

import dataclasses
import re

import pytest

from haac.proto import od, telemetry, trace


def test_generated_files_are_fresh(tmp_path):
    """`make trace` output equals the committed files."""
    for new in trace.generate(tmp_path):
        old = trace.GEN_DIR / new.name
        assert new.read_text() == old.read_text(), f"{old.name} is stale: run `make trace`"


def test_telemetry_signals_are_sources_in_table_order():
    signals = [s.name for fr in telemetry.load().frames for s in fr.signals]
    for k, name in enumerate(signals, start=1):
        src = trace.resolve(name)
        assert src.id == k and src.name == name
    assert trace.resolve("TelemS.S1") == trace.resolve("S1")
    assert trace.resolve("S1").type == "f32" and trace.resolve("Seq").type == "u32"


def test_dictionary_objects_by_number_and_name():
    q1 = trace.resolve("0x6064")
    assert q1 == trace.resolve("position_actual1") == trace.resolve("0x6064.0")
    assert q1.id == 0x606400 and q1.type == "i32" and q1.scale == 2.0 ** -16 and q1.unit == "rad"
    tau2 = trace.resolve("torque_demand.2")
    assert tau2.id == 0x231002 and tau2.scale == 2.0 ** -8 and tau2.unit == "N m"
    assert trace.resolve("drive_status.state").id == 0x200401
    assert trace.resolve("k").id == trace.STEP_K
    n_ram = sum(1 for e in od.load().entries if e.loc == "ram" and e.type not in od.STRINGS and e.size <= 4)
    assert sum(1 for s in trace.sources().values() if 0x100 <= s.id < trace.STEP_K) == n_ram


@pytest.mark.parametrize("name", ["S9", "0x1008", "0x2100.1", "bogus", "0x6064.3", ""])
def test_unknown_names_are_refused(name):
    """Strings (0x1008), application objects (the parameters) and missing ones are no sources."""
    with pytest.raises(trace.UnknownSource, match="unknown channel"):
        trace.resolve(name)


# ---- the dictionary objects that take the step's result (gen/haac_od_telem.h) ----

def _without_source(d, index):
    objs = [dataclasses.replace(o, source=None) if o.index == index else o for o in d.objects]
    return dataclasses.replace(d, objects=objs)


def test_every_result_signal_of_a_frame_has_its_object():
    """The telemetry's result fields each have the object that carries them on CANopen."""
    t, d = telemetry.load(), od.load()
    taken = {fld for _, fld, _ in trace.od_sources(t, d)}
    used = {s.field for fr in t.frames if fr.canopen for s in fr.signals if s.source == "result"}
    assert used and used <= taken
    assert "drive_canopen.c" in trace.render_od_telem(t, d)


def test_a_result_signal_without_its_object_is_refused():
    """An object that forgets its source (the drive would never write it) is a `make gen` error
    naming the signal, the field and both tables' way out."""
    t = telemetry.load()
    with pytest.raises(telemetry.TelemetryError) as e:
        trace.od_sources(t, _without_source(od.load(), 0x2322))
    msg = str(e.value)
    assert "TelemKappa2.Kappa2_1 takes result.kappa2" in msg and 'source = "result.kappa2"' in msg, msg
    assert "canopen = false" in msg


def test_a_frame_without_canopen_needs_no_object():
    t = telemetry.load()
    frames = tuple(dataclasses.replace(fr, canopen=False) if fr.message == "TelemKappa2" else fr for fr in t.frames)
    srcs = trace.od_sources(dataclasses.replace(t, frames=frames), _without_source(od.load(), 0x2322))
    assert "kappa2" not in {fld for _, fld, _ in srcs}


@pytest.mark.parametrize("source, message", [
    ("result.torque_nm", "not a field of haac_telemetry.toml's [result]"),
    ("result.p_hat", "result.p_hat has 4 elements (HAAC_MAX_PARAMS), the object 2"),
])
def test_a_bad_source_is_refused(source, message):
    d = od.load()
    objs = [dataclasses.replace(o, source=source) if o.index == 0x2320 else o for o in d.objects]
    with pytest.raises(telemetry.TelemetryError, match=re.escape(message)):
        trace.od_sources(telemetry.load(), dataclasses.replace(d, objects=objs))


def test_a_source_on_a_writable_object_is_refused(tmp_path):
    old = 'source = "result.s"\nlength = "joints"\ntype = "REAL32"\naccess = "ro"'
    text = od.OD_SOURCE.read_text()
    assert old in text
    p = tmp_path / "od.toml"
    p.write_text(text.replace(old, old[:-4] + '"rw"', 1))
    with pytest.raises(od.OdError, match="an object with a source is one read-only var or array in RAM"):
        od.load(p)
