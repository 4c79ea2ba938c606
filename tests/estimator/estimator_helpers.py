"""Shared helpers of the estimator tests: the Sec. 5.3.1 sweeps, hand-written model folders,
small trained networks, and a perfect ("oracle") estimator."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ga_nas.estimator.base import BaseFrictionEstimator
from ga_nas.tyres import MagicFormula

_TVD3 = None


def tvd3() -> MagicFormula:
    global _TVD3
    if _TVD3 is None:
        _TVD3 = MagicFormula.from_tir("builtin:tvd3")
    return _TVD3


def sweeps(
    *,
    loads: Sequence[float] = (2000.0, 4000.0, 6000.0),
    frictions: Sequence[float] = (1.0, 0.35),
    alpha_max: float = 0.25,
    n: int = 201,
    load_variation: float = 0.0,
    noise: tuple[float, float, float] = (0.0, 0.0, 0.0),
    test_loads: Sequence[float] = (4000.0,),
    seed: int = 0,
    model: Any = None,
) -> pd.DataFrame:
    """Quasi-static slip-angle sweeps there and back (Sec. 5.3.1): ``n`` points per leg from
    ``-alpha_max`` to ``alpha_max`` and back, at each set load and friction level.

    ``load_variation``: the load varies uniformly within +-this fraction of the set load (as on a
    trailer; with two set loads alone the network's load dependence between them is undetermined).
    ``noise``: standard deviations of the measured Fy [N], Mz [N m], Fz [N]; the labels stay
    clean. Rows at ``test_loads`` are ``test``, the others ``train``; ``manoeuvre`` names the sweep.
    """
    model = model or tvd3()
    rng = np.random.default_rng(seed)
    parts = []
    for Fz in loads:
        for friction in frictions:
            alpha = np.concatenate([np.linspace(-alpha_max, alpha_max, n), np.linspace(alpha_max, -alpha_max, n)])
            load = Fz * (1.0 + load_variation * rng.uniform(-1.0, 1.0, alpha.size))
            part = pd.DataFrame(model.evaluate(alpha, load, friction=friction))
            for column, std in zip(("Fy", "Mz", "Fz"), noise, strict=True):
                if std:
                    part[column] = part[column] + std * rng.normal(size=len(part))
            part["split"] = "test" if Fz in test_loads else "train"
            part["manoeuvre"] = f"sweep Fz={Fz:g} friction={friction:g}"
            parts.append(part)
    return pd.concat(parts, ignore_index=True)


def write_model_dir(
    folder: Path,
    weights: Sequence[np.ndarray],
    biases: Sequence[np.ndarray],
    activations: Sequence[str],
    inputs: Sequence[tuple[str, str]],
    outputs: Sequence[tuple[str, str]],
    *,
    in_range: tuple[Sequence[float], Sequence[float]],
    out_range: tuple[Sequence[float], Sequence[float]],
    **extra: Any,
) -> Path:
    """A model folder written by hand with ``safetensors.numpy.save_file`` (the schema of
    ``ga_nas.models``), min-max scaling; ``extra`` keys go into model.json as they are. Its
    SHA-256s are recorded as ``ga_nas.models.integrity`` prescribes (unless ``extra`` has
    ``sealed=False``: a folder as written before they were)."""
    from safetensors.numpy import save_file

    from ga_nas.models.integrity import sealed

    folder.mkdir(parents=True, exist_ok=True)
    tensors = {}
    layers = []
    for i, (w, b, act) in enumerate(zip(weights, biases, activations, strict=True)):
        tensors[f"w{i}"] = np.asarray(w, dtype=np.float64)
        tensors[f"b{i}"] = np.asarray(b, dtype=np.float64)
        layers.append({"weight": f"w{i}", "bias": f"b{i}", "activation": act})
    save_file(tensors, str(folder / "model.safetensors"))
    seal = extra.pop("sealed", True)
    doc = {
        "schema_version": 1,
        "inputs": [{"name": n, "unit": u} for n, u in inputs],
        "outputs": [{"name": n, "unit": u} for n, u in outputs],
        "scaling": {
            "kind": "minmax",
            "inputs": {"min": list(in_range[0]), "max": list(in_range[1])},
            "outputs": {"min": list(out_range[0]), "max": list(out_range[1])},
        },
        "layers": layers,
        **extra,
    }
    if seal:
        doc = sealed(doc, {"model.safetensors": (folder / "model.safetensors").read_bytes()})
    (folder / "model.json").write_text(json.dumps(doc, indent=1))
    return folder


def edit_model_json(folder: Path, edit) -> None:
    """Apply ``edit(doc)`` to the model.json of ``folder``; a model.json that records its own SHA-256
    gets the edited content's (so that the check under test, not the digest, is what refuses it)."""
    from ga_nas.models.integrity import INTEGRITY_KEY, model_json_digest

    path = folder / "model.json"
    doc = json.loads(path.read_text())
    edit(doc)
    if INTEGRITY_KEY in doc:
        doc[INTEGRITY_KEY] = model_json_digest(doc)
    path.write_text(json.dumps(doc, indent=1))


def train_network(
    frame: pd.DataFrame,
    outputs: Sequence[str],
    *,
    inputs: Sequence[str] = ("Fy", "Mz", "Fz"),
    hidden: int = 10,
    epochs: int = 300,
    restarts: int = 2,
    seed: int = 1,
):
    """A small network trained by Levenberg-Marquardt on the ``train`` rows of ``frame``."""
    import torch

    from ga_nas.encoding import Architecture
    from ga_nas.training import TrainingData, make_trainer

    torch.set_num_threads(1)
    data = TrainingData.from_frame(frame[frame["split"] == "train"], list(inputs), list(outputs))
    arch = Architecture(tuple(inputs), tuple(outputs), (hidden,), ("tanh",), "linear")
    trainer = make_trainer({"kind": "lm", "epochs": epochs, "restarts": restarts})
    return trainer.train(arch, data, seed=seed).network


class OracleEstimator(BaseFrictionEstimator):
    """Reads its 'estimates' from the true columns of the data: the perfect estimator.

    ``gives`` picks which of ``alpha``, ``mu``, ``mu_u`` it hands on; ``noise`` perturbs them.
    """

    def __init__(self, gives: Sequence[str] = ("alpha", "mu_u"), *, noise: float = 0.0, seed: int = 0, **kw: Any):
        super().__init__(**kw)
        self.gives = tuple(gives)
        self.inputs = self.gives
        self.source = "oracle"
        self._noise = noise
        self._rng = np.random.default_rng(seed)

    def raw_estimates(self, signals):
        out = {name: np.array(s, dtype=np.float64) for name, s in zip(self.gives, signals, strict=True)}
        if self._noise:
            for v in out.values():
                v += self._noise * self._rng.normal(size=v.shape)
        return out
