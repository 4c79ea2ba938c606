"""The search benchmark's statistics: the paired sign test, the paired table, the genome shares."""

from __future__ import annotations

import importlib.util
import math
import sys

import pytest
from testpaths import REPO_ROOT

from ga_nas.encoding import GenomeLayout

pytest.importorskip("scipy")
_spec = importlib.util.spec_from_file_location("search_peers", REPO_ROOT / "bench" / "search_peers.py")
search_peers = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("search_peers", search_peers)
_spec.loader.exec_module(search_peers)


@pytest.mark.parametrize(
    "wins, losses, expected",
    [
        (5, 0, 2 / 32),
        (10, 0, 2 / 1024),
        (6, 0, 2 / 64),
        (3, 3, 1.0),
        (0, 0, 1.0),
        (8, 2, 2 * (1 + 10 + 45) / 1024),
    ],
)
def test_sign_test_is_the_two_sided_binomial_tail(wins, losses, expected):
    assert search_peers.sign_test_p(wins, losses) == pytest.approx(expected)
    assert search_peers.sign_test_p(losses, wins) == pytest.approx(expected)


def test_paired_counts_wins_ties_losses_seed_by_seed():
    results = [
        {"method": "ga", "seed": s, "best_fitness": f}
        for s, f in zip(range(1, 6), [0.96, 0.95, 0.97, 0.94, 0.90], strict=True)
    ] + [
        {"method": "random", "seed": s, "best_fitness": f}
        for s, f in zip(range(1, 7), [0.95, 0.95, 0.96, 0.95, 0.89, 0.99], strict=True)
    ]
    row = search_peers.paired(results, "ga", "random", "best_fitness")
    assert row["seeds"] == [1, 2, 3, 4, 5]  # seed 6 has no GA result: left out
    assert (row["wins"], row["ties"], row["losses"]) == (3, 1, 1)
    assert row["sign_p"] == pytest.approx(2 * (1 + 4) / 16)
    assert row["median_diff"] == pytest.approx(0.01)
    assert 0.0 < row["wilcoxon_p"] <= 1.0


def test_the_oracle_row_is_the_best_of_every_contender_per_seed():
    results = [
        {"method": "ga", "seed": 1, "best_fitness": 0.9},
        {"method": "tpe", "seed": 1, "best_fitness": 0.95},
        {"method": "random", "seed": 1, "best_fitness": 0.93},
    ]
    _, rows = search_peers.paired_table(results)
    oracle = next(r for r in rows if r["a"] == "oracle")
    assert oracle["per_seed"] == {1: (0.95, 0.93)}


def test_genome_shares_follow_the_codes_per_network():
    layout = GenomeLayout(
        ["x1", "x2", "x3"],
        ["y"],
        hidden=[(0, 4), (0, 2)],
        hidden_activations=["tanh"],
        output_activations=["linear"],
    )
    shares = search_peers.genome_shares(layout)
    assert math.isclose(sum(shares.values()), 1.0)
    # the network without hidden layers on all inputs: hidden1 = 0 is code c with floor(c * 5 / 8) == 0
    # (codes 0 and 1 of 8), and the full input set has 2 of the 8 masks (all ones; all zeros reads as all)
    (key,) = [k for k in shares if k.startswith("in=x1+x2+x3|h=-|")]
    assert shares[key] == pytest.approx(2 / 8 * 2 / 8)
    # a single input: 1 mask of 8, the same 2 codes of 8 for hidden1 = 0
    (key,) = [k for k in shares if k.startswith("in=x2|h=-|")]
    assert shares[key] == pytest.approx(1 / 8 * 2 / 8)
