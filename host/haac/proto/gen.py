"""Every generator of the project, in the order their inputs need (make gen).

    python -m haac.proto.gen            write every generated file
    python -m haac.proto.gen --check    write nothing; list the generated files that differ from what
                                        the sources make now (exit 1 if any)

The sources are the DBC (firmware/proto/haac.dbc), the parameter table (haac_params.toml), the
registry of laws and models (haac_registry.toml), the telemetry table (haac_telemetry.toml) and the
CANopen dictionary (haac_od.toml). The order:

1. params     the parameters' C, and the DBC's ParamId lines (haac.proto.params)
2. registry   the laws' and models' C, the build's source list, the stack hints, and the DBC's
              Controller lines (haac.proto.registry)
3. dbc-c      the pack/unpack code of the DBC, with cantools (haac.proto.gen_c)
4. layout     the per-node identifiers (haac.proto.layout)
5. od         the CANopen dictionary's C, the EDS and docs/canopen-od.md (haac.proto.od)
6. telemetry  the drive's send list and the host's telemetry table (haac.proto.telemetry)
7. trace      what the drive's trace samples: its sources and scales; the writes of the step's
              result into the dictionary objects with a `source` (haac.proto.trace)
8. doc        docs/protocol.md (haac.proto.doc), which counts the telemetry frames

The DBC is both a source and (its ParamId and Controller lines) an output of steps 1-2; the
later steps read it as those steps leave it. tests/host/test_gen.py runs ``--check``.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from haac.proto import gen_c, layout, od, params, registry, telemetry, trace
from haac.proto.codec import load_db
from haac.proto.files import write_if_changed

REPO = Path(__file__).resolve().parents[3]
PROTO = REPO / "firmware" / "proto"
DBC = PROTO / "haac.dbc"
PROTOCOL_DOC = "docs/protocol.md"


def _rel(p: Path) -> str:
    return str(Path(p).resolve().relative_to(REPO))


def expected(doc: bool = True) -> dict[str, str]:
    """Every generated file's text as the sources make it now, by path relative to the repository.
    Nothing is written in the tree (the steps after the DBC's read it from a temporary copy).

    Parameters
    ----------
    doc : bool
        Include docs/protocol.md (made with the telemetry table this process imported: after a
        change of the table, `generate` makes it again in a fresh process).
    """
    out: dict[str, str] = {}
    dbc_path = _rel(DBC)
    pt = params.load()
    out.update(params.outputs(pt, DBC.read_text()))
    rg = registry.load(params=pt)
    registry.check_sources(rg)
    out.update(registry.outputs(rg, out[dbc_path], pt))
    with tempfile.TemporaryDirectory() as tmp:
        dbc = Path(tmp) / "haac.dbc"
        dbc.write_text(out[dbc_path])
        for name, text in gen_c.render(dbc).items():
            out[_rel(PROTO / "gen" / name)] = text
        db = load_db(dbc)
        t = telemetry.load(telemetry.SOURCE, dbc)
    out[_rel(layout.LAYOUT_H)] = layout.render_header(db)
    d = od.load()
    hdr, src = od.render_c(d)
    out[_rel(od.GEN_DIR / "haac_od.h")] = hdr
    out[_rel(od.GEN_DIR / "haac_od.c")] = src
    out[_rel(od.EDS_PATH)] = od.render_eds(d)
    out[_rel(od.DOC_PATH)] = od.render_doc(d)
    h, c = telemetry.render_c(t)
    out[_rel(telemetry.GEN_DIR / f"{telemetry.C_NAME}.h")] = h
    out[_rel(telemetry.GEN_DIR / f"{telemetry.C_NAME}.c")] = c
    out[_rel(telemetry.PY_PATH)] = telemetry.render_py(t)
    th, tc = trace.render_c()
    out[_rel(trace.GEN_DIR / f"{trace.C_NAME}.h")] = th
    out[_rel(trace.GEN_DIR / f"{trace.C_NAME}.c")] = tc
    out[_rel(trace.GEN_DIR / trace.OD_TELEM_H)] = trace.render_od_telem(t, d)
    if doc:
        from haac.proto import doc as protocol_doc  # imports the telemetry table it counts
        out[PROTOCOL_DOC] = protocol_doc.render(db)
    return out


def stale(root: str | Path = REPO) -> list[str]:
    """The generated files (relative paths) whose committed text differs from `expected`.

    Parameters
    ----------
    root : str or pathlib.Path
        Where the committed files are (default: this checkout).
    """
    root = Path(root)
    return sorted(rel for rel, text in expected().items()
                  if not (root / rel).is_file() or (root / rel).read_text() != text)


def _write(rel: str, text: str) -> bool:
    return write_if_changed(REPO / rel, text)


def generate() -> list[str]:
    """Run every generator, writing the tree; returns the files that changed (relative paths)."""
    changed = [rel for rel, text in expected(doc=False).items() if _write(rel, text)]
    # the protocol document in a fresh process: it counts the telemetry table just written
    r = subprocess.run([sys.executable, "-c", "from haac.proto import doc, codec; import sys; "
                        "sys.stdout.write(doc.render(codec.load_db()))"], capture_output=True, text=True, check=True)
    if _write(PROTOCOL_DOC, r.stdout):
        changed.append(PROTOCOL_DOC)
    return changed


def main(argv: list[str] | None = None) -> int:
    """``python -m haac.proto.gen [--check]``; returns the exit status."""
    argv = sys.argv[1:] if argv is None else argv
    if argv not in ([], ["--check"]):
        print("usage: python -m haac.proto.gen [--check]", file=sys.stderr)
        return 2
    try:
        if argv:
            bad = stale()
            for rel in bad:
                print(f"stale: {rel} (run `make gen`)", file=sys.stderr)
            if not bad:
                print(f"gen: the {len(expected())} generated files are up to date")
            return 1 if bad else 0
        changed = generate()
    except (params.ParamsError, registry.RegistryError, telemetry.TelemetryError, od.OdError,
            layout.LayoutError) as e:
        print(f"make gen: {e}", file=sys.stderr)
        return 1
    for rel in changed:
        print(f"generated {rel}")
    if not changed:
        print("gen: every generated file is up to date")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
