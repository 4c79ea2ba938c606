"""Fingerprints of trainings, to show that a change meant to keep every bit keeps them: one
sha256 prefix per case (the winner's weights, its history, its restarts' summaries and a paused
training's state) over ten LM architectures (one and two hidden layers, linear, tanh and
logistic outputs, float32, several chunks, restarts one at a time), a pause and resume, on both
gram kernels, and one Adam training.

    python bench/lm_bits.py OUT.json                 # write this checkout's fingerprints
    python bench/lm_bits.py OUT.json --against A.json  # and compare them with A.json's (exit 1 if any differs)

With ``PYTHONPATH=<other checkout>`` it fingerprints that checkout's package instead.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import hashlib  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from lm_peers import brush_data  # noqa: E402

from ga_nas.config.training import AdamConfig, LMConfig  # noqa: E402
from ga_nas.encoding import Architecture  # noqa: E402
from ga_nas.training import AdamTrainer, LMTrainer, TrainingData  # noqa: E402

IN, OUT = ("Fy", "Mz", "Fz"), ("alpha", "mu")


def _arch(hidden, acts, out_act="linear") -> Architecture:
    return Architecture(IN, OUT, hidden, acts, out_act)


def cases(data: TrainingData, train_only: TrainingData) -> dict:
    return {
        "30tanh_r3_val": (_arch((30,), ("tanh",)), {"epochs": 60, "restarts": 3}, data),
        "30tanh_noval": (_arch((30,), ("tanh",)), {"epochs": 80, "min_grad": 0.0}, train_only),
        "8x5_two_layers": (_arch((8, 5), ("tanh", "logistic")), {"epochs": 60, "restarts": 2}, data),
        "6x4_linear_hidden": (_arch((6, 4), ("linear", "tanh")), {"epochs": 40, "restarts": 2}, data),
        "10_tanh_out": (_arch((10,), ("tanh",), "tanh"), {"epochs": 50, "restarts": 2}, data),
        "7x3_logistic_out": (_arch((7, 3), ("logistic", "tanh"), "logistic"), {"epochs": 40, "restarts": 2}, data),
        "no_hidden": (_arch((), ()), {"epochs": 30}, data),
        "12_f32": (_arch((12,), ("tanh",)), {"epochs": 50, "restarts": 2, "dtype": "float32"}, data),
        "9_chunks": (_arch((9, 4), ("tanh", "tanh")), {"epochs": 40, "restarts": 3, "chunk_rows": 128}, data),
        "9_batch1": (_arch((9,), ("tanh",)), {"epochs": 40, "restarts": 3, "restart_batch": 1}, data),
    }


def fingerprint(result) -> str:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(result.network.parameters()).tobytes())
    doc = result.to_dict()
    for key in ("time_s", "train_time_s", "time_per_epoch_s"):  # the clock's, not the training's
        doc.pop(key)
    h.update(json.dumps(doc, sort_keys=True, default=str).encode())
    if result.state is not None:
        state = result.state.to_json() if hasattr(result.state, "to_json") else str(result.state)
        h.update(json.dumps(state, default=str).encode())
    return h.hexdigest()[:16]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", help="write the fingerprints here (JSON)")
    parser.add_argument("--against", help="fingerprints to compare with (exit 1 if any case differs)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    data = brush_data(600, 200)
    train_only = TrainingData(data.input_names, data.output_names, data.train, data.test, data.test)
    out: dict[str, str] = {}
    for kernel in ("syrk", "torch"):
        os.environ["GA_NAS_GRAM_KERNEL"] = kernel
        for name, (arch, settings, split) in cases(data, train_only).items():
            out[f"{kernel}:{name}"] = fingerprint(LMTrainer(LMConfig(**settings)).train(arch, split, seed=3))
        arch = _arch((8, 5), ("tanh", "logistic"))
        short = LMTrainer(LMConfig(epochs=15, restarts=2)).train(arch, data, seed=5)
        out[f"{kernel}:resume"] = fingerprint(LMTrainer(LMConfig(epochs=60, restarts=2)).resume(arch, data, short.state))
    os.environ.pop("GA_NAS_GRAM_KERNEL")
    adam = AdamTrainer(AdamConfig(epochs=60, restarts=2, batch_size=64))
    out["adam"] = fingerprint(adam.train(_arch((8, 5), ("tanh", "logistic")), data, seed=2))
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    if not args.against:
        print(json.dumps(out, indent=1))
        return 0
    before = json.loads(Path(args.against).read_text())
    differ = sorted(k for k in before.keys() | out.keys() if before.get(k) != out.get(k))
    print(f"{len(out) - len(differ)} of {len(out)} cases equal" + (f"; differ: {', '.join(differ)}" if differ else ""))
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
