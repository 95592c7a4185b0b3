"""Pure-Python functions that the compiled simulation loop also inlines.

``@jitable`` marks a function of scalars that numba can compile (no objects,
no dicts). It returns the function unchanged, so every Python caller runs the
Python code; haac.run.fast registers the marked functions with numba when it
is imported, and its compiled loop then inlines the same source. One source
for the reference loop and the compiled loop is what makes the two agree to
the bit (tests/host/test_fast_sil.py).
"""

from collections.abc import Callable
from typing import TypeVar

F = TypeVar("F", bound=Callable)

MARKED: list[Callable] = []
_registered: set[Callable] = set()


def jitable(fn: F) -> F:
    """Mark ``fn`` for inlining into compiled code; returns ``fn`` itself."""
    MARKED.append(fn)
    return fn


def register() -> None:
    """Register every marked function with numba (once each), before compiling what calls them."""
    from numba.extending import register_jitable

    for fn in MARKED:
        if fn not in _registered:
            register_jitable(fn)
            _registered.add(fn)
