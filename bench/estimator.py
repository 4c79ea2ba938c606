"""Speed of the friction estimator: on-line (one sample at a time) and batch.

Targets (the ABS case of Pasterkamp Sec. 5.4 needs an estimate every 0.01 s, and evaluations
run over millions of samples):

* streaming, filter included: >= 10,000 samples/s (``FrictionEstimator.stream().update``),
* batch: >= 1,000,000 samples/s for a 3-30-2 network (inputs Fy, Mz, Fz; outputs alpha, mu_u;
  tanh hidden layer), measured for the whole ``predict(frame, filter=...)`` -- forward pass,
  derivation of mu, fallback and filter -- and for the forward pass alone.

The network is saved with ``ga_nas.models.save_network`` and loaded with
``FrictionEstimator.load``, the product path. Its weights are random (speed does not depend on
them); the inputs are TVD3 Magic Formula forces at random slip, load and friction. For
reference: ``ga_nas.models.Network.predict`` (numpy with BLAS matmuls) on the same rows, and
the look-up table baseline. One thread (BLAS/OMP thread counts set to 1 before numpy loads).

Run: ``python bench/estimator.py [--rows 1000000] [--stream 50000] [--repeats 5]``. Prints a
table with the ratios to the targets and ends with one JSON line.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

STREAM_TARGET = 10_000.0
BATCH_TARGET = 1_000_000.0


def signals(n: int, seed: int = 0) -> pd.DataFrame:
    from ga_nas.tyres import MagicFormula

    rng = np.random.default_rng(seed)
    tyre = MagicFormula.from_tir("builtin:tvd3")
    out = tyre.evaluate(rng.uniform(-0.25, 0.25, n), rng.uniform(2000, 6000, n), friction=rng.uniform(0.2, 1.2, n))
    return pd.DataFrame({k: out[k] for k in ("Fx", "Fy", "Mz", "Fz", "alpha", "mu", "mu_u")})


def build_model(folder: Path, frame: pd.DataFrame, hidden: int = 30, seed: int = 0) -> Path:
    from ga_nas.encoding import Architecture
    from ga_nas.models import Network, Scaler, save_network

    arch = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu_u"), (hidden,), ("tanh",), "linear")
    rng = np.random.default_rng(seed)
    net = Network.from_parameters(
        arch,
        Scaler.fit("minmax", frame[list(arch.inputs)].to_numpy()),
        Scaler.fit("minmax", frame[list(arch.outputs)].to_numpy()),
        rng.normal(0.0, 0.5, arch.n_params),
    )
    return save_network(net, folder / "model")


def best_rate(fn, n: int, repeats: int) -> tuple[float, float]:
    """(median, best) samples per second over ``repeats`` calls of ``fn`` on ``n`` samples."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return n / statistics.median(times), n / min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rows", type=int, default=1_000_000)
    parser.add_argument("--stream", type=int, default=50_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--hidden", type=int, default=30)
    args = parser.parse_args()

    from ga_nas.estimator import FilterSettings, FrictionEstimator, LookupSettings, LookupTableEstimator

    frame = signals(args.rows)
    cfg = FilterSettings(length=20, threshold=0.3)
    with tempfile.TemporaryDirectory() as tmp:
        est = FrictionEstimator.load(build_model(Path(tmp), frame, args.hidden))
    network = est.network
    x = frame[["Fy", "Mz", "Fz"]].to_numpy()
    columns = [np.ascontiguousarray(frame[c].to_numpy()) for c in ("Fy", "Mz", "Fz")]
    lean = est.forward_pass
    est.predict(frame.iloc[:1000], filter=cfg)  # warm up

    results: dict[str, tuple[float, float]] = {}
    results["forward (LeanMLP)"] = best_rate(lambda: lean.forward(columns), args.rows, args.repeats)
    results["predict, no filter"] = best_rate(lambda: est.predict(frame, series=None), args.rows, args.repeats)
    results["predict + filter"] = best_rate(lambda: est.predict(frame, filter=cfg, series=None), args.rows, args.repeats)
    results["reference: Network.predict"] = best_rate(lambda: network.predict(x), args.rows, args.repeats)

    records = frame.iloc[: args.stream][["Fx", "Fy", "Mz", "Fz"]].to_dict("records")

    def run_stream(estimator) -> None:
        stream = estimator.stream(filter=cfg)
        update = stream.update
        for sample in records:
            update(sample)

    results["stream + filter"] = best_rate(lambda: run_stream(est), args.stream, max(1, args.repeats // 2))

    table = LookupTableEstimator.build("builtin:tvd3", LookupSettings())
    results["lookup: predict + filter"] = best_rate(
        lambda: table.predict(frame, filter=cfg, series=None), args.rows, max(1, args.repeats // 2))
    results["lookup: stream + filter"] = best_rate(lambda: run_stream(table), args.stream, 1)

    targets = {"stream + filter": STREAM_TARGET, "predict + filter": BATCH_TARGET,
               "forward (LeanMLP)": BATCH_TARGET, "predict, no filter": BATCH_TARGET}
    arch = network.architecture
    print(f"friction estimator, network {arch.describe()} ({arch.n_params} parameters), "
          f"{args.rows:,} batch rows, {args.stream:,} streamed samples, 1 thread")
    print(f"{'':30s} {'samples/s (median)':>20s} {'best':>14s} {'us/sample':>10s} {'target':>12s} {'ratio':>7s}")
    for name, (median, best) in results.items():
        target = targets.get(name)
        ratio = f"{median / target:6.1f}x" if target else ""
        print(f"{name:30s} {median:20,.0f} {best:14,.0f} {1e6 / median:10.3f} "
              f"{(f'{target:,.0f}' if target else ''):>12s} {ratio:>7s}")
    summary = {
        "bench": "estimator",
        "network": arch.describe(),
        "rows": args.rows,
        "stream_samples": args.stream,
        "samples_per_s": {k: round(v[0]) for k, v in results.items()},
        "targets": {k: v for k, v in targets.items()},
        "ratios": {k: round(results[k][0] / v, 2) for k, v in targets.items()},
        "meets_targets": all(results[k][0] >= v for k, v in targets.items()),
    }
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
