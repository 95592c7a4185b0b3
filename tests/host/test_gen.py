"""`make gen`: one command runs every generator, and a stale generated file fails here."""

import re
from pathlib import Path

from haac.proto import gen

REPO = Path(__file__).resolve().parents[2]


def test_every_generated_file_is_fresh():
    """What `make gen` would write is what is committed (every generator, in order)."""
    assert gen.stale() == [], "run `make gen`"


def test_a_hand_edited_generated_file_is_found(tmp_path):
    """The check compares every output: a generated file edited by hand (here the telemetry
    table, which `make proto` used to leave stale) is reported, and only it."""
    want = gen.expected()
    for rel, text in want.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    rel = "host/haac/proto/telemetry_table.py"
    (tmp_path / rel).write_text(want[rel].replace("DECIMATION_BUS_LOAD = 8", "DECIMATION_BUS_LOAD = 4"))
    assert gen.stale(tmp_path) == [rel]


def test_every_make_name_runs_every_generator():
    """make gen, and the older make proto, params, telemetry, od and protocol-doc, run haac.proto.gen
    (no target runs one generator alone and leaves the rest stale)."""
    mk = (REPO / "mk" / "proto.mk").read_text()
    assert re.search(r"^gen:\n\t\$\(Q\)\$\(VENV_PY\) -m haac\.proto\.gen$", mk, re.M)
    assert re.search(r"^proto params telemetry od trace protocol-doc: gen$", mk, re.M)
    makefiles = "".join(p.read_text() for p in [REPO / "Makefile", *(REPO / "mk").glob("*.mk")])
    runs = set(re.findall(r"-m (haac\.proto\.\w+)", makefiles))
    assert runs == {"haac.proto.gen"}, runs
