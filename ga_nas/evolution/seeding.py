"""Random streams of a GA run: one master seed, nothing global.

- **Breeding**: generation ``g`` draws from ``numpy.random.SeedSequence(seed, spawn_key=(1, g,
  purpose))``, one stream per purpose (initial members / immigrants, selection, crossover,
  mutation). The streams are a pure function of ``(seed, g)``, so a run resumed from a
  checkpoint at generation ``g`` continues exactly as the uninterrupted run: there is no running
  generator state to save. Separate purposes keep, say, the immigrants of a generation
  unchanged when only the crossover settings change.
- **Evaluation**: :func:`evaluation_seed` gives every network its own seed from the master seed
  and its canonical key, so a fitness never depends on which worker trained what, in which
  order, or in which generation the network first appeared.
- **DEAP**: DEAP's operators draw from the module-level :mod:`random` generator. They run inside
  :func:`deap_random`, which saves the global state, seeds it from the calling stream, and
  restores it afterwards. The operators' draws are then determined by the generation's stream
  alone, and code outside (the runner, a test framework, a user's script) neither perturbs them
  nor sees its own ``random`` sequence perturbed. The global generator is still shared while an
  operator runs: a lock serialises GA operators of different threads; foreign code drawing from
  ``random`` in another thread at that moment is not protected (the GA is driven from one
  thread; workers are separate processes).
"""

from __future__ import annotations

import hashlib
import random
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from enum import IntEnum

import numpy as np

#: First spawn-key word of each family of streams.
STREAM_BREEDING = 1


class Purpose(IntEnum):
    """Third spawn-key word of a generation's breeding streams."""

    NEW_MEMBERS = 0  # the initial population, and the immigrants of later generations
    SELECTION = 1
    CROSSOVER = 2
    MUTATION = 3


def check_seed(seed: object) -> int:
    """A master seed must be a non-negative integer (what ``SeedSequence`` accepts)."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"the seed must be an integer >= 0, got {seed!r}")
    return int(seed)


def breeding_rng(seed: int, generation: int, purpose: Purpose) -> np.random.Generator:
    """The generator for one purpose of generation ``generation`` of the run seeded ``seed``."""
    sequence = np.random.SeedSequence(
        check_seed(seed), spawn_key=(STREAM_BREEDING, int(generation), int(purpose))
    )
    return np.random.default_rng(sequence)


_EVALUATION_DOMAIN = b"ga_nas.evaluation_seed/1"


def evaluation_seed(master_seed: int, key: str) -> int:
    """The seed with which the network ``key`` is trained in the run seeded ``master_seed``.

    A 63-bit non-negative integer (fits ``torch.manual_seed`` and ``SeedSequence``), from SHA-256
    of the master seed and the canonical key: stable across processes, machines and Python
    versions (unlike ``hash()``, which is salted per process).
    """
    message = b"|".join((_EVALUATION_DOMAIN, str(check_seed(master_seed)).encode(), key.encode("utf-8")))
    return int.from_bytes(hashlib.sha256(message).digest()[:8], "big") >> 1


def training_seed(master_seed: int, key: str, generation: int, occurrence: int = 0) -> int:
    """The seed of one training of network ``key`` in ``generation`` when the fitness cache is
    off (``fitness.cache: false``): :func:`evaluation_seed` of the master seed and
    ``"<key>|generation=<g>"`` (and ``"|occurrence=<j>"`` for the ``j``-th further member with the
    same key in that generation), so every training draws its own initial weights and the
    result does not depend on workers or interruptions."""
    if not isinstance(generation, int) or generation < 0 or not isinstance(occurrence, int) or occurrence < 0:
        raise ValueError(f"training_seed: generation and occurrence must be integers >= 0; got {generation!r}, {occurrence!r}")
    tag = f"{key}|generation={generation}" + (f"|occurrence={occurrence}" if occurrence else "")
    return evaluation_seed(master_seed, tag)


_GLOBAL_RANDOM_LOCK = threading.Lock()


@contextmanager
def deap_random(rng: np.random.Generator) -> Iterator[None]:
    """Run DEAP code with the global ``random`` seeded from ``rng``, restoring it afterwards."""
    seed = int(rng.integers(0, 2**63))
    with _GLOBAL_RANDOM_LOCK:
        saved = random.getstate()
        random.seed(seed)
        try:
            yield
        finally:
            random.setstate(saved)
