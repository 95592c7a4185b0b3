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


def test_a_generator_command_line_refuses_bad_arguments_and_input(tmp_path, capsys):
    """Each generator's `python -m` line (one helper): a wrong argument count prints its usage, exit
    2; an error of its input is one line naming the input, exit 1; the files written are listed."""
    from haac.proto.files import generator_main

    class InputError(Exception):
        pass

    def bad() -> list[Path]:
        raise InputError("row 3: no name")

    def good(name: str) -> list[Path]:
        (tmp_path / name).write_text("x")
        return [tmp_path / name]

    assert generator_main(["x"], "gen NAME", good, nargs=(0,)) == 2
    assert capsys.readouterr().err == "usage: gen NAME\n"
    assert generator_main([], "gen", bad, errors=(InputError,), source="t.toml") == 1
    assert capsys.readouterr().err == "t.toml: row 3: no name\n"
    assert generator_main(["a"], "gen NAME", good, nargs=(1,)) == 0
    assert capsys.readouterr().out.startswith("generated ") and (tmp_path / "a").is_file()
