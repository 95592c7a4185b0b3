"""haac.drive.native.ensure in a checkout: a missing or stale build is made (once per process), and a
failed build is one line naming what the build's checks found. A scratch checkout with a Makefile of
its own stands in for the project's."""

import os

import pytest

from haac.drive import native
from haac.errors import HaacError

MAKEFILE = """\
build/host-gcc/libhaac_sil.so: src.txt
\t@mkdir -p $(@D)
\t@if grep -q broken src.txt; then echo "error: law 'x' (r.toml): ctrl_x.c is missing" >&2; \\
\t echo "r.mk:1: *** see the errors above.  Stop." >&2; exit 2; fi
\t@cp src.txt $@
"""


@pytest.fixture
def checkout(tmp_path, monkeypatch):
    (tmp_path / "firmware" / "proto").mkdir(parents=True)
    (tmp_path / "firmware" / "proto" / "haac.dbc").write_text("")
    (tmp_path / "Makefile").write_text(MAKEFILE)
    (tmp_path / "src.txt").write_text("one\n")
    monkeypatch.setattr(native, "_CHECKOUT", tmp_path)
    monkeypatch.setattr(native, "_CHECKOUT_BUILD", tmp_path / "build" / "host-gcc")
    monkeypatch.setattr(native, "_FRESH", set())
    monkeypatch.delenv(native.SIL_LIB.env, raising=False)
    return tmp_path


def _lib(root):
    return root / "build" / "host-gcc" / native.SIL_LIB.file


def test_a_missing_build_is_made(checkout):
    assert native.ensure(native.SIL_LIB, _lib(checkout)).read_text() == "one\n"


def test_a_stale_build_is_made_again_once_per_process(checkout):
    lib = _lib(checkout)
    native.ensure(native.SIL_LIB, lib)
    (checkout / "src.txt").write_text("two\n")
    os.utime(checkout / "src.txt", (lib.stat().st_mtime + 10, lib.stat().st_mtime + 10))
    native._FRESH.clear()  # a new process
    assert native.ensure(native.SIL_LIB, lib).read_text() == "two\n"
    (checkout / "src.txt").write_text("three\n")
    os.utime(checkout / "src.txt", (lib.stat().st_mtime + 20, lib.stat().st_mtime + 20))
    assert native.ensure(native.SIL_LIB, lib).read_text() == "two\n"  # asked once per process


def test_a_failed_build_names_the_checks_errors(checkout):
    (checkout / "src.txt").write_text("broken\n")
    with pytest.raises(HaacError, match=r"cannot build build/host-gcc/libhaac_sil.so: "
                                        r"error: law 'x' \(r.toml\): ctrl_x.c is missing$"):
        native.ensure(native.SIL_LIB, _lib(checkout))
