"""The report's Pareto figure: the front of pareto.csv, the chosen member, hypervolume per generation."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ga_nas.report import read_run
from ga_nas.report.evolution import search_space_of
from ga_nas.report.plots import _pareto_of
from ga_nas.storage.pareto import hypervolume, read_pareto


def test_the_figure_shows_the_front_the_chosen_member_and_the_hypervolume(three_generations):
    snapshot = read_run(three_generations)
    front = read_pareto(three_generations / "pareto.csv")
    ranking = snapshot.ranking()
    fig = _pareto_of(snapshot, search_space_of(snapshot.config), ranking)
    ax, hv_ax = fig.axes
    front_line = next(line for line in ax.lines if str(line.get_label()).startswith("Pareto front"))
    assert list(front_line.get_xdata()) == [m.n_params for m in front]
    assert list(front_line.get_ydata()) == [m.accuracy for m in front]
    star = next(c for c in ax.collections if c.get_label().startswith("chosen member"))
    assert star.get_offsets().tolist() == [[ranking[0].n_params, ranking[0].accuracy]]

    # hypervolume after each generation: of everything evaluated up to it, reference = the largest network
    records = [json.loads(line) for line in (three_generations / "evaluations.jsonl").read_text().splitlines()]
    largest = 3 * 3 + 3 + 3 * 1 + 1 + 1 * 2 + 2  # 3 inputs, hidden 3 and 1, 2 outputs
    (hv_line,) = hv_ax.lines
    assert list(hv_line.get_xdata()) == [0, 1, 2]
    expected = [hypervolume([(r["accuracy"], r["n_params"]) for r in records
                             if r["generation"] <= g and r["status"] == "ok"], largest) for g in range(3)]
    assert np.asarray(hv_line.get_ydata()) == pytest.approx(expected)
    assert all(b >= a for a, b in zip(expected, expected[1:], strict=False))
