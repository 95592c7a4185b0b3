"""Shared fixtures of the host tests."""

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def run_cli(*args, cwd=None):
    """Run the haac CLI in a subprocess: (returncode, stdout, stderr)."""
    r = subprocess.run([sys.executable, "-m", "haac", *map(str, args)], capture_output=True, text=True,
                       cwd=cwd or REPO)
    return r.returncode, r.stdout, r.stderr


@pytest.fixture
def cli():
    return run_cli
