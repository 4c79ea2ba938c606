"""The report's figures: legends cover no point, the Pareto front's numbers do not overlap."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from figure_checks import drawn, overlapping_texts, points_under_legends

from ga_nas.report import read_run
from ga_nas.report.evolution import search_space_of
from ga_nas.report.plots import _pareto_of, accuracy_size_figure, pareto_figure, render_png
from ga_nas.storage.pareto import ParetoMember, read_pareto


def everywhere(n: int = 400) -> list[dict]:
    """Networks spread over the whole plot, corners included: any legend inside the axes covers some."""
    rng = np.random.default_rng(3)
    sizes = np.exp(rng.uniform(np.log(4), np.log(400), n)).round()
    return [{"key": f"k{i}", "n_params": int(s), "accuracy": float(a), "status": "ok"}
            for i, (s, a) in enumerate(zip(sizes, rng.uniform(0.3, 0.95, n), strict=True))]


def points(members: list[dict]) -> list[SimpleNamespace]:
    """The members as the figures read them (a record's or population member's attributes)."""
    return [SimpleNamespace(**m) for m in members]


def front_of(members: list[dict]) -> list[ParetoMember]:
    ordered = sorted(members, key=lambda m: (m["n_params"], -m["accuracy"]))
    front, best = [], -1.0
    for m in ordered:
        if m["accuracy"] > best:
            best = m["accuracy"]
            front.append(m)
    return [ParetoMember(rank=k, key=m["key"], genome="0", accuracy=m["accuracy"], n_params=m["n_params"],
                         n_inputs=1, fitness=m["accuracy"], generation=0) for k, m in enumerate(front, start=1)]


def front_labels(fig):
    """The display boxes of the front's numbers (texts of the left panel's annotations)."""
    renderer = drawn(fig)
    ax = fig.axes[0]
    labels = [t for t in ax.texts if t.get_text().isdigit()]
    return labels, [t.get_window_extent(renderer) for t in labels]


def test_no_legend_covers_a_point():
    members = everywhere()
    for fig in (
        accuracy_size_figure(points(members[:16]), evaluated=points(members), best_key=members[0]["key"]),
        pareto_figure(points(members), front_of(members), [(0, 0.5), (1, 0.6)], chosen_key=members[0]["key"]),
    ):
        assert points_under_legends(fig) == []


def test_the_figures_of_a_run_have_no_legend_over_a_point(three_generations):
    snapshot = read_run(three_generations)
    ranking = snapshot.ranking()
    records = list(snapshot.records.values())
    assert points_under_legends(accuracy_size_figure(snapshot.final_population, evaluated=records,
                                                     best_key=ranking[0].key)) == []
    fig = _pareto_of(snapshot, search_space_of(snapshot.config), ranking)
    assert points_under_legends(fig) == []
    labels, boxes = front_labels(fig)
    assert sorted(int(t.get_text()) for t in labels) == [m.rank for m in read_pareto(three_generations / "pareto.csv")]
    assert overlapping_texts(boxes) == []


@pytest.mark.parametrize("n", [30, 150])
def test_the_numbers_of_a_crowded_front_do_not_overlap(n):
    # a front of n members, one per size from 20 parameters on, within 0.06 of accuracy: 30 all get
    # their number; of 150 some cannot, and the figure says how many it left out
    members = [{"key": f"k{i}", "n_params": 20 + i, "accuracy": 0.8 + 0.06 * i / n, "status": "ok"}
               for i in range(n)]
    front = front_of(members)
    fig = pareto_figure(points(members), front, [(0, 0.5)], chosen_key=members[-1]["key"])
    labels, boxes = front_labels(fig)
    assert overlapping_texts(boxes) == []
    frame = fig.axes[0].get_window_extent(drawn(fig))
    assert all(frame.x0 <= b.x0 and b.x1 <= frame.x1 and frame.y0 <= b.y0 and b.y1 <= frame.y1 for b in boxes)
    shown, total = len(labels), len(front)
    assert total == n
    notes = [t.get_text() for t in fig.axes[0].texts if "left out" in t.get_text()]
    renderer = drawn(fig)
    note_boxes = [t.get_window_extent(renderer) for t in fig.axes[0].texts if "left out" in t.get_text()]
    assert overlapping_texts([*boxes, *note_boxes]) == []
    if n == 30:
        assert shown == total and notes == []
    else:
        assert 0 < shown < total
        assert notes == [f"{total - shown} of {total} numbers left out where the front is crowded "
                         "(pareto.csv lists every K)"]
    # saving draws the figure again: the places stay as checked
    render_png(fig)
    assert [b.bounds for b in front_labels(fig)[1]] == [b.bounds for b in boxes]
