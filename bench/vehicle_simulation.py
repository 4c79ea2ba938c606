"""How fast the two-track vehicle model simulates, alone and in batches.

    python bench/vehicle_simulation.py [--repeats 3]

Reports the wall time of a 20 s slalom at 100 Hz (2000 RK4 steps, 8000 model stages) with the
TVD3 Magic Formula and with the brush tyre, of batches of such manoeuvres (integrated
together), the cost of one tyre call on the four wheels, and the time to make the full
``configs/datasets/manoeuvres.yaml`` dataset. The stage cost is dominated by numpy's per-call
overhead on the small per-wheel arrays, hence the batching.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ga_nas.config import load_config  # noqa: E402
from ga_nas.config.vehicle import ManoeuvreDatasetSpec, UniformFriction  # noqa: E402
from ga_nas.datasets.vehicle_data import make_manoeuvre_dataset  # noqa: E402
from ga_nas.tyres import BrushTyre  # noqa: E402
from ga_nas.vehicle import (  # noqa: E402
    ManoeuvreInput,
    TwoTrackModel,
    compile_friction,
    load_tyre,
    load_vehicle,
    simulate,
)


def best_of(repeats, fn):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times), statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    car = load_vehicle("builtin:midsize_fwd")
    tyres = {
        "TVD3 Magic Formula": load_tyre("builtin:tvd3"),
        "brush": BrushTyre.from_stiffness(cornering_stiffness=60000.0, half_length=0.07, Fz_nominal=4000.0),
    }
    slalom = ManoeuvreInput(
        20.0, lambda t: 0.035 * np.sin(2 * np.pi * 0.5 * np.asarray(t)), compile_friction(UniformFriction(mu=0.4)), 20.0
    )
    print("20 s slalom at 100 Hz (2000 RK4 steps), best / median of", args.repeats)
    for name, tyre in tyres.items():
        model = TwoTrackModel(car, tyre)
        a = np.full((1, 4), 0.02)
        call_best, _ = best_of(args.repeats, lambda model=model, a=a: [
            model.tyre.evaluate(a, np.full((1, 4), 3800.0), gamma=a, kappa=a, friction=np.ones((1, 4)))
            for _ in range(1000)
        ])
        print(f"  {name:20s} one tyre call (4 wheels): {call_best * 1e3:.0f} us")
        for n in (1, 4, 16):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                best, median = best_of(args.repeats, lambda model=model, n=n: simulate(model, [slalom] * n))
            print(f"  {name:20s} batch of {n:2d}: {best:6.2f} s / {median:6.2f} s  ({best / n:.2f} s per manoeuvre)")
    spec_path = ROOT / "configs" / "datasets" / "manoeuvres.yaml"
    spec = load_config(spec_path, ManoeuvreDatasetSpec)
    driving = sum(m.total_duration() for m in spec.manoeuvres)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        best, median = best_of(1, lambda: make_manoeuvre_dataset(spec, spec_path=spec_path))
    print(f"configs/datasets/manoeuvres.yaml: {len(spec.manoeuvres)} manoeuvres, {driving:.0f} s of driving: {best:.1f} s")


if __name__ == "__main__":
    main()
