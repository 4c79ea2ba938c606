"""``ga_nas.study``: a study of three seeds of the small config, its aggregates against the run
directories read by hand, a study interrupted and continued against a straight one."""

from __future__ import annotations

import json
import math
import statistics
from pathlib import Path

import pytest
from run_helpers import small_config

from ga_nas.storage.records import HOW_FIELDS
from ga_nas.study import Baseline, StudyFolder, continue_study, run_study
from ga_nas.study.execute import SilentStudy
from ga_nas.study.stats import Z_95

INLINE = {"runner.backend": "inline", "runner.workers": 1}
SEEDS = (11, 12, 13)


def config():
    return small_config(**INLINE)


# ---------------------------------------------------------------------------------------------
# by hand: the run directories' own files, read with json and csv, the formulas written out
# ---------------------------------------------------------------------------------------------
def _journal(run_dir: Path) -> dict[str, dict]:
    out = {}
    for line in (run_dir / "evaluations.jsonl").read_text().splitlines():
        record = json.loads(line)
        out.setdefault(record["key"], record)
    return out


def _winner(run_dir: Path) -> dict:
    best = json.loads((run_dir / "run.json").read_text())["best"]
    return {**best, "architecture": _journal(run_dir)[best["key"]]["architecture"]}


def _last_population(run_dir: Path) -> list[dict]:
    return [m["architecture"] for m in json.loads((run_dir / "generations.json").read_text())[-1]["members"]]


def _wilson(p: float, n: int) -> tuple[float, float]:
    z = Z_95
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def _quartiles(values: list[float]) -> tuple[float, float, float]:
    q1, median, q3 = statistics.quantiles(values, n=4, method="inclusive")  # R's type 7, numpy's default
    return q1, median, q3


def test_a_study_of_three_seeds_writes_an_ordinary_run_per_seed(straight):
    out, result = straight
    assert result.status == "finished" and result.actions == {"start": 6, "resume": 0, "reuse": 0}
    info = StudyFolder(out).read()
    assert info.seeds == SEEDS and [r.run_dir for r in info.runs][:3] == [f"runs/seed-{s}" for s in SEEDS]
    for seed in SEEDS:
        run = json.loads((out / "runs" / f"seed-{seed}" / "run.json").read_text())
        assert run["status"] == "finished" and run["config"]["seed"] == seed
    assert sorted(p.name for p in (out / "tables").iterdir()) == sorted(
        ["inputs.csv", "hidden.csv", "activations.csv", "summary.csv", "winners.csv", "baselines.csv", "fitness.csv"])
    assert sorted(p.name for p in (out / "figures").iterdir()) == sorted(
        ["inputs.png", "hidden.png", "activations.png", "fitness.png", "errors.png"])
    assert json.loads((out / "study.json").read_text())["aggregates"] == result.aggregates


def test_the_aggregates_equal_those_computed_from_the_run_directories_by_hand(straight):
    out, result = straight
    agg = result.aggregates
    runs = [out / "runs" / f"seed-{s}" for s in SEEDS]
    winners = [_winner(r) for r in runs]
    # inputs of the winners: k of 3, Wilson
    for row in agg["winners"]["inputs"]:
        k = sum(row["input"] in w["architecture"]["inputs"] for w in winners)
        assert (row["k"], row["n"]) == (k, 3)
        assert (row["low"], row["high"]) == pytest.approx(_wilson(k / 3, 3), abs=1e-12)
    # hidden nodes of the winners
    for i, row in enumerate(agg["winners"]["hidden"]):
        sizes = [(w["architecture"]["hidden"] + [0, 0])[i] for w in winners]
        assert row["counts"] == {str(n): sizes.count(n) for n in sorted(set(sizes))}
        assert (row["q1"], row["median"], row["q3"]) == pytest.approx(_quartiles(sizes))
    # output activation of the winners
    for row in (r for r in agg["winners"]["activations"] if r["layer"] == "output"):
        assert row["k"] == sum(w["architecture"]["output_activation"] == row["activation"] for w in winners)
    # best fitness and test errors: median and quartiles
    fitness = [w["fitness"] for w in winners]
    summary = agg["winners"]["fitness"]
    assert (summary["q1"], summary["median"], summary["q3"]) == pytest.approx(_quartiles(fitness), abs=1e-15)
    for output in ("alpha", "mu_u"):
        errors = [w["errors"]["test"][output] for w in winners]
        summary = agg["winners"]["errors"]["test"][output]
        assert (summary["q1"], summary["median"], summary["q3"]) == pytest.approx(_quartiles(errors), abs=1e-15)
    # the last populations: the mean over the seeds of each population's share, the interval over 3 seeds
    pops = [_last_population(r) for r in runs]
    for row in agg["last_populations"]["inputs"]:
        shares = [sum(row["input"] in a["inputs"] for a in p) / len(p) for p in pops]
        assert row["share"] == pytest.approx(sum(shares) / 3)
        assert (row["low"], row["high"]) == pytest.approx(_wilson(sum(shares) / 3, 3))
        assert (row["members_k"], row["members_n"]) == (sum(s * len(p) for s, p in zip(shares, pops, strict=True)), 18)
    sizes = [(a["hidden"] + [0])[0] for p in pops for a in p]
    assert agg["last_populations"]["hidden"][0]["counts"] == {str(n): sizes.count(n) for n in sorted(set(sizes))}


