"""Compiled (numba) batched versions of the abstract domains.

One module per domain holds its tick and macro-action logic as ``@njit``
kernels over per-environment state arrays; :mod:`twin.kernels.engine` holds
the macro-action books (readiness, Mac-CERTs / Mac-JERTs) they share.  A
kernel module provides ``Params`` and ``params_from(domain, horizon)`` (the
facts, copied from a built Python domain), ``World`` and ``new_world`` (the
per-environment state), its hooks into the one decision-point loop
(:func:`engine.register`; ``reset`` and ``step`` are :func:`engine.reset` and
:func:`engine.step`), and ``seed`` if the domain draws random numbers.  The
Python domains stay the reference semantics: ``tests/test_vector.py`` checks
the kernels against them step for step.  :mod:`twin.vector` is the user API.
"""

from __future__ import annotations

import hashlib
from importlib import import_module
from itertools import chain
from pathlib import Path
from types import ModuleType

# Python domain module name -> kernel module name (both under their packages).
SUPPORTED = {
    "box_pushing": "box_pushing", "capture_target": "capture_target", "overcooked": "overcooked",
    "warehouse": "warehouse",
}

_HERE = Path(__file__).parent
_KERNEL_DOMAINS = tuple(SUPPORTED)  # the domain modules the kernels import (fixed at import)


def kernel_module(domain_module: str) -> ModuleType | None:
    """The kernel module for a domain module name, or ``None`` when there is none."""
    name = SUPPORTED.get(domain_module)
    if name is None:
        return None
    _drop_stale_cache()
    return import_module(f"twin.kernels.{name}")


def _drop_stale_cache() -> None:
    """Delete the compiled kernels when any source they are built from changed.

    numba's cache checks only the file that defines a function, not the
    kernels and constants it uses from other modules (the engine, the
    domains), so an edit there would otherwise run stale machine code.
    """
    sources = sorted(_HERE.glob("*.py")) + [_HERE.parent / "core.py"]
    sources += [_HERE.parent / "domains" / f"{name}.py" for name in _KERNEL_DOMAINS]
    digest = hashlib.sha256(b"".join(path.read_bytes() for path in sources)).hexdigest()
    cache = _HERE / "__pycache__"
    stamp = cache / "kernel-sources.sha256"
    try:
        if stamp.read_text() == digest:
            return
    except OSError:
        pass
    try:
        for compiled in chain(cache.glob("*.nbi"), cache.glob("*.nbc")):
            compiled.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:
        pass  # a read-only install: numba caches elsewhere and the sources do not change
