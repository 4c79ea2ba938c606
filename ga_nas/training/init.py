"""Seeded initial weights for the restarts of one training call.

**Seeds.** A call's ``seed`` (a non-negative int; the GA derives one per member) becomes
``numpy.random.SeedSequence(seed)``; restart ``r`` uses the child with ``spawn_key=(r,)``,
split once more into an initialisation stream and a shuffling stream (Adam mini-batches).
Each stream seeds its own ``torch.Generator`` on the CPU, so the initial weights do not
depend on the device, the dtype, the number of restarts or any global RNG state.

**Initialisation.** ``nguyen_widrow`` follows MATLAB's ``initnw`` for layers with a bounded
activation (tanh: active input range [-2, 2], logistic: [-4, 4]): weight rows of random
direction (uniform entries, normalised) and magnitude ``0.7 * n_out ** (1 / n_in)``, biases
spread evenly over ``[-magnitude, magnitude]`` with the sign of the row's first weight, both
mapped to the activation's active range and to the range of the layer's input (the scaled
inputs and tanh outputs: [-1, 1]; logistic outputs: [0, 1]). Linear layers (where initnw has
no finite active range) and the ``uniform`` method draw weights and biases from
``U(-1/sqrt(n_in), 1/sqrt(n_in))``: small, so that the units start in their linear range.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from ga_nas.activations import activation
from ga_nas.errors import ConfigError
from ga_nas.models.layout import LayerSlot, ParameterLayout

INIT_METHODS: tuple[str, ...] = ("nguyen_widrow", "uniform")


def check_seed(seed: object) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or int(seed) < 0:
        raise ConfigError(f"seed must be a non-negative integer, got {seed!r}")
    return int(seed)


def restart_streams(seed: int, restart: int) -> tuple[np.random.SeedSequence, np.random.SeedSequence]:
    """``(init, shuffle)`` seed sequences of restart ``restart`` of a call seeded ``seed``."""
    init, shuffle = np.random.SeedSequence(check_seed(seed), spawn_key=(int(restart),)).spawn(2)
    return init, shuffle


def torch_generator(sequence: np.random.SeedSequence) -> torch.Generator:
    """A CPU ``torch.Generator`` seeded from ``sequence`` (63 bits of its state)."""
    state = int(sequence.generate_state(1, dtype=np.uint64)[0]) & ((1 << 63) - 1)
    generator = torch.Generator(device="cpu")
    generator.manual_seed(state)
    return generator


def _uniform(generator: torch.Generator, shape: tuple[int, ...], low: float, high: float) -> torch.Tensor:
    return torch.rand(shape, generator=generator, dtype=torch.float64) * (high - low) + low


def _layer_init(slot: LayerSlot, input_range: tuple[float, float], method: str, g: torch.Generator):
    s, r = slot.n_out, slot.n_in
    active = activation(slot.activation).active_input_range
    if method == "nguyen_widrow" and active is not None:
        magnitude = 0.7 * s ** (1.0 / r)
        direction = _uniform(g, (s, r), -1.0, 1.0)
        norms = direction.norm(dim=1, keepdim=True)
        direction = direction / torch.where(norms > 0, norms, torch.ones_like(norms))
        w = magnitude * direction
        if s == 1:
            b = torch.zeros(1, dtype=torch.float64)
        else:
            b = magnitude * torch.linspace(-1.0, 1.0, s, dtype=torch.float64) * torch.sign(w[:, 0])
        half, mid = 0.5 * (active[1] - active[0]), 0.5 * (active[1] + active[0])
        w, b = half * w, half * b + mid
        # inputs in [lo, hi] -> [-1, 1]: x' = x * gain + shift
        lo, hi = input_range
        gain = 2.0 / (hi - lo)
        shift = 1.0 - hi * gain
        b = w.sum(dim=1) * shift + b
        w = w * gain
    else:
        bound = 1.0 / math.sqrt(r)
        w = _uniform(g, (s, r), -bound, bound)
        b = _uniform(g, (s,), -bound, bound)
    return torch.cat([w.T, b[None, :]], dim=0).reshape(-1)  # the (n_in + 1, n_out) block of ParameterLayout


def initial_parameters(layout: ParameterLayout, method: str, generator: torch.Generator) -> torch.Tensor:
    """One network's initial parameters, shape ``(P,)``, float64 on the CPU."""
    if method not in INIT_METHODS:
        raise ConfigError(f"unknown initialisation {method!r}; allowed: {', '.join(INIT_METHODS)}")
    parts = []
    input_range = (-1.0, 1.0)
    for slot in layout.layers:
        parts.append(_layer_init(slot, input_range, method, generator))
        input_range = activation(slot.activation).output_range
    return torch.cat(parts)


def initial_parameters_batch(
    layout: ParameterLayout, method: str, seed: int, restarts: int | range | list[int]
) -> torch.Tensor:
    """Initial parameters of the given restarts (``int``: restarts ``0..k-1``), shape ``(R, P)``,
    float64 on the CPU. Row ``i`` depends only on ``seed`` and its restart index."""
    indices = range(restarts) if isinstance(restarts, int) else list(restarts)
    rows = [initial_parameters(layout, method, torch_generator(restart_streams(seed, r)[0])) for r in indices]
    return torch.stack(rows)
