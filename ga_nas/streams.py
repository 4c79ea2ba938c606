"""Named random streams derived from one seed.

A dataset has one ``seed``. Every random choice draws from its own stream, a
:class:`numpy.random.SeedSequence` whose ``spawn_key`` names what it is for (the sampling of a
part and variable, the noise of a column, the split of a part). Streams keyed by *names*
rather than positions keep unrelated draws fixed when a spec changes: adding a part or noise on
one more column does not change the rows of the other parts or the noise on other columns.
"""

from __future__ import annotations

import hashlib

import numpy as np


def name_key(name: str) -> int:
    """A stable 32-bit integer for ``name`` (the first 4 bytes of its SHA-256)."""
    return int.from_bytes(hashlib.sha256(name.encode("utf-8")).digest()[:4], "little")


def derive(seed: int | np.random.SeedSequence, *key: int | str) -> np.random.SeedSequence:
    """The stream ``key`` below ``seed``: ``SeedSequence(seed, spawn_key=key)``, strings in
    ``key`` replaced by :func:`name_key`. With a ``SeedSequence`` the key extends its own."""
    parts = tuple(name_key(k) if isinstance(k, str) else int(k) for k in key)
    if isinstance(seed, np.random.SeedSequence):
        return np.random.SeedSequence(seed.entropy, spawn_key=(*seed.spawn_key, *parts), pool_size=seed.pool_size)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise TypeError(f"seed must be a non-negative integer or a numpy SeedSequence; got {seed!r}")
    return np.random.SeedSequence(int(seed), spawn_key=parts)


def generator(seed: int | np.random.SeedSequence, *key: int | str) -> np.random.Generator:
    """A PCG64 generator on the stream ``key`` below ``seed`` (see :func:`derive`)."""
    return np.random.default_rng(derive(seed, *key))


#: First elements of the spawn keys, one per purpose.
SAMPLING, NOISE, SPLIT = 0, 1, 2

__all__ = ["NOISE", "SAMPLING", "SPLIT", "derive", "generator", "name_key"]
