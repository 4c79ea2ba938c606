"""Warnings with the numbers for settings that cannot pay off; none for sensible ones."""

from __future__ import annotations

import copy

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
    doc = copy.deepcopy(DOC)  # a shallow copy let encoding.hidden1.max of one test leak into the next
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


# -- refusals: what the machine cannot hold (issue 24) ------------------------------------------
def test_a_population_the_memory_cannot_hold_is_refused_with_the_key_and_the_estimate():
    from ga_nas.errors import ConfigError
    from ga_nas.runner.guards import check_sizes, population_bytes

    config, _ = _config(**{"ga.population": 100_000_000})
    need = population_bytes(config)
    assert need >= 100_000_000 * 20 * 1000  # at least 1 kB per member and generation (20 generations)
    with pytest.raises(ConfigError) as refused:
        check_sizes(config, memory=8 * 2**30)
    text = str(refused.value)
    assert text.startswith("ga.population = 100,000,000 with ga.generations = 20: the run would hold at least ")
    assert "GiB in memory" in text and "more than this machine's 8.0 GiB" in text
    # costly but possible: a warning, not a refusal
    config, layout = _config(**{"ga.population": 250_000})
    check_sizes(config, memory=8 * 2**30)
    warnings = cost_warnings(config, layout, 2000, cores=2, memory=8 * 2**30)
    assert any(w.startswith("ga.population = 250,000 with ga.generations = 20 holds about") for w in warnings)


@pytest.mark.parametrize("kind", ["lm", "adam"])
def test_an_encoding_whose_largest_network_cannot_train_in_memory_is_refused(kind):
    from ga_nas.errors import ConfigError
    from ga_nas.runner.guards import check_sizes

    config, _ = _config(**{"encoding.hidden1.max": 100_000_000, "training.kind": kind})
    with pytest.raises(ConfigError) as refused:
        check_sizes(config, 2000, memory=8 * 2**30)
    text = str(refused.value)
    assert text.startswith("encoding.hidden1.max = 100,000,000, encoding.hidden2.max = 8: the network "
                           "3-100000000(tanh)-8(tanh)-2(linear) (1,200,000,026 parameters) needs at least ")
    trainer = {"lm": "Levenberg-Marquardt", "adam": "Adam"}[kind]
    assert f"GiB for one {trainer} training, more than this machine's 8.0 GiB of memory" in text
    # the thesis' encoding fits; hidden1.max 5000 is too much for LM in 8 GiB (80 GiB), not for Adam
    check_sizes(_config()[0], 2000, memory=8 * 2**30)
    config, _ = _config(**{"encoding.hidden1.max": 5000, "training.kind": kind})
    if kind == "lm":
        with pytest.raises(ConfigError, match=r"needs at least 80\.\d GiB for one Levenberg-Marquardt training"):
            check_sizes(config, 2000, memory=8 * 2**30)
    else:
        check_sizes(config, 2000, memory=8 * 2**30)
    # an external cluster's workers are other machines: not refused for this one's memory
    config, _ = _config(**{"encoding.hidden1.max": 100_000_000, "runner.backend": "dask",
                           "runner.scheduler": "tcp://h:8786"})
    check_sizes(config, 2000, memory=8 * 2**30)


@pytest.mark.parametrize("setting", ["ga.population=100000000", "encoding.hidden1.max=100000000"])
def test_run_refuses_a_size_the_machine_cannot_hold_before_it_allocates(cli, tmp_path, setting):
    """Before issue 24: warned, then 1.3 GB and growing after 90 s, or 6 GB in 23 s."""
    import resource

    import yaml
    from run_helpers import SMALL_RUN

    path = tmp_path / "small.yaml"
    path.write_text(yaml.safe_dump(SMALL_RUN))
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # the peak of this process [KiB]
    code, out, err = cli("run", path, "--run-dir", tmp_path / "run", "-q", "--set", setting)
    grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("ga-nas: error: "), err
    key = setting.split("=")[0]
    assert f"{key} = 100,000,000" in err and "more than this machine's" in err and "nothing was started" in err
    assert not (tmp_path / "run").exists()
    assert grown < 500 * 1024, f"the peak memory grew by {grown / 1024:.0f} MiB"
