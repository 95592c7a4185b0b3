"""What the trace samples is made from the telemetry table and the dictionary (haac.proto.trace):
the generated C is fresh, every telemetry signal and RAM number of the dictionary resolves by its
names, the scales are the DBC's and the dictionary units', and unknown names are refused."""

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