def test_the_baseline_is_one_training_of_the_fixed_network_per_seed(straight):
    out, result = straight
    (baseline,) = result.aggregates["baselines"]
    assert baseline["name"] == "3-3tanh-2linear" and baseline["n_runs"] == 3
    for seed in SEEDS:
        run_dir = out / "baselines" / "3-3tanh-2linear" / f"seed-{seed}"
        journal = _journal(run_dir)
        assert list(journal) == ["in=Fy+Mz+Fz|h=3:tanh|out=alpha+mu_u:linear"]
        (record,) = journal.values()
        row = next(r for r in baseline["runs"] if r["seed"] == seed)
        assert row["errors"]["test"] == record["errors"]["test"]


class _StopAt(SilentStudy):
    """Ctrl-C after the first run has finished and again in the second's second generation."""

    def __init__(self) -> None:
        self.ended: list[str] = []

    def on_run_end(self, label, state) -> None:
        self.ended.append(label)
        if len(self.ended) == 1:
            raise KeyboardInterrupt

    def on_generation(self, label, row) -> None:
        if label == "seed 12" and row.generation == 1:
            raise KeyboardInterrupt


def test_killed_after_the_first_run_and_resumed_it_equals_a_straight_study(straight, tmp_path):
    out = tmp_path / "study"
    stop = _StopAt()
    with pytest.raises(KeyboardInterrupt):
        run_study(config(), 3, out=out, workers=1, baselines=[Baseline((3,))], progress=stop)
    assert json.loads((out / "runs" / "seed-11" / "run.json").read_text())["status"] == "finished"
    assert not (out / "runs" / "seed-12").exists()
    with pytest.raises(KeyboardInterrupt):  # the second run stops in its second generation
        run_study(config(), 3, out=out, workers=1, baselines=[Baseline((3,))], progress=stop)
    assert json.loads((out / "runs" / "seed-12" / "run.json").read_text())["status"] == "interrupted"
    result = continue_study(out, workers=1)  # from the folder alone: reuse, resume, start
    assert result.actions == {"start": 4, "resume": 1, "reuse": 1}
    assert result.status == "finished"
    assert result.aggregates == straight[1].aggregates
    for name in ("winners.csv", "summary.csv", "inputs.csv", "fitness.csv"):
        assert (out / "tables" / name).read_bytes() == (straight[0] / "tables" / name).read_bytes()


def test_a_finished_study_run_again_changes_nothing_but_gains_seeds(straight, tmp_path):
    import shutil

    out = tmp_path / "study"
    shutil.copytree(straight[0], out)
    again = run_study(config(), 3, out=out, workers=1)
    assert again.actions == {"start": 0, "resume": 0, "reuse": 6} and again.aggregates == straight[1].aggregates
    more = run_study(config(), 4, out=out, workers=1)
    assert more.actions == {"start": 2, "resume": 0, "reuse": 6}
    assert more.aggregates["seeds"] == [11, 12, 13, 14] and more.aggregates["baselines"][0]["n_runs"] == 4


def test_a_study_run_equals_the_plain_run_of_its_seed(straight, tmp_path):
    """The study's run of seed 12 (its data read from the study's cache) is ``ga-nas run`` with seed 12."""
    from ga_nas.runner import start_run

    plain = tmp_path / "plain"
    start_run(small_config(seed=12, **INLINE), plain, handle_signals=False)
    studied = straight[0] / "runs" / "seed-12"
    assert (straight[0] / "data").is_dir()  # the runs generated their data once
    info = [json.loads((d / "run.json").read_text()) for d in (plain, studied)]
    for field in ("config_hash", "data_fingerprint", "data_digest", "best", "evaluations"):
        assert info[0][field] == info[1][field], field
    how = (*HOW_FIELDS, "sha256")
    records = [[{k: v for k, v in json.loads(line).items() if k not in how}
                for line in (d / "evaluations.jsonl").read_text().splitlines()] for d in (plain, studied)]
    assert records[0] == records[1]
