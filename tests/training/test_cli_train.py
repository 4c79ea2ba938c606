"""``ga-nas train`` end to end (in-process, through the ``cli`` fixture)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from ga_nas.models import load_network


@pytest.fixture
def data_file(tmp_path):
    def make(name: str = "d.csv", n: int = 160, edit=None):
        rng = np.random.default_rng(0)
        fz = rng.uniform(2000, 6000, n)
        alpha = rng.uniform(-0.1, 0.1, n)
        mu = rng.uniform(0.3, 1.2, n)
        frame = pd.DataFrame({
            "Fy": -mu * fz * np.tanh(10 * alpha / mu), "Mz": 1e-2 * fz * alpha, "Fz": fz,
            "alpha": alpha, "mu": mu,
            "split": np.array(["train", "train", "train", "val", "test"])[np.arange(n) % 5],
        })
        if edit is not None:
            frame = edit(frame)
        path = tmp_path / name
        frame.to_csv(path, index=False) if name.endswith(".csv") else frame.to_parquet(path)
        return path

    return make


BASE = ["--inputs", "Fy,Mz,Fz", "--outputs", "alpha,mu", "--hidden", "6", "--epochs", "20", "--threads", "1"]


def test_json_output_has_the_documented_keys(cli, data_file):
    code, out, err = cli("train", "--data", data_file(), *BASE, "--restarts", "2", "--json")
    assert code == 0, err
    doc = json.loads(out)  # one JSON object, nothing else on stdout
    for key in ("epochs", "stop_reason", "time_s", "time_per_epoch_s", "n_params"):
        assert key in doc
    assert doc["n_params"] == 4 * 6 + 7 * 2
    for split in ("train", "val", "test"):
        assert set(doc[split]) == {"alpha", "mu"} and all(v > 0 for v in doc[split].values())


def test_save_writes_a_model_that_reproduces_the_reported_errors(cli, data_file, tmp_path):
    path = data_file("d.parquet")
    code, out, err = cli("train", "--data", path, *BASE, "--save", tmp_path / "model", "--json", "--seed", "3")
    assert code == 0, err
    doc = json.loads(out)
    net = load_network(tmp_path / "model")
    frame = pd.read_parquet(path)
    test = frame[frame["split"] == "test"]
    pred = net.predict(test[["Fy", "Mz", "Fz"]].to_numpy())
    rmse = np.sqrt(np.mean((pred - test[["alpha", "mu"]].to_numpy()) ** 2, axis=0))
    assert np.allclose(rmse, [doc["test"]["alpha"], doc["test"]["mu"]], rtol=1e-12)
    meta = json.loads((tmp_path / "model" / "model.json").read_text())
    assert meta["seed"] == 3 and meta["data_fingerprint"] == doc["data"]["fingerprint"]
    assert meta["errors"]["test"] == doc["test"]


def test_an_existing_model_is_not_overwritten_without_force(cli, data_file, tmp_path):
    path = data_file()
    assert cli("train", "--data", path, *BASE, "--save", tmp_path / "m")[0] == 0
    before = (tmp_path / "m" / "model.json").read_bytes()
    code, out, err = cli("train", "--data", path, *BASE, "--save", tmp_path / "m", "--seed", "9")
    assert code != 0 and "already holds model.json" in err and "--force" in err
    assert (tmp_path / "m" / "model.json").read_bytes() == before
    assert cli("train", "--data", path, *BASE, "--save", tmp_path / "m", "--seed", "9", "--force")[0] == 0
    assert (tmp_path / "m" / "model.json").read_bytes() != before


def test_human_report_and_other_options(cli, data_file):
    code, out, err = cli("train", "--data", data_file(), "--inputs", "Fy,Mz", "--outputs", "mu",
                         "--hidden", "5,3", "--activation", "tanh,logistic", "--trainer", "adam",
                         "--epochs", "5", "--scaling", "standard")
    assert code == 0, err
    assert "2-5(tanh)-3(logistic)-1(linear)" in out and "trainer adam" in out and "standard scaling" in out
    code, out, err = cli("train", "--data", data_file(), "--inputs", "Fy,Mz", "--outputs", "mu", "--hidden", "0",
                         "--epochs", "5", "--json")
    assert code == 0 and json.loads(out)["n_params"] == 3


@pytest.mark.parametrize(
    "args, edit, message",
    [
        (["--inputs", "Fy,kappa"], None, "kappa"),
        (["--hidden", "30,0"], None, "layer sizes must be >= 1"),
        (["--hidden", "-2"], None, "layer sizes must be >= 1"),
        (["--hidden", "ten"], None, "'ten' is not an integer"),
        (["--activation", "relu"], None, "unknown activation 'relu'"),
        (["--hidden", "5,3", "--activation", "tanh,tanh,tanh"], None, "one per layer"),
        (["--trainer", "sgd"], None, "--trainer 'sgd'"),
        (["--set", "learning_rate=0.1"], None, "learning_rate: unknown key"),
        (["--epochs", "0"], None, "epochs"),
        (["--device", "cuda:7"], None, "cuda"),
        ([], lambda f: f.assign(split="val"), "train split is empty"),
        ([], lambda f: f.assign(Mz=f["Mz"].where(f.index != 7)), "Mz"),
        (["--data", "nothing.csv"], None, "no such dataset file"),
    ],
)
def test_bad_input_gives_a_clear_error_and_writes_nothing(cli, data_file, tmp_path, args, edit, message):
    path = data_file(edit=edit)
    base = dict(zip(BASE[::2], BASE[1::2], strict=True))
    for flag, value in zip(args[::2], args[1::2], strict=False):
        base[flag] = value
    if "--data" in base:
        path = tmp_path / base.pop("--data")
    flat = [item for pair in base.items() for item in pair]
    code, out, err = cli("train", "--data", path, *flat, "--save", tmp_path / "out")
    assert code == 2, (out, err)
    assert message in err and err.startswith("ga-nas: error:")
    assert not (tmp_path / "out").exists()


def test_config_file_then_set_then_flags(tmp_path):
    from ga_nas.config.training import AdamConfig, LMConfig
    from ga_nas.training.session import config_from_options

    path = tmp_path / "run.yaml"
    path.write_text("training:\n  kind: lm\n  mu_max: 1.0e+8\n  restarts: 4\n  epochs: 50\n")
    cfg = config_from_options(None, path, ["max_fail=9"], epochs=7)
    assert isinstance(cfg, LMConfig) and (cfg.mu_max, cfg.restarts, cfg.max_fail, cfg.epochs) == (1e8, 4, 9, 7)
    # switching the kind keeps the shared settings and drops LM's damping factors
    cfg = config_from_options("adam", path, ["learning_rate=0.05"])
    assert isinstance(cfg, AdamConfig) and (cfg.restarts, cfg.epochs, cfg.learning_rate) == (4, 50, 0.05)


def test_cli_reads_a_config_file(cli, data_file, tmp_path):
    path = tmp_path / "adam.yaml"
    path.write_text("kind: adam\nepochs: 4\nbatch_size: 16\n")
    code, out, err = cli("train", "--data", data_file(), "--inputs", "Fy,Mz", "--outputs", "mu", "--hidden", "3",
                         "--config", path, "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["trainer"] == "adam" and doc["epochs"] == 4 and doc["config"]["batch_size"] == 16
    path.write_text("kind: adam\nmomentum: 0.9\n")
    code, _, err = cli("train", "--data", data_file(), "--inputs", "Fy", "--outputs", "mu", "--config", path)
    assert code == 2 and "adam.yaml" in err and "training.momentum: unknown key" in err


@pytest.mark.parametrize("trainer", ["lm", "adam"])
def test_a_network_the_memory_cannot_train_is_refused_before_it_allocates(cli, data_file, tmp_path, trainer):
    """Before issue 24: ``--hidden 100000000`` allocated 6 GB in 20 s, without a warning."""
    import resource

    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # the peak of this process [KiB]
    code, out, err = cli("train", "--data", data_file(), "--inputs", "Fy,Mz,Fz", "--outputs", "alpha,mu",
                         "--hidden", "100000000", "--trainer", trainer, "--epochs", "1", "--save", tmp_path / "net")
    grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    assert code == 2, err
    name = {"lm": "Levenberg-Marquardt", "adam": "Adam"}[trainer]
    assert err.startswith("ga-nas: error: --hidden 100000000: the network 3-100000000(tanh)-2(linear) "
                          "(600,000,002 parameters) needs at least "), err
    assert f"GiB for one {name} training, more than this machine's" in err and err.count("\n") == 1
    assert not (tmp_path / "net").exists()
    assert grown < 500 * 1024, f"the peak memory grew by {grown / 1024:.0f} MiB"


def _blas_threads() -> set[int]:
    from threadpoolctl import threadpool_info

    return {lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"}


@pytest.mark.parametrize("threads", [1, 2])
def test_threads_set_numpys_blas_as_well_as_torch_for_the_training_and_are_restored(cli, data_file, monkeypatch,
                                                                                    threads):
    """The LM grams run as a BLAS syrk through numpy (ga_nas.training.gram): before, --threads set
    torch's pool only and OpenBLAS ran on one thread per core (50-58 against 11-14 ms per epoch
    of the 3-30-2 network on 2 busy cores: bench/results/train_blas_threads.txt)."""
    import torch

    import ga_nas.training.session as session

    seen = {}
    real = session.train_file

    def spy(*args, **kwargs):
        seen["blas"], seen["torch"] = _blas_threads(), torch.get_num_threads()
        return real(*args, **kwargs)

    monkeypatch.setattr(session, "train_file", spy)
    before_blas, before_torch = _blas_threads(), torch.get_num_threads()
    other = 3 - threads  # a count different from the one asked for: the setting is seen to act
    with __import__("threadpoolctl").threadpool_limits(limits=other, user_api="blas"):
        torch.set_num_threads(other)
        try:
            args = [a if a != "1" or BASE[i - 1] != "--threads" else str(threads) for i, a in enumerate(BASE)]
            code, _, err = cli("train", "--data", data_file(), *args, "--json")
            assert (_blas_threads(), torch.get_num_threads()) == ({other}, other)  # restored
        finally:
            torch.set_num_threads(before_torch)
    assert code == 0, err
    assert seen == {"blas": {threads}, "torch": threads}
    assert _blas_threads() == before_blas
