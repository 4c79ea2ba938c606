"""Speed of two networks in series (issue 19, Fig. 5.17) against the merged network, on-line.

Target: the series estimator runs through the streaming path (``stream().update``, filter
N = 100, threshold 0.3) at no less than half the merged network's samples per second.

Shapes as in docs/thesis_comparison.md: the merged network is thesis run 2's winner's shape
(steer_wheel, wishbone, kingpin_Fy, link_force -> 8 tanh -> alpha, mu_u, mu, linear); the series
is the suspension network (the six suspension signals -> 10 tanh -> Fx, Fy, Fz, Mz) feeding a tyre
network (Fy_Fz, Mz_Fz, Fz -> 8 tanh -> alpha, mu_u, mu), saved with ``ga-nas export --chain``'s
``save_chain`` and loaded as the CLI loads it. Random weights (speed does not depend on them) on
random suspension signals; one thread; the contenders interleaved, median and best over repeats.

Run: ``python bench/chain_stream.py [--samples 20000] [--repeats 5]``. Prints a table and one JSON line.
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

SIX = ("steer_wheel", "wishbone", "wishbone_other", "kingpin_Fx", "kingpin_Fy", "link_force")
LOW = {"steer_wheel": -3.0, "wishbone": -0.2, "wishbone_other": -0.2, "kingpin_Fx": -3000.0, "kingpin_Fy": -8000.0,
       "link_force": -2000.0, "Fx": -800.0, "Fy": -5000.0, "Fz": 1000.0, "Mz": -120.0, "Fy_Fz": -1.2,
       "Mz_Fz": -0.05, "alpha": -0.1, "mu_u": -1.0, "mu": 0.2}
HIGH = {"steer_wheel": 3.0, "wishbone": 0.2, "wishbone_other": 0.2, "kingpin_Fx": 3000.0, "kingpin_Fy": 8000.0,
        "link_force": 2000.0, "Fx": 800.0, "Fy": 5000.0, "Fz": 7000.0, "Mz": 120.0, "Fy_Fz": 1.2,
        "Mz_Fz": 0.05, "alpha": 0.1, "mu_u": 1.0, "mu": 1.0}


def network(folder: Path, inputs: tuple[str, ...], outputs: tuple[str, ...], hidden: int, seed: int) -> Path:
    from ga_nas.encoding import Architecture
    from ga_nas.models import Network, Scaler, save_network

    arch = Architecture(inputs, outputs, (hidden,), ("tanh",), "linear")
    span = lambda names: np.array([[LOW[n] for n in names], [HIGH[n] for n in names]])  # noqa: E731
    net = Network.from_parameters(arch, Scaler.fit("minmax", span(inputs)), Scaler.fit("minmax", span(outputs)),
                                  np.random.default_rng(seed).normal(0.0, 0.5, arch.n_params))
    return save_network(net, folder)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=20_000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    from ga_nas.estimator import FilterSettings, load_estimator
    from ga_nas.export.chain import save_chain

    rng = np.random.default_rng(0)
    frame = pd.DataFrame({n: rng.uniform(LOW[n], HIGH[n], args.samples) for n in SIX})
    records = frame.to_dict("records")
    gives = ("alpha", "mu_u", "mu")
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        merged = load_estimator(network(root / "merged", ("steer_wheel", "wishbone", "kingpin_Fy", "link_force"),
                                        gives, 8, 1))
        first = network(root / "susp", SIX, ("Fx", "Fy", "Fz", "Mz"), 10, 2)
        second = network(root / "tyre", ("Fy_Fz", "Mz_Fz", "Fz"), gives, 8, 3)
        save_chain(first, second, root / "chain", onnx=False)
        chain = load_estimator(root / "chain")
    settings = FilterSettings(length=100, threshold=0.3)

    def run(est) -> float:
        update = est.stream(filter=settings).update
        t0 = time.perf_counter()
        for sample in records:
            update(sample)
        return time.perf_counter() - t0

    times: dict[str, list[float]] = {"merged": [], "series": []}
    for _ in range(args.repeats):
        times["merged"].append(run(merged))
        times["series"].append(run(chain))
    rates = {k: (args.samples / statistics.median(v), args.samples / min(v)) for k, v in times.items()}
    ratio = rates["series"][0] / rates["merged"][0]
    print(f"stream + filter (N = 100, threshold 0.3), {args.samples:,} samples, {args.repeats} repeats, 1 thread")
    for name, est in (("merged", merged), ("series", chain)):
        median, best = rates[name]
        print(f"{name:8s} {median:12,.0f} samples/s (median) {best:12,.0f} (best)  {est.describe()['inputs']}")
    print(f"series / merged: {ratio:.2f} (target >= 0.5)")
    print(json.dumps({"bench": "chain_stream", "samples": args.samples,
                      "samples_per_s": {k: round(v[0]) for k, v in rates.items()},
                      "ratio": round(ratio, 3), "meets_target": ratio >= 0.5}))


if __name__ == "__main__":
    main()
