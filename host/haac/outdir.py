"""Output directories that appear whole or not at all.

``OutputDir(path)`` is a context manager. Every file is written into a
temporary directory ``.NAME.tmp-XXXXXXXX`` on the file system of ``path``,
never into ``path`` itself, so a failure while writing (disk full, an
exception, Ctrl-C) cannot truncate or half-replace an existing file:

* ``path`` does not exist: the temporary directory is its sibling and is
  renamed to ``path`` in one step on success (atomic). Parent directories
  created for it are removed again on failure.
* ``path`` is an existing directory: the temporary directory is inside it
  (the same file system even when ``path`` is a mount point, and no write
  access to its parent is needed). On success each new file replaces its
  namesake with ``os.replace`` (atomic per file); files of ``path`` that the
  run does not write are kept. Before a file is replaced the old one is kept
  as a hard link (or, where the file system has none, moved aside) in the
  temporary directory; if any step of this phase fails, the files already
  replaced are put back, so ``path`` keeps its previous files exactly (the
  same inodes: same bytes and times). Only a crash of the process in the
  middle of this phase (milliseconds) can leave a mix of old and new files.

On any failure the temporary directory is removed and the exception
propagates; a full disk (``ENOSPC``, ``EDQUOT``, ``EFBIG``) while writing or
committing becomes a one-line ``HaacError`` (exit status 1).
"""

import errno
import os
import shutil
import tempfile
from pathlib import Path

from haac.errors import HaacError, UsageError

DISK_FULL = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG}


def _umask():
    m = os.umask(0o022)
    os.umask(m)
    return m


def _strerror(e):
    return e.strerror or str(e)


