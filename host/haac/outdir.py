"""Output directories that appear whole or not at all.

``OutputDir(path)`` is a context manager: files are written into a temporary
sibling directory; on success the temporary directory replaces ``path``
(files of an existing ``path`` that this run does not write are kept), on
any failure it is removed and ``path`` is untouched. Nothing partial is left.
"""

import os
import shutil
import tempfile
from pathlib import Path

from haac.errors import UsageError


class OutputDir:
    def __init__(self, path):
        self.path = Path(path)
        self.tmp = None

    def __enter__(self):
        parent = self.path.resolve().parent
        if self.path.exists() and not self.path.is_dir():
            raise UsageError(f"{self.path}: exists and is not a directory")
        try:
            parent.mkdir(parents=True, exist_ok=True)
            self.tmp = Path(tempfile.mkdtemp(prefix=f".{self.path.name}.tmp-", dir=parent))
        except OSError as e:
            raise UsageError(f"{self.path}: cannot create output directory: {e.strerror}") from None
        return self

    def file(self, name):
        """Path of a file to write inside the (temporary) output directory."""
        p = self.tmp / name
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            shutil.rmtree(self.tmp, ignore_errors=True)
            return False
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            for root, _dirs, files in os.walk(self.tmp):
                rel = Path(root).relative_to(self.tmp)
                (self.path / rel).mkdir(parents=True, exist_ok=True)
                for f in files:
                    os.replace(Path(root) / f, self.path / rel / f)
        except OSError as e:
            raise UsageError(f"{self.path}: cannot write output: {e.strerror}") from None
        finally:
            shutil.rmtree(self.tmp, ignore_errors=True)
        return False


def check_writable_parent(path):
    """Fail early (before a long run) if the output cannot be created."""
    p = Path(path).resolve()
    probe = p if p.exists() else p.parent
    while not probe.exists():
        probe = probe.parent
    if not os.access(probe, os.W_OK | os.X_OK):
        raise UsageError(f"{path}: output directory is not writable")
    if p.exists() and not p.is_dir():
        raise UsageError(f"{path}: exists and is not a directory")
