"""The search benchmark at equal compute: every contender runs end to end on a tiny problem within
its epoch budget, and the trainings cache keeps continued trainings apart from straight ones."""

from __future__ import annotations

import copy
import importlib.util
import json
import sys

import numpy as np
import pytest
import yaml
from run_helpers import SMALL_RUN
from testpaths import REPO_ROOT

from ga_nas.encoding import Architecture

pytest.importorskip("scipy")
_spec = importlib.util.spec_from_file_location("search_peers", REPO_ROOT / "bench" / "search_peers.py")
search_peers = sys.modules.get("search_peers") or importlib.util.module_from_spec(_spec)
if "search_peers" not in sys.modules:
    sys.modules["search_peers"] = search_peers
    _spec.loader.exec_module(search_peers)
import search_budget  # noqa: E402  (bench/, on the path once search_peers is loaded)

EPOCHS, BUDGET = 6, 240
FIDELITY = search_budget.Fidelity(min_epochs=2, eta=3, bracket=9)
#: the package each peer needs
NEEDS = {"tpe": "optuna", "optuna_nsga2": "optuna", "tpe_hyperband": "optuna", "tpe_sh": "optuna", "dehb": "dehb"}


@pytest.fixture(scope="module")
def problem(tmp_path_factory):
    doc = copy.deepcopy(SMALL_RUN)
    doc["training"] = {"kind": "lm", "epochs": EPOCHS, "restarts": 2}
    doc["runner"] = {"backend": "inline", "workers": 1}
    path = tmp_path_factory.mktemp("tiny") / "tiny.yaml"
    path.write_text(yaml.safe_dump(doc))
    return search_peers.load_problem(path)


def test_the_rungs_rise_by_eta_to_the_full_epochs():
    assert search_budget.rungs(25, 3, 200) == (25, 75, 200)
    assert search_budget.rungs(2, 3, 6) == (2, 6)
    assert search_budget.rungs(200, 3, 200) == (200,)
    with pytest.raises(ValueError, match="eta"):
        search_budget.rungs(25, 1, 200)


def test_a_curve_on_the_grid_is_the_best_so_far_and_zero_before_the_first_full_network():
    curve = [(10, 0.0), (30, 0.5), (60, 0.7)]
    grid = np.array([0.0, 10.0, 29.0, 30.0, 100.0])
    assert search_budget.on_grid(curve, grid).tolist() == [0.0, 0.0, 0.0, 0.5, 0.7]
    assert search_budget.on_grid([], grid).tolist() == [0.0] * 5


@pytest.mark.parametrize("method", search_peers.METHODS)
def test_every_contender_runs_within_its_epoch_budget(problem, method, monkeypatch):
    if method in NEEDS:
        pytest.importorskip(NEEDS[method], reason=f"{method} needs the {NEEDS[method]} package")
    monkeypatch.setattr(search_budget, "STALE_LIMIT", 30)  # the tiny space is soon exhausted
    result = search_peers.run_one(problem, method, seed=1, budget_epochs=BUDGET, fidelity=FIDELITY)
    # a training starts only while the total is below the budget: it ends at most one training over
    # (a training spends at most restarts x full epochs)
    assert 0 < result["epochs_spent"] <= BUDGET + 2 * EPOCHS
    assert result["epochs_spent"] == result["epoch_curve"][-1][0]
    assert [e for e, _ in result["epoch_curve"]] == sorted(e for e, _ in result["epoch_curve"])
    assert 0 < result["best_fitness"] == max(f for _, f in result["epoch_curve"])
    assert result["full_trainings"] >= 1 and result["best_key"] is not None
    best = [r for (s, k, c), r in problem.trained.items() if s == 1 and k == result["best_key"]
            and problem.is_full(r) and float(r["fitness"]) == result["best_fitness"]]
    assert best, "the answer is a full-fidelity training of the best network"


def test_the_multi_fidelity_ga_is_told_the_rung_each_network_reached(problem, monkeypatch):
    from ga_nas.evolution import GeneticAlgorithm

    told = []
    tell = GeneticAlgorithm.tell

    def spy(self, fitness, accuracy=None, fidelities=None):
        told.append(dict(fidelities or {}))
        return tell(self, fitness, accuracy, fidelities)

    monkeypatch.setattr(GeneticAlgorithm, "tell", spy)
    result = search_peers.run_one(problem, "ga_sh", seed=2, budget_epochs=BUDGET, fidelity=FIDELITY)
    levels = [v for generation in told for v in generation.values()]
    assert told and set(levels) <= {2.0, float(EPOCHS)} and 2.0 in levels
    assert result["full_trainings"] < result["trainings"]  # some networks stopped at rung 0


