"""Multi-objective runs (ga.selection: nsga2): reproducible, resumable, and their front on disk.

Also: ``pareto.csv`` of every run is the non-dominated set of its journal, ``ga-nas status``
lists it, and ``ga-nas export --member pareto:K | pareto:max_params=N`` picks from it.
"""

from __future__ import annotations

import csv
import json
import re

import pytest
from run_helpers import small_config

from ga_nas.runner import resume_run, start_run
from ga_nas.storage.history import TIMING_COLUMNS
from ga_nas.storage.pareto import dominates, read_pareto

NSGA2 = {"ga.selection": {"kind": "nsga2"}, "ga.generations": 3, "ga.elitism": 2}


def outcome(run_dir):
    from safetensors.numpy import load_file

    with open(run_dir / "history.csv") as fh:
        history = [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in csv.DictReader(fh)]
    weights = {
        p.parent.name: {k: v.tolist() for k, v in load_file(p).items()}
        for p in sorted((run_dir / "weights").glob("*/model.safetensors"))
    }
    return {
        "history": history,
        "populations": json.loads((run_dir / "generations.json").read_text()),
        "pareto": (run_dir / "pareto.csv").read_text(),
        "best": json.loads((run_dir / "run.json").read_text())["best"],
        "weights": weights,
    }


def journal(run_dir):
    return [json.loads(line) for line in (run_dir / "evaluations.jsonl").read_text().splitlines()]


@pytest.fixture(scope="module")
def nsga2_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("nsga2") / "straight"
    start_run(small_config(**NSGA2, **{"runner.backend": "inline", "runner.workers": 1}), run_dir, handle_signals=False)
    return run_dir


@pytest.mark.multiprocess
def test_one_and_two_workers_and_resume_give_the_same_run(nsga2_run, tmp_path):
    two = tmp_path / "two"
    start_run(small_config(**NSGA2, **{"runner.workers": 2}), two, handle_signals=False)
    assert outcome(two) == outcome(nsga2_run)

    split = tmp_path / "split"
    start_run(small_config(**{**NSGA2, "ga.generations": 1}, **{"runner.workers": 2}), split, handle_signals=False)
    resume_run(split, generations=3, workers=1, backend="inline", handle_signals=False)
    assert outcome(split) == outcome(nsga2_run)
    assert len(journal(split)) == len(journal(nsga2_run))  # nothing trained twice


def test_pareto_csv_is_the_non_dominated_set_of_the_journal(nsga2_run):
    records = journal(nsga2_run)
    front = read_pareto(nsga2_run / "pareto.csv")
    ok = [r for r in records if r["status"] == "ok"]

    def vec(r):
        return (r["accuracy"], r["n_params"])

    listed = {m.key for m in front}
    for r in ok:
        assert (r["key"] in listed) == (not any(dominates(vec(o), vec(r), (1.0, -1.0)) for o in ok)), r["key"]
    by_key = {r["key"]: r for r in records}
    for m in front:  # the row holds the journal's figures
        r = by_key[m.key]
        assert (m.genome, m.accuracy, m.n_params, m.fitness, m.generation) == (
            r["genome"], r["accuracy"], r["n_params"], r["fitness"], r["generation"])
        assert m.n_inputs == len(r["architecture"]["inputs"])
    # a multi-objective run keeps the network of every front member
    from ga_nas.storage.run_dir import weights_slug

    kept = {p.name for p in (nsga2_run / "weights").iterdir()}
    assert {weights_slug(k) for k in listed} <= kept


def test_single_objective_runs_write_the_front_too(tmp_path):
    run_dir = tmp_path / "single"
    start_run(small_config(**{"ga.generations": 1, "runner.backend": "inline", "runner.workers": 1}), run_dir,
              handle_signals=False)
    front = read_pareto(run_dir / "pareto.csv")
    assert front and front[0].n_params == min(r["n_params"] for r in journal(run_dir) if r["status"] == "ok")


def test_status_lists_the_front(nsga2_run, cli):
    front = read_pareto(nsga2_run / "pareto.csv")
    code, out, err = cli("status", nsga2_run)
    assert code == 0, err
    assert f"Pareto front ({len(front)} member(s), objectives accuracy, n_params" in out
    for m in front:
        assert re.search(rf"^\s+{m.rank}\s+{m.n_params}\s+{m.n_inputs}\s+.*{re.escape(m.key)}$", out, re.M)
    code, out, _ = cli("status", nsga2_run, "--json")
    assert [m["key"] for m in json.loads(out)["pareto"]] == [m.key for m in front]


def test_export_member_pareto_k_and_max_params(nsga2_run, tmp_path, cli):
    front = read_pareto(nsga2_run / "pareto.csv")
    assert len(front) >= 2
    for k in (1, len(front)):
        code, out, err = cli("export", nsga2_run, "--member", f"pareto:{k}", "--out", tmp_path / f"k{k}", "--json")
        assert code == 0, err
        assert json.loads(out)["key"] == front[k - 1].key
    # at most N parameters: the most accurate such network (the member just below the next one up)
    budget = front[1].n_params - 1
    code, out, err = cli("export", nsga2_run, "--member", f"pareto:max_params={budget}", "--out", tmp_path / "n",
                         "--json")
    assert code == 0, err
    ok = [r for r in journal(nsga2_run) if r["status"] == "ok" and r["n_params"] <= budget]
    assert json.loads(out)["key"] == max(ok, key=lambda r: r["accuracy"])["key"] == front[0].key


@pytest.mark.parametrize("spec", ["pareto:0", "pareto:99", "pareto:max_params=1", "pareto:max_params=-5"])
def test_bad_k_or_n_exits_2_with_the_fronts_size_and_range(nsga2_run, tmp_path, cli, spec):
    front = read_pareto(nsga2_run / "pareto.csv")
    code, out, err = cli("export", nsga2_run, "--member", spec, "--out", tmp_path / "out")
    assert code == 2 and out == ""
    assert f"the front has {len(front)} member(s): pareto:1 to pareto:{len(front)}, " in err
    assert f"{front[0].n_params} to {front[-1].n_params} parameters" in err
    assert len(err.strip().splitlines()) == 1 and err.startswith("ga-nas: error:")
    assert not (tmp_path / "out").exists()


def test_a_malformed_pareto_spec_says_the_forms(nsga2_run, tmp_path, cli):
    code, _, err = cli("export", nsga2_run, "--member", "pareto:smallest", "--out", tmp_path / "out")
    assert code == 2 and "expected pareto:K" in err and "pareto:max_params=N" in err


@pytest.mark.slow
def test_dask_gives_the_same_multiobjective_run(nsga2_run, tmp_path):
    run_dir = tmp_path / "dask"
    changes = {"runner.backend": "dask", "runner.workers": 2, "runner.scheduler": "local"}
    start_run(small_config(**NSGA2, **changes), run_dir, handle_signals=False)
    assert outcome(run_dir) == outcome(nsga2_run)
