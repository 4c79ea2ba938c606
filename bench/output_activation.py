"""Output scaling against the output activation (Pasterkamp Sec. 4.3.5) on the inverse-mapping
data of Sec. 4.3.3 (configs/datasets/thesis_inverse_mapping.yaml): a 2-8-1 network with logistic
hidden nodes and a linear, tanh or logistic output, trained alike (LM, 12 restarts, 100 epochs,
seed 2), with the outputs scaled into the activation's range (now) and, for comparison, to
[-1, 1] whatever the activation (before).

    nice -n 5 python bench/output_activation.py

Prints a table and one JSON line (test RMSE of mu).
"""

from __future__ import annotations

import json
from pathlib import Path

import torch

SPEC = Path(__file__).resolve().parents[1] / "configs" / "datasets" / "thesis_inverse_mapping.yaml"


def main() -> None:
    import ga_nas.models.scaling as scaling
    import ga_nas.training.problem as problem
    from ga_nas.config.training import LMConfig
    from ga_nas.datasets.make import load_dataset_spec, make_dataset
    from ga_nas.encoding import Architecture
    from ga_nas.training import LMTrainer, TrainingData

    torch.set_num_threads(1)
    frame, _ = make_dataset(load_dataset_spec(SPEC), spec_path=SPEC)
    data = TrainingData.from_frame(frame, ["Fy", "Mz"], ["mu"])
    in_range = problem.output_scaler

    def minus_one_to_one(kind, y, activation):  # the scaling before Sec. 4.3.5 was followed
        return scaling.Scaler.fit(kind, y)

    results = {}
    for mode, fn in (("activation range", in_range), ("[-1, 1]", minus_one_to_one)):
        problem.output_scaler = fn
        for output in ("linear", "tanh", "logistic"):
            arch = Architecture(("Fy", "Mz"), ("mu",), (8,), ("logistic",), output)
            r = LMTrainer(LMConfig(restarts=12, epochs=100)).train(arch, data, seed=2)
            results[f"{mode} / {output}"] = r.errors["test"].rmse["mu"]
            print(f"{mode:17s} {output:9s} test RMSE of mu {r.errors['test'].rmse['mu']:.4f}", flush=True)
    problem.output_scaler = in_range
    print(json.dumps({"bench": "output_activation", "test_rmse_mu": results}))


if __name__ == "__main__":
    main()
