"""MLPs of an :class:`~ga_nas.encoding.Architecture`: the numpy :class:`Network` (the trained
model as data), input/output scaling, the torch modules, and save/load (safetensors + JSON).

The numpy side loads without torch (a network read for the numpy estimator needs none); the torch
modules (:class:`MLP`, :class:`ScaledMLP`, :func:`batched_forward`) load torch on first use.
"""

from typing import Any

from ga_nas.models.io import (
    MODEL_JSON,
    MODEL_WEIGHTS,
    SCHEMA_VERSION,
    load_network,
    load_network_with_metadata,
    network_to_json,
    save_network,
)
from ga_nas.models.layout import LayerSlot, ParameterLayout
from ga_nas.models.network import Layer, Network
from ga_nas.models.scaling import SCALING_KINDS, Scaler

#: The names that need torch, and their modules (loaded on first use).
_TORCH_NAMES = {"MLP": "torch_module", "ScaledMLP": "torch_module", "batched_forward": "functional"}


def __getattr__(name: str) -> Any:
    if name in _TORCH_NAMES:
        import importlib

        value = getattr(importlib.import_module(f"ga_nas.models.{_TORCH_NAMES[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'ga_nas.models' has no attribute {name!r}")


__all__ = [
    "MLP",
    "MODEL_JSON",
    "MODEL_WEIGHTS",
    "SCALING_KINDS",
    "SCHEMA_VERSION",
    "Layer",
    "LayerSlot",
    "Network",
    "ParameterLayout",
    "ScaledMLP",
    "Scaler",
    "batched_forward",
    "load_network",
    "load_network_with_metadata",
    "network_to_json",
    "save_network",
]