class OutputDir:
    """An output directory that appears whole or not at all (see the module); a context manager."""
    def __init__(self, path):
        if str(path) == "":
            raise UsageError("the output directory is an empty path")
        self.path = Path(path)
        self.tmp = None
        self._final = None        # absolute path (symbolic links of path resolved)
        self._inside = False      # tmp is inside an existing path
        self._made_parents = []   # directories created for path, outermost first

    def __enter__(self):
        if os.path.lexists(self.path) and not self.path.exists():
            raise UsageError(f"{self.path}: is a dangling symbolic link")
        if self.path.exists() and not self.path.is_dir():
            raise UsageError(f"{self.path}: exists and is not a directory")
        final = self.path.resolve()
        self._final = final
        try:
            if final.is_dir():
                self._inside = True
                base = final
            else:
                base = final.parent
                self._make_parents(base)
            self.tmp = Path(tempfile.mkdtemp(prefix=f".{final.name or 'out'}.tmp-", dir=base))
        except OSError as e:
            self._remove_parents()
            if e.errno in DISK_FULL:
                raise HaacError(f"{self.path}: cannot create the output directory: {_strerror(e)}") from None
            raise UsageError(f"{self.path}: cannot create output directory: {_strerror(e)}") from None
        return self

    def _make_parents(self, parent):
        missing = []
        p = parent
        while not os.path.lexists(p):
            missing.append(p)
            p = p.parent
        if not p.is_dir():
            raise UsageError(f"{self.path}: {p} is not a directory")
        for d in reversed(missing):
            os.mkdir(d)
            self._made_parents.append(d)

    def _remove_parents(self):
        for d in reversed(self._made_parents):
            try:
                os.rmdir(d)
            except OSError:
                break
        self._made_parents = []

    def file(self, name):
        """Path of a file to write inside the (temporary) output directory."""
        rel = Path(name)
        if rel.is_absolute() or ".." in rel.parts:
            raise ValueError(f"output file name must be relative and inside the directory: {name!r}")
        p = self.tmp / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def _cleanup(self):
        if self.tmp is not None:
            shutil.rmtree(self.tmp, ignore_errors=True)
            self.tmp = None

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            self._cleanup()
            self._remove_parents()
            if isinstance(exc, OSError) and exc.errno in DISK_FULL:
                raise HaacError(f"{self.path}: cannot write output: {_strerror(exc)}; nothing was changed") from None
            return False
        try:
            if self._inside:
                self._merge()
            else:
                self._rename_whole()
        finally:
            self._cleanup()
        return False

    # -- commit ------------------------------------------------------------

    def _rename_whole(self):
        try:
            os.chmod(self.tmp, 0o777 & ~_umask())
            os.rename(self.tmp, self._final)
        except OSError as e:
            if e.errno in (errno.EEXIST, errno.ENOTEMPTY) and self._final.is_dir():
                # path appeared while we ran: merge into it instead (same file system: a sibling)
                self._merge()
                return
            self._remove_parents()
            raise HaacError(f"{self.path}: cannot write output: {_strerror(e)}; nothing was changed") from None
        self.tmp = None

    def _plan(self):
        """(directories to create, [(new file, destination)]), checked for conflicts before anything moves."""
        dirs, files = [], []
        for root, dnames, fnames in os.walk(self.tmp):
            dnames.sort()
            rel = Path(root).relative_to(self.tmp)
            dest_dir = self._final / rel
            if rel != Path("."):
                if os.path.lexists(dest_dir) and (dest_dir.is_symlink() or not dest_dir.is_dir()):
                    raise HaacError(f"{self.path}: cannot write output: {dest_dir} exists and is not a directory; "
                                    "nothing was changed")
                if not dest_dir.exists():
                    dirs.append(dest_dir)
            for f in sorted(fnames):
                dst = dest_dir / f
                if dst.is_dir() and not dst.is_symlink():
                    raise HaacError(f"{self.path}: cannot write output: {dst} is a directory; nothing was changed")
                files.append((Path(root) / f, dst))
        return dirs, files

    def _merge(self):
        dirs, files = self._plan()
        backup = Path(tempfile.mkdtemp(prefix=".old-", dir=self.tmp))
        made, done = [], []  # done: (destination, backup or None, replaced)
        try:
            for d in dirs:
                os.mkdir(d)
                made.append(d)
            for i, (src, dst) in enumerate(files):
                bak = None
                if os.path.lexists(dst):
                    bak = backup / str(i)
                    try:
                        os.link(dst, bak, follow_symlinks=False)
                    except OSError:
                        os.rename(dst, bak)  # no hard links on this file system: move the old file aside
                done.append((dst, bak, False))
                os.replace(src, dst)
                done[-1] = (dst, bak, True)
        except BaseException as e:  # OSError, or Ctrl-C in the middle: put the old files back
            failed = self._rollback(done, made)
            if failed:
                self.tmp = None  # keep the backups for the user
            if not isinstance(e, OSError):
                raise
            state = ("nothing was changed" if not failed else
                     f"could not restore {', '.join(map(str, failed))} (old copies in {backup})")
            raise HaacError(f"{self.path}: cannot write output: {_strerror(e)}; {state}") from None

    @staticmethod
    def _rollback(done, made):
        failed = []
        for dst, bak, replaced in reversed(done):
            try:
                if bak is not None:
                    if os.path.lexists(bak):
                        os.replace(bak, dst)
                elif replaced:
                    os.unlink(dst)
            except OSError:
                failed.append(dst)
        for d in reversed(made):
            try:
                os.rmdir(d)
            except OSError:
                failed.append(d)
        return failed


def check_writable_parent(path):
    """Fail early (before a long run) if the output cannot be created."""
    if str(path) == "":
        raise UsageError("the output directory is an empty path")
    p = Path(path)
    if os.path.lexists(p) and not p.exists():
        raise UsageError(f"{path}: is a dangling symbolic link")
    if p.exists() and not p.is_dir():
        raise UsageError(f"{path}: exists and is not a directory")
    probe = p.resolve()
    while not os.path.lexists(probe):
        probe = probe.parent
    if not probe.is_dir():
        raise UsageError(f"{path}: {probe} is not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise UsageError(f"{path}: output directory is not writable")
