"""``ga-nas train`` with its defaults against torch-levenberg-marquardt, per epoch, as a user runs them.

Issue 22's second LM target: ga-nas's LM at least 3 times faster per epoch than
torch-levenberg-marquardt through ``ga-nas train`` with its defaults, one thread each side,
interleaved, best of 3.

* ga-nas: ``ga-nas train --data quickstart.parquet --inputs Fy,Mz,Fz --outputs alpha,mu_u
  --hidden 30 --json``, every other setting its default (LM, 1000 epochs at most with trainlm's
  stopping rules, one restart, seed 0, minmax scaling, ``--threads 1``), a fresh process each
  time; the figure is the command's own ``time_per_epoch_s`` (the training, without the start
  of the process or the reading of the file).
* torch-levenberg-marquardt 1.2 (``LevenbergMarquardtModule``, Cholesky solver, damping 1e-3 /
  0.1 / 10 as trainlm's), a fresh process each time (this script in its child mode), one thread
  (``OMP/MKL/OPENBLAS_NUM_THREADS=1`` before torch loads, ``torch.set_num_threads(1)``), on the
  same training rows, scaled by ga-nas's own preparation, from the same initial weights (ga-nas's
  Nguyen-Widrow draw of seed 0, restart 0), for as many epochs as ``ga-nas train`` ran in that
  round; the figure is its mean time per ``training_step``.

The data is the quick-start data set (``configs/datasets/quickstart.yaml``, 2,400 training rows),
made once into a temporary folder. The contenders alternate in every round; the result is the
best (minimum) of the rounds per contender and their ratio, printed with one JSON line.

Run: ``python bench/lm_cli.py [--rounds 3]`` (needs the bench extra: torch-levenberg-marquardt).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
INPUTS, OUTPUTS, HIDDEN = ("Fy", "Mz", "Fz"), ("alpha", "mu_u"), 30
ONE_THREAD = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


def _installed(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def ga_nas_train(data: Path) -> dict:
    """One ``ga-nas train`` with its defaults, in a fresh process (the console script's way)."""
    script = Path(sys.executable).with_name("ga-nas")  # the console script of this environment
    start = [str(script)] if script.is_file() else [sys.executable, "-m", "ga_nas"]
    command = [*start, "train", "--data", str(data), "--inputs", ",".join(INPUTS), "--outputs", ",".join(OUTPUTS),
               "--hidden", str(HIDDEN), "--json"]
    started = time.perf_counter()
    out = subprocess.run(command, check=True, capture_output=True, text=True, cwd=ROOT).stdout
    wall = time.perf_counter() - started
    doc = json.loads(out)
    return {"per_epoch_s": doc["time_per_epoch_s"], "epochs": doc["epochs"], "stop_reason": doc["stop_reason"],
            "train_mse": doc["restarts"][0]["train_mse"], "command_s": wall}


def torch_lm(data: Path, epochs: int) -> dict:
    """torch-levenberg-marquardt in a fresh one-thread process (:func:`_child`)."""
    env = {**os.environ, **ONE_THREAD}
    out = subprocess.run([sys.executable, __file__, "--child", str(data), "--epochs", str(epochs)], check=True,
                         capture_output=True, text=True, env=env, cwd=ROOT).stdout
    return json.loads(out.strip().splitlines()[-1])


def _child(data: Path, epochs: int) -> None:
    import torch
    import torch_levenberg_marquardt as tlm
    from torch_levenberg_marquardt.damping import StandardDampingStrategy
    from torch_levenberg_marquardt.loss import MSELoss
    from torch_levenberg_marquardt.training import LevenbergMarquardtModule

    from ga_nas.datasets.io import read_dataset
    from ga_nas.encoding import Architecture
    from ga_nas.training import LMTrainer, TrainingData, initial_parameters_batch

    torch.set_num_threads(1)
    arch = Architecture(INPUTS, OUTPUTS, (HIDDEN,), ("tanh",), "linear")
    dataset = read_dataset(data, columns=[*INPUTS, *OUTPUTS, "split"])
    problem = LMTrainer().prepare(arch, TrainingData.from_frame(dataset.frame, INPUTS, OUTPUTS))
    x, y = problem.train.x.clone(), problem.train.y.clone()
    theta0 = initial_parameters_batch(problem.layout, "nguyen_widrow", 0, 1)[0]
    (w1, b1), (w2, b2) = problem.layout.split(theta0.numpy())
    model = torch.nn.Sequential(torch.nn.Linear(len(INPUTS), HIDDEN, dtype=torch.float64), torch.nn.Tanh(),
                                torch.nn.Linear(HIDDEN, len(OUTPUTS), dtype=torch.float64))
    with torch.no_grad():
        for lin, w, b in ((model[0], w1, b1), (model[2], w2, b2)):
            lin.weight.copy_(torch.tensor(w))
            lin.bias.copy_(torch.tensor(b))
    module = LevenbergMarquardtModule(
        model=model, loss_fn=MSELoss(),
        damping_strategy=StandardDampingStrategy(starting_value=1e-3, dec_factor=0.1, inc_factor=10.0),
        solve_method="cholesky",
    )
    started = time.perf_counter()
    for _ in range(epochs):
        module.training_step(x, y)
    per_epoch = (time.perf_counter() - started) / epochs
    with torch.no_grad():
        mse = float(((module.model(x) - y) ** 2).mean())
    print(json.dumps({"per_epoch_s": per_epoch, "epochs": epochs, "train_mse": mse, "version": tlm.__version__,
                      "rows": int(x.shape[0]), "torch_threads": torch.get_num_threads()}))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--child", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--epochs", type=int, default=100, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        _child(args.child, args.epochs)
        return
    if not _installed("torch_levenberg_marquardt"):
        print("bench/lm_cli.py: the peer is not installed (torch_levenberg_marquardt); install the bench extra: "
              "pip install -e '.[bench]'", file=sys.stderr)
        raise SystemExit(2)
    rounds: list[dict] = []
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "quickstart.parquet"
        subprocess.run([sys.executable, "-m", "ga_nas", "dataset", "make", str(ROOT / "configs/datasets/quickstart.yaml"),
                        "--out", str(data)], check=True, capture_output=True, cwd=ROOT)
        for r in range(args.rounds):
            ours = ga_nas_train(data)
            peer = torch_lm(data, ours["epochs"])
            rounds.append({"ga_nas": ours, "torch_lm": peer, "load": os.getloadavg()[0]})
            print(f"round {r + 1}: ga-nas train {ours['per_epoch_s'] * 1e3:.2f} ms/epoch ({ours['epochs']} epochs, "
                  f"{ours['stop_reason']}, command {ours['command_s']:.2f} s), torch-LM "
                  f"{peer['per_epoch_s'] * 1e3:.2f} ms/epoch; load {rounds[-1]['load']:.2f}", flush=True)
    best_ours = min(r["ga_nas"]["per_epoch_s"] for r in rounds)
    best_peer = min(r["torch_lm"]["per_epoch_s"] for r in rounds)
    print(f"best of {args.rounds}: ga-nas train {best_ours * 1e3:.2f} ms/epoch, torch-levenberg-marquardt "
          f"{rounds[0]['torch_lm']['version']} {best_peer * 1e3:.2f} ms/epoch: torch-LM / ga-nas "
          f"{best_peer / best_ours:.2f}x (target of issue 22: at least 3)")
    print(json.dumps({"bench": "lm_cli", "rounds": rounds, "best_ga_nas_per_epoch_s": best_ours,
                      "best_torch_lm_per_epoch_s": best_peer, "torch_lm_over_ga_nas": best_peer / best_ours,
                      "cpus": os.cpu_count()}))


if __name__ == "__main__":
    main()
