"""Python's ``round(x, ndigits)`` for floats, exactly, inside numba kernels.

CPython rounds the exact binary value of ``x`` to ``ndigits`` decimals (ties to
even) and returns the nearest double; numba's own ``round`` scales by
``10**ndigits`` in floating point, which differs on values like 0.285 whose
scaled product rounds across a half.  The Warehouse motion rule rounds
distances, so the kernels need the exact version to match the Python domain.
"""

from __future__ import annotations

import math

from numba import njit

_SPLITTER = 134217729.0  # 2**27 + 1: Dekker's split of a double into two 26-bit halves


@njit(cache=True)
def _split(a: float) -> tuple[float, float]:
    c = _SPLITTER * a
    hi = c - (c - a)
    return hi, a - hi


@njit(cache=True)
def _exact_product(a: float, b: float) -> tuple[float, float]:
    """``a * b`` as an unevaluated sum ``p + e`` of two doubles (Dekker's TwoProduct)."""
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    e = al * bl - (((p - ah * bh) - al * bh) - ah * bl)
    return p, e


@njit(cache=True)
def python_round(x: float, ndigits: int) -> float:
    """Exactly ``round(x, ndigits)`` for finite ``x`` with ``|x| * 10**ndigits < 2**52``."""
    scale = 10.0**ndigits
    y, e = _exact_product(abs(x), scale)
    low = math.floor(y)
    frac = y - low  # exact: y and floor(y) share their exponent range
    if frac > 0.5 or (frac == 0.5 and (e > 0.0 or (e == 0.0 and low % 2.0 == 1.0))):
        q = low + 1.0
    else:
        q = low
    out = q / scale  # correctly rounded: the double nearest the decimal q / 10**ndigits
    return -out if x < 0.0 else out