def test_the_cache_keeps_a_continued_training_apart_from_a_straight_one(problem, tmp_path):
    layout = problem.layout
    arch = layout.decode(layout.encode(Architecture(layout.inputs, layout.outputs, [3], ["tanh"])))
    straight = problem.train(7, arch)
    first = problem.train(7, arch, (2,))
    continued = problem.train(7, arch, (2, EPOCHS))
    assert {c for (s, k, c) in problem.trained if (s, k) == (7, arch.key)} == {(EPOCHS,), (2,), (2, EPOCHS)}
    assert straight is problem.train(7, arch, (EPOCHS,)) and continued is problem.train(7, arch, (2, EPOCHS))
    assert first["fidelity"] == 2 and first["resume"] is not None and "resume" not in straight
    # the continuation is the straight training, at the cost of the epochs after rung 2 only
    assert (continued["fitness"], continued["errors"], continued["epochs"]) == (
        straight["fitness"], straight["errors"], straight["epochs"])
    assert first["epochs_spent"] + continued["epochs_spent"] == straight["epochs_spent"]
    path = tmp_path / "cache.json"
    problem.save_cache(path)
    fresh = search_peers.Problem(problem.config, problem.layout, problem.context, problem.max_params)
    assert fresh.load_cache(path) == len(problem.trained)
    assert fresh.trained[(7, arch.key, (EPOCHS,))]["fitness"] == straight["fitness"]
    assert fresh.trained[(7, arch.key, (2, EPOCHS))]["fitness"] == continued["fitness"]
    # an older cache file (no chain) holds straight trainings only
    entries = json.loads(path.read_text())
    old = [{k: v for k, v in e.items() if k != "bench_chain"} for e in entries if e["bench_chain"] == [EPOCHS]]
    path.write_text(json.dumps(old))
    older = search_peers.Problem(problem.config, problem.layout, problem.context, problem.max_params)
    older.load_cache(path)
    assert all(c == (EPOCHS,) for (_, _, c) in older.trained)


def test_a_budget_charges_a_training_once_and_refuses_one_not_continued_from_its_own(problem):
    arch = problem.layout.decode(problem.layout.random(np.random.default_rng(5)))
    budget = search_budget.Budget(problem, 8, epochs=10_000)
    record = budget.evaluate(arch, (2,))
    spent = budget.epochs_spent
    assert spent == record["epochs_spent"]
    assert budget.evaluate(arch, (2,)) is record and budget.epochs_spent == spent  # asked again: free
    other = search_budget.Budget(problem, 8, epochs=10_000)
    with pytest.raises(ValueError, match="its own trainings"):
        other.evaluate(arch, (2, EPOCHS))


def test_the_equal_compute_pairs_and_the_quartile_curves():
    import search_report

    results = [{"method": "ga_sh@1/3", "seed": s, "best_fitness": 0.9 + s / 100, "epochs_spent": 100,
                "epoch_curve": [(50, 0.5), (100, 0.9 + s / 100)]} for s in (1, 2, 3, 4)]
    results += [{"method": "tpe", "seed": s, "best_fitness": 0.92, "epochs_spent": 300,
                 "epoch_curve": [(300, 0.92)]} for s in (1, 2, 3, 4)]
    _, rows = search_report.paired_table(results)
    row = next(r for r in rows if (r["a"], r["b"]) == ("ga_sh@1/3", "tpe"))
    assert (row["wins"], row["ties"], row["losses"]) == (2, 1, 1)
    assert search_report.label("ga_sh@1/3") == "ga-nas GA, successive halving at 1/3 of the epochs"
    x, (q1, med, q3) = search_report.curve_quartiles(results[:4], np.array([0.0, 50.0, 100.0, 300.0]))
    assert x.tolist() == [0.0, 50.0, 100.0]  # cut at the epochs the seeds spent
    assert med.tolist() == pytest.approx([0.0, 0.5, 0.925]) and q1[2] <= med[2] <= q3[2]


def test_set_overrides_a_value_of_the_problem_and_a_bad_key_is_refused_with_its_name(tmp_path, capsys):
    doc = copy.deepcopy(SMALL_RUN)
    doc["training"] = {"kind": "lm", "epochs": EPOCHS, "restarts": 2}
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(doc))
    changed = search_peers.load_problem(path, ["ga.population=8"])
    assert changed.config.ga.population == 8 != search_peers.load_problem(path).config.ga.population
    args = search_peers.parse_args(["--config", str(path), "--set", "ga.nope=1", "--methods", "ga_sh"])
    with pytest.raises(SystemExit) as stop:
        search_peers.run_all(args)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "ga.nope" in err and "population" in err  # the key and what is allowed
