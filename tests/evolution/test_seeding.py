from __future__ import annotations

import os
import random
import subprocess
import sys
from pathlib import Path

import pytest

from ga_nas.evolution import Purpose, breeding_rng, deap_random, evaluation_seed

KEY = "in=Fy+Mz+Fz|h=30:tanh|out=alpha+mu:linear"


def test_evaluation_seed_is_pinned():
    # A change of this value changes every run's results: it must be deliberate.
    assert evaluation_seed(1, KEY) == evaluation_seed(1, KEY) == PINNED_SEED
    assert 0 <= evaluation_seed(1, KEY) < 2**63


PINNED_SEED = 8696866157673801468


def test_evaluation_seed_depends_on_master_seed_and_key():
    seeds = {evaluation_seed(s, k) for s in range(5) for k in (KEY, KEY.replace("30", "31"), "")}
    assert len(seeds) == 15


def test_evaluation_seed_is_the_same_in_another_process_with_another_hash_seed():
    root = Path(__file__).resolve().parents[2]
    code = f"from ga_nas.evolution import evaluation_seed; print(evaluation_seed(1, {KEY!r}))"
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root, env=env
    )
    assert int(out.stdout) == evaluation_seed(1, KEY)


def test_seeds_must_be_non_negative_integers():
    for bad in (-1, 1.5, True, "1"):
        with pytest.raises(ValueError, match="integer >= 0"):
            evaluation_seed(bad, KEY)  # type: ignore[arg-type]


def test_breeding_streams_differ_by_generation_and_purpose_and_repeat():
    draws = {(g, p): breeding_rng(7, g, p).integers(0, 2**62) for g in range(3) for p in Purpose}
    assert len(set(draws.values())) == len(draws)
    assert breeding_rng(7, 2, Purpose.MUTATION).integers(0, 2**62) == draws[(2, Purpose.MUTATION)]


def test_deap_random_restores_the_global_state_and_ignores_it():
    random.seed(123)
    before = random.getstate()
    with deap_random(breeding_rng(1, 0, Purpose.SELECTION)):
        inside = [random.random() for _ in range(3)]
    assert random.getstate() == before
    random.seed(999)  # a different outside state does not change what the operators draw
    with deap_random(breeding_rng(1, 0, Purpose.SELECTION)):
        assert [random.random() for _ in range(3)] == inside


def test_deap_random_restores_the_state_after_an_error():
    before = random.getstate()
    with pytest.raises(RuntimeError), deap_random(breeding_rng(1, 0, Purpose.SELECTION)):
        random.random()
        raise RuntimeError("operator failed")
    assert random.getstate() == before
