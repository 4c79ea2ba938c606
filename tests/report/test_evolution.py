"""The numbers behind the parameter-evolution figure (Fig. 5.23), on populations counted by hand."""

from __future__ import annotations

import math

from ga_nas.encoding import Architecture
from ga_nas.report import parameter_evolution, search_space_of
from ga_nas.report.plots import accuracy_size_figure, fitness_figure, parameter_figure, render_png
from ga_nas.storage.populations import Population

INPUTS = ("Fy", "Mz", "Fz")


def member(inputs, hidden, activations, output, fitness):
    arch = Architecture(tuple(inputs), ("alpha", "mu"), tuple(hidden), tuple(activations), output)
    return {"key": arch.key, "architecture": arch.to_dict(), "fitness": fitness, "n_params": arch.n_params}


A = member(["Fy", "Mz", "Fz"], [4, 2], ["tanh", "logistic"], "linear", 0.9)
B = member(["Fy"], [3], ["tanh"], "tanh", 0.5)
C = member(["Fy", "Mz"], [], [], "linear", 0.7)
D = member(["Mz"], [3], ["logistic"], "linear", 0.9)  # ties with A; A's key is smaller
E = member(["Fz"], [], [], "logistic", 0.2)

def population(generation, members):
    """A generation as the reader gives it (generations.json read through its type)."""
    return Population.from_json({"generation": generation, "members": [
        {**m, "genome": "0", "origin": "offspring"} for m in members]})


POPULATIONS = [
    population(0, [A, B, C, D]),
    population(1, []),  # nothing to count: left out
    population(2, [C, E]),
]


def test_counts_shares_and_best_member_per_generation():
    ev = parameter_evolution(POPULATIONS, candidate_inputs=INPUTS, n_hidden_layers=2)
    assert ev.generations == (0, 2) and ev.n_members == (4, 2)
    assert A["key"] < D["key"] and ev.best_keys == (A["key"], C["key"]) and ev.best_fitness == (0.9, 0.7)

    assert ev.n_inputs.counts == ({1: 2, 2: 1, 3: 1}, {1: 1, 2: 1})
    assert ev.n_inputs.mean == (7 / 4, 3 / 2) and ev.n_inputs.best == (3, 2)
    assert ev.input_use == {"Fy": (3 / 4, 1 / 2), "Mz": (3 / 4, 1 / 2), "Fz": (1 / 4, 1 / 2)}
    assert ev.best_inputs == {"Fy": (True, True), "Mz": (True, True), "Fz": (True, False)}

    h1, h2 = ev.hidden
    assert h1.counts == ({0: 1, 3: 2, 4: 1}, {0: 2}) and h1.mean == (10 / 4, 0.0) and h1.best == (4, 0)
    assert h2.counts == ({0: 3, 2: 1}, {0: 2}) and h2.best == (2, 0)

    # activations: shares among the members that have the layer
    assert ev.activations["hidden 1"]["tanh"][0] == 2 / 3 and ev.activations["hidden 1"]["logistic"][0] == 1 / 3
    assert ev.activations["hidden 1"]["linear"][0] == 0.0
    assert ev.activations["hidden 2"]["logistic"][0] == 1.0
    assert all(math.isnan(ev.activations[layer][act][1]) for layer in ("hidden 1", "hidden 2")
               for act in ("linear", "logistic", "tanh"))  # no member of generation 2 has a hidden layer
    assert ev.activations["output"]["linear"] == (3 / 4, 1 / 2)
    assert ev.activations["output"]["logistic"] == (0.0, 1 / 2)
    assert ev.best_activations == {
        "hidden 1": ("tanh", None), "hidden 2": ("logistic", None), "output": ("linear", "linear"),
    }


def test_search_space_from_a_run_config():
    config = {
        "data": {"inputs": list(INPUTS)},
        "encoding": {"hidden1": {"min": 0, "max": 16}, "hidden2": {"min": 0, "max": 0},
                     "activations": {"hidden": ["tanh"], "output": ["linear", "tanh"]}},
    }
    space = search_space_of(config)
    assert space["n_hidden_layers"] == 1 and space["hidden_max"] == [16]
    assert space["candidate_inputs"] == list(INPUTS) and space["output_activations"] == ["linear", "tanh"]
    ev = parameter_evolution(POPULATIONS, candidate_inputs=INPUTS, n_hidden_layers=1, hidden_activations=["tanh"])
    assert len(ev.hidden) == 1 and ev.layer_names == ("hidden 1", "output")
    share = ev.activations["hidden 1"]["tanh"]
    assert list(ev.activations["hidden 1"]) == ["tanh"] and share[0] == 2 / 3 and math.isnan(share[1])


def test_the_figures_draw_any_amount_of_data():
    empty = parameter_evolution([], candidate_inputs=INPUTS)
    for fig in (
        fitness_figure([]),
        fitness_figure([{"generation": 0, "max_fitness": 0.9, "mean_fitness": 0.6, "min_fitness": 0.2}], n_generations=20),
        parameter_figure(empty),
        parameter_figure(parameter_evolution(POPULATIONS, candidate_inputs=INPUTS), hidden_max=[4, 2]),
        accuracy_size_figure([]),
        accuracy_size_figure(population(0, [{**A, "accuracy": 0.8, "status": "ok"}]).members, best_key=A["key"]),
    ):
        assert render_png(fig)[:8] == b"\x89PNG\r\n\x1a\n"
