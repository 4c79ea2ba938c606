"""Warnings with the numbers for settings that cannot pay off; none for sensible ones."""

from __future__ import annotations

import pytest

from ga_nas.config import validate
from ga_nas.config.run import RunConfig
from ga_nas.encoding import Architecture, GenomeLayout
from ga_nas.models.layout import ParameterLayout
from ga_nas.runner.guards import cost_warnings, largest_architecture, lm_workspace_bytes

DOC = {
    "name": "x", "seed": 1,
    "data": {"path": "/d.csv", "inputs": ["Fy", "Mz", "Fz"], "outputs": ["alpha", "mu_u"]},
    "encoding": {"hidden1": {"max": 16}, "hidden2": {"max": 8}},
}


def _config(**changes):
    doc = {k: (dict(v) if isinstance(v, dict) else v) for k, v in DOC.items()}
    for dotted, value in changes.items():
        section, key = dotted.split(".", 1)
        node = doc.setdefault(section, {})
        *path, last = key.split(".")
        for p in path:
            node = node.setdefault(p, {})
        node[last] = value
    config = validate(RunConfig, doc)
    return config, GenomeLayout.from_config(config.encoding, config.data.inputs, config.data.outputs)


def test_sensible_settings_give_no_warning():
    config, layout = _config()
    assert cost_warnings(config, layout, 2000, cores=2, memory=8 * 2**30) == []


def test_more_workers_than_cores():
    config, layout = _config(**{"runner.workers": 64})
    (warning,) = cost_warnings(config, layout, 2000, cores=2, memory=8 * 2**30)
    assert "runner.workers = 64" in warning and "2 CPU core(s)" in warning
    config, layout = _config(**{"runner.workers": 64, "runner.backend": "dask", "runner.scheduler": "tcp://h:8786"})
    assert cost_warnings(config, layout, 2000, cores=2, memory=8 * 2**30) == []  # a remote cluster's cores


def test_a_population_larger_than_the_search_space():
    config, layout = _config(**{"ga.population": 100_000})
    (warning,) = cost_warnings(config, layout, 2000, cores=2, memory=8 * 2**30)
    assert f"only {layout.n_architectures:,} distinct networks" in warning and "100,000" in warning


def test_a_network_whose_jacobian_does_not_fit_in_memory():
    config, layout = _config(**{"encoding.hidden1.max": 5000})
    arch = largest_architecture(layout)
    assert arch.hidden == (5000, 8) and arch.inputs == ("Fy", "Mz", "Fz")
    need = lm_workspace_bytes(arch, 2000, config.training)
    p = ParameterLayout.of(arch).n_params
    assert p == 4 * 5000 + 5001 * 8 + 9 * 2
    assert need >= 3 * p * p * 8  # J^T J and its companions, float64
    (warning,) = cost_warnings(config, layout, 2000, cores=2, memory=8 * 2**30)
    assert "60,026 parameters" in warning and "Levenberg-Marquardt" in warning
    # Adam forms no Jacobian
    config, layout = _config(**{"encoding.hidden1.max": 5000, "training.kind": "adam"})
    assert cost_warnings(config, layout, 2000, cores=2, memory=8 * 2**30) == []


def test_the_cli_prints_the_warnings_before_the_run_and_quotes_its_hint(cli, tmp_path, monkeypatch):
    import numpy as np
    import pandas as pd

    rng = np.random.default_rng(0)
    pd.DataFrame({"a": rng.uniform(size=40), "b": rng.uniform(size=40)}).to_csv(tmp_path / "d.csv", index=False)
    (tmp_path / "c.yaml").write_text(
        "name: x\nseed: 1\ndata: {path: d.csv, inputs: [a], outputs: [b], split: {fractions: [0.6, 0.2, 0.2]}}\n"
        "encoding: {hidden1: {max: 1}, hidden2: {max: 0}, activations: {hidden: [tanh], output: [linear]}}\n"
        "training: {epochs: 2}\nga: {population: 8, generations: 1, immigrants: 0}\nrunner: {backend: inline}\n"
    )
    monkeypatch.chdir(tmp_path)
    code, out, err = cli("run", "c.yaml", "--run-dir", "my run")
    assert code == 0, err
    assert "warning: ga.population = 8 but the search space holds only 2 distinct networks" in out + err
    # the hint is shell-quoted: the path holds a space
    assert "export the winner with: ga-nas export 'my run' --out 'my run/export'" in out


@pytest.mark.parametrize("hidden", [(), (3,), (4, 2)])
def test_the_estimate_is_the_trainers_own(hidden):
    from ga_nas.config.training import LMConfig
    from ga_nas.training.kernels import workspace_bytes

    arch = Architecture(("a", "b"), ("y",), hidden, tuple("tanh" for _ in hidden), "linear")
    layout = ParameterLayout.of(arch)
    assert lm_workspace_bytes(arch, 100, LMConfig()) == workspace_bytes(layout, 100, 8)
