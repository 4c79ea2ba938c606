"""pareto.csv: the front of journal records, its file, and the hypervolume."""

from __future__ import annotations

import numpy as np
import pytest

from ga_nas.encoding import Architecture
from ga_nas.errors import CheckpointError
from ga_nas.storage.pareto import (
    COLUMNS,
    dominates,
    hypervolume,
    hypervolume_by_generation,
    non_dominated,
    pareto_front,
    read_pareto,
    write_pareto,
)
from ga_nas.storage.records import EvalStatus, EvaluationRecord


def record(key, accuracy, n_params, n_inputs=1, status="ok", generation=0):
    return EvaluationRecord(key=key, genome="0101", accuracy=accuracy, n_params=n_params, status=EvalStatus(status),
                            architecture=Architecture(("Fy", "Mz", "Fz")[:n_inputs], ("mu",)), fitness=accuracy * 1.1,
                            generation=generation, seed=0)


def brute_force_front(vectors, senses):
    return [i for i, a in enumerate(vectors) if not any(dominates(b, a, senses) for b in vectors)]


@pytest.mark.parametrize("n_objectives", [2, 3])
def test_non_dominated_equals_the_pairwise_definition(n_objectives):
    rng = np.random.default_rng(4)
    senses = (1.0, -1.0, -1.0)[:n_objectives]
    for _ in range(200):
        n = int(rng.integers(1, 30))
        vectors = [tuple(float(v) for v in rng.integers(0, 6, size=n_objectives)) for _ in range(n)]
        assert non_dominated(vectors, senses) == brute_force_front(vectors, senses)


def test_the_front_is_non_dominated_and_complete():
    rng = np.random.default_rng(0)
    records = [record(f"k{i}", float(rng.integers(0, 20)) / 20, int(rng.integers(4, 60)), int(rng.integers(1, 4)),
                      status=("ok" if i % 7 else "diverged"), generation=i // 10) for i in range(80)]
    for objectives in (["accuracy", "n_params"], ["accuracy", "n_params", "n_inputs"]):
        front = pareto_front(records, objectives)
        senses = [{"accuracy": 1.0, "n_params": -1.0, "n_inputs": -1.0}[o] for o in objectives]

        def vec(r, objectives=objectives):
            return tuple(float(r.accuracy if o == "accuracy" else r.n_params if o == "n_params"
                               else len(r.architecture.inputs)) for o in objectives)

        ok = [r for r in records if r.status == "ok"]
        on_front = {m.key for m in front}
        for r in ok:  # complete: every evaluated member that no other dominates is listed ...
            dominated = any(dominates(vec(o), vec(r), senses) for o in ok)
            assert (r.key in on_front) == (not dominated)
        assert all(r.status == "ok" for r in records if r.key in on_front)  # ... and only those
        assert [m.rank for m in front] == list(range(1, len(front) + 1))
        assert [(m.n_params, -m.accuracy) for m in front] == sorted((m.n_params, -m.accuracy) for m in front)


def test_two_objective_front_rises_with_size():
    front = pareto_front([record("a", 0.5, 10), record("b", 0.7, 20), record("c", 0.6, 30),
                          record("d", 0.7, 25), record("e", 0.9, 40)], ["accuracy", "n_params"])
    assert [m.key for m in front] == ["a", "b", "e"]


def test_hypervolume_closed_form():
    assert hypervolume([(0.8, 25)], 100) == pytest.approx(0.8 * 0.75)
    # two steps: 0.5 over [10, 100] and a further 0.3 over [40, 100]
    assert hypervolume([(0.5, 10), (0.8, 40), (0.4, 50)], 100) == pytest.approx(0.5 * 0.9 + 0.3 * 0.6)
    assert hypervolume([], 100) == 0.0
    assert hypervolume([(0.9, 100)], 100) == 0.0  # the reference network adds nothing


def test_hypervolume_by_generation_grows():
    records = [record("a", 0.5, 10, generation=0), record("b", 0.8, 40, generation=1),
               record("c", 0.2, 5, generation=1, status="failed"), record("d", 0.4, 50, generation=2)]
    assert hypervolume_by_generation(records, 100) == [
        (0, pytest.approx(0.45)), (1, pytest.approx(0.45 + 0.18)), (2, pytest.approx(0.63))]


def test_round_trip_and_malformed_file(tmp_path):
    front = pareto_front([record(f"k{i}", 0.1 * i, 5 * i + 3) for i in range(1, 6)], ["accuracy", "n_params"])
    path = tmp_path / "pareto.csv"
    write_pareto(path, front)
    assert read_pareto(path) == front
    assert path.read_text().splitlines()[0] == ",".join(COLUMNS)
    path.write_text("rank,key\n1,x\n")
    with pytest.raises(CheckpointError, match="pareto.csv: columns"):
        read_pareto(path)
    path.write_text(",".join(COLUMNS) + "\n1,k,0101,high,3,1,0.5,0\n")
    with pytest.raises(CheckpointError, match="malformed row"):
        read_pareto(path)
    with pytest.raises(CheckpointError, match="missing"):
        read_pareto(tmp_path / "none.csv")
