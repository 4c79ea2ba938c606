"""MLPs of an :class:`~ga_nas.encoding.Architecture`: the numpy :class:`Network` (the trained
model as data), input/output scaling, the torch modules, and save/load (safetensors + JSON)."""

from ga_nas.models.functional import batched_forward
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
from ga_nas.models.torch_module import MLP, ScaledMLP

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
