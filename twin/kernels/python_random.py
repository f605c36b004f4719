"""Python's ``random.Random`` (MT19937), draw for draw, inside numba kernels.

A domain that draws from ``Domain.rng`` can only match its kernel exactly if
the kernel draws the same numbers, so this is CPython's generator and the
methods the domains use (``random()``, ``randrange(n)``, ``choice``), one
generator per environment: row b of ``mt`` [B, 624] with position ``pos[b]``.
``seed`` follows ``random.seed(int)``: the absolute value's 32-bit words,
least significant first, into ``init_by_array``.
"""

from __future__ import annotations

import numpy as np

from twin.kernels.engine import helper

N, M = 624, 397
MATRIX_A = np.uint32(0x9908B0DF)
UPPER, LOWER = np.uint32(0x80000000), np.uint32(0x7FFFFFFF)


def seed_words(seed: int) -> list[int]:
    """The key ``random.seed(seed)`` feeds to ``init_by_array`` (at least one word)."""
    n = abs(int(seed))
    words = []
    while True:
        words.append(n & 0xFFFFFFFF)
        n >>= 32
        if not n:
            return words


@helper
def seed(mt: np.ndarray, pos: np.ndarray, b: int, key: np.ndarray, key_length: int) -> None:
    """``init_by_array(key[:key_length])`` for generator b."""
    s = mt[b]
    s[0] = np.uint32(19650218)
    for i in range(1, N):
        prev = np.uint64(s[i - 1])
        s[i] = np.uint32((np.uint64(1812433253) * (prev ^ (prev >> np.uint64(30))) + np.uint64(i)) & np.uint64(0xFFFFFFFF))
    i, j = 1, 0
    for _ in range(max(N, key_length)):
        prev = np.uint64(s[i - 1])
        mixed = (np.uint64(s[i]) ^ ((prev ^ (prev >> np.uint64(30))) * np.uint64(1664525))) + np.uint64(key[j]) + np.uint64(j)
        s[i] = np.uint32(mixed & np.uint64(0xFFFFFFFF))
        i += 1
        j += 1
        if i >= N:
            s[0] = s[N - 1]
            i = 1
        if j >= key_length:
            j = 0
    for _ in range(N - 1):
        prev = np.uint64(s[i - 1])
        mixed = (np.uint64(s[i]) ^ ((prev ^ (prev >> np.uint64(30))) * np.uint64(1566083941))) - np.uint64(i)
        s[i] = np.uint32(mixed & np.uint64(0xFFFFFFFF))
        i += 1
        if i >= N:
            s[0] = s[N - 1]
            i = 1
    s[0] = UPPER
    pos[b] = N


@helper
def _twist(s: np.ndarray) -> None:
    for kk in range(N):
        y = (s[kk] & UPPER) | (s[(kk + 1) % N] & LOWER)
        mag = MATRIX_A if y & np.uint32(1) else np.uint32(0)
        s[kk] = s[(kk + M) % N] ^ (y >> np.uint32(1)) ^ mag


@helper
def uint32(mt: np.ndarray, pos: np.ndarray, b: int) -> np.uint32:
    """The next 32-bit output (``genrand_uint32``)."""
    s = mt[b]
    if pos[b] >= N:
        _twist(s)
        pos[b] = 0
    y = s[pos[b]]
    pos[b] += 1
    y ^= y >> np.uint32(11)
    y ^= (y << np.uint32(7)) & np.uint32(0x9D2C5680)
    y ^= (y << np.uint32(15)) & np.uint32(0xEFC60000)
    y ^= y >> np.uint32(18)
    return y


@helper
def random(mt: np.ndarray, pos: np.ndarray, b: int) -> float:
    """``random.random()``: 53 bits from two outputs."""
    a = uint32(mt, pos, b) >> np.uint32(5)
    c = uint32(mt, pos, b) >> np.uint32(6)
    return (a * 67108864.0 + c) * (1.0 / 9007199254740992.0)


@helper
def randbelow(mt: np.ndarray, pos: np.ndarray, b: int, n: int) -> int:
    """``random.randrange(n)`` and the index ``random.choice`` draws, for 0 < n < 2**32."""
    k = 0
    while (n >> k) > 0:
        k += 1
    shift = np.uint32(32 - k)
    r = int(uint32(mt, pos, b) >> shift)
    while r >= n:
        r = int(uint32(mt, pos, b) >> shift)
    return r
