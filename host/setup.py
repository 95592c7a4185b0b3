"""The package build's one step beyond pyproject.toml: the firmware's native parts.

Built from a checkout of the project (``pip install ./host``, ``pip wheel ./host``),
the wheel carries the in-process drive library (libhaac_sil.so, for ``haac sim``)
and the Linux drive (haac-drive, for ``haac hil``) in haac/drive/native/, made by
the project's Makefile (``make CC=gcc build/host-gcc/...``; CC from the
environment if set). Built anywhere else (from an sdist), the wheel is pure
Python and haac takes them from HAAC_SIL_LIB and HAAC_DRIVE_BIN
(haac.drive.native, docs/python-api.md). An editable install builds nothing here:
haac builds them in the checkout when first needed.
"""

import os
import shutil
import subprocess
from pathlib import Path

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

CHECKOUT = Path(__file__).resolve().parent.parent
NATIVE = ("libhaac_sil.so", "haac-drive")


def in_checkout():
    return (CHECKOUT / "Makefile").is_file() and (CHECKOUT / "firmware" / "proto" / "haac.dbc").is_file()


class BuildWithNative(build_py):
    """build_py, then the Makefile's native parts copied into the package."""

    def run(self):
        if not self.editable_mode:
            shutil.rmtree(self.build_lib, ignore_errors=True)  # a wheel never carries a stale file
        super().run()
        if self.editable_mode or not in_checkout():
            return
        cc = os.environ.get("CC", "gcc")
        out = Path("build") / f"host-{os.path.basename(cc.split()[0])}"
        targets = [str(out / name) for name in NATIVE]
        subprocess.run(["make", "-s", "-C", str(CHECKOUT), f"CC={cc}", *targets], check=True)
        dest = Path(self.build_lib) / "haac" / "drive" / "native"
        dest.mkdir(parents=True, exist_ok=True)
        for t in targets:
            shutil.copy2(CHECKOUT / t, dest / Path(t).name)


class NativeDistribution(Distribution):
    """A platform wheel when it carries the native parts."""

    def has_ext_modules(self):
        return in_checkout()


# in a checkout, setuptools' intermediate files go to the project's build/ as well (out of tree),
# its egg-info made anew each time (setuptools would re-read an old SOURCES.txt: a file no longer
# declared would stay in the wheel)
options = {}
if in_checkout():
    base = CHECKOUT / "build" / "host-package"
    shutil.rmtree(base / "haac.egg-info", ignore_errors=True)
    base.mkdir(parents=True, exist_ok=True)
    options = {"build": {"build_base": str(base)}, "egg_info": {"egg_base": str(base)}}
setup(cmdclass={"build_py": BuildWithNative}, distclass=NativeDistribution, options=options)
