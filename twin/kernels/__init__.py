"""Compiled (numba) batched versions of the deterministic abstract domains.

One module per domain holds its tick and macro-action logic as ``@njit``
kernels over per-environment state arrays; :mod:`twin.kernels.engine` holds
the macro-action books (readiness, Mac-CERTs / Mac-JERTs) they share.  The
Python domains stay the reference semantics: ``tests/test_vector.py`` checks
the kernels against them step for step.  :mod:`twin.vector` is the user API.
"""

from __future__ import annotations

from importlib import import_module
from types import ModuleType

# Python domain module name -> kernel module name (both under their packages).
SUPPORTED = {"box_pushing": "box_pushing", "warehouse": "warehouse"}


def kernel_module(domain_module: str) -> ModuleType | None:
    """The kernel module for a domain module name, or ``None`` when there is none."""
    name = SUPPORTED.get(domain_module)
    return import_module(f"twin.kernels.{name}") if name else None
