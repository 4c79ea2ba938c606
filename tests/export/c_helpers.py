"""Helpers of the C export tests: small networks made directly (random weights on real signal
ranges, or a few LM epochs), model folders, signals with series, a small manoeuvre data set."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ga_nas.columns import DERIVED, with_derived
from ga_nas.encoding import Architecture
from ga_nas.models import Network, ParameterLayout, Scaler, save_network
from ga_nas.models.scaling import output_scaler

#: Four wheels of a short drive at 50 Hz: slaloms on two surfaces and a lane change between them.
MANOEUVRE_SPEC: dict[str, Any] = {
    "kind": "manoeuvres",
    "name": "c_export_drive",
    "seed": 21,
    "vehicle": "builtin:midsize_fwd",
    "rate": 50,
    "wheels": ["FL", "FR", "RL", "RR"],
    "manoeuvres": [
        {"name": "slalom_high", "kind": "slalom", "speed": 20, "friction": 0.8, "amplitude": 0.04,
         "frequency": 0.5, "lead_in": 0.5, "duration": 8},
        {"name": "slalom_low", "kind": "slalom", "split": "test", "speed": 20, "friction": 0.4, "amplitude": 0.035,
         "frequency": 0.6, "lead_in": 0.5, "duration": 8},
        {"name": "lane_change", "kind": "lane_change", "speed": 20,
         "friction": {"kind": "lanes", "boundaries": [1.75], "mu": [0.8, 0.4]},
         "lateral_offset": 3.5, "steer_period": 2.4, "lead_in": 0.5},
    ],
    "validation": {"fraction": 0.25, "block": 1.0},
    "noise": {"Fy": {"std": 30}, "Mz": {"std": 2}, "Fz": {"std": 30}},
}


def manoeuvre_frame() -> pd.DataFrame:
    """The drive of :data:`MANOEUVRE_SPEC` (about 4,000 rows, a few seconds to simulate)."""
    from ga_nas.config.vehicle import ManoeuvreDatasetSpec
    from ga_nas.datasets.make import make_dataset

    frame, _ = make_dataset(ManoeuvreDatasetSpec.model_validate(MANOEUVRE_SPEC))
    return frame


def tyre_signals(n_series: int = 4, n: int = 300, seed: int = 0) -> pd.DataFrame:
    """TVD3 Magic Formula signals along random slip-angle paths, one friction level per series
    (``manoeuvre`` names it; a tenth of the rows of each are ``test``)."""
    from ga_nas.tyres import MagicFormula

    tyre = MagicFormula.from_tir("builtin:tvd3")
    rng = np.random.default_rng(seed)
    parts = []
    for k in range(n_series):
        alpha = np.cumsum(rng.normal(0.0, 0.01, n)).clip(-0.2, 0.2)
        load = rng.uniform(2500.0, 5500.0) + 300.0 * np.sin(np.linspace(0, 6, n))
        out = tyre.evaluate(alpha, load, friction=float(rng.uniform(0.3, 1.1)), kappa=rng.normal(0, 0.02, n))
        part = pd.DataFrame({c: out[c] for c in ("alpha", "Fx", "Fy", "Mz", "Fz", "mu", "mu_u")})
        part["manoeuvre"] = f"series {k}"
        part["split"] = np.where(np.arange(n) % 10 == 0, "test", "train")
        parts.append(part)
    return pd.concat(parts, ignore_index=True)


def random_network(
    frame: pd.DataFrame,
    inputs: Sequence[str],
    outputs: Sequence[str],
    hidden: Sequence[int] = (5,),
    activations: Sequence[str] = ("tanh",),
    output_activation: str = "linear",
    *,
    scaling: str = "minmax",
    seed: int = 0,
    scale: float = 1.0,
) -> Network:
    """A network with random weights whose scalings span the signals of ``frame``."""
    arch = Architecture(tuple(inputs), tuple(outputs), tuple(hidden), tuple(activations), output_activation)
    data = with_derived(frame, [n for n in inputs if n in DERIVED])
    x = data[list(inputs)].to_numpy(dtype=np.float64)
    y = frame[list(outputs)].to_numpy(dtype=np.float64)
    theta = np.random.default_rng(seed).normal(scale=scale, size=ParameterLayout.of(arch).n_params)
    return Network.from_parameters(arch, Scaler.fit(scaling, x), output_scaler(scaling, y, output_activation), theta)


def trained_network(frame: pd.DataFrame, inputs: Sequence[str], outputs: Sequence[str], *, hidden: int = 6,
                    epochs: int = 60, seed: int = 1) -> Network:
    """A small network trained by Levenberg-Marquardt (one torch thread) on the train rows."""
    import torch

    from ga_nas.training import TrainingData, make_trainer

    torch.set_num_threads(1)
    rows = with_derived(frame[frame["split"] == "train"], [n for n in inputs if n in DERIVED])
    data = TrainingData.from_frame(rows, list(inputs), list(outputs))
    arch = Architecture(tuple(inputs), tuple(outputs), (hidden,), ("tanh",), "linear")
    return make_trainer({"kind": "lm", "epochs": epochs, "restarts": 1}).train(arch, data, seed=seed).network


def model_folder(folder: Path, network: Network, *, utilisation: str = "lateral") -> Path:
    """``network`` saved as a model folder (``model.json`` + weights) with its ``mu_u`` definition."""
    return save_network(network, folder, extra={"utilisation": utilisation})
