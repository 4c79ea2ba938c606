"""Batched building blocks: many same-shape networks on one input, in one call.

The trainers keep the parameters of ``R`` networks (the restarts of one architecture) as one
``(R, P)`` tensor in :class:`~ga_nas.models.layout.ParameterLayout` order; every layer is a
batched matrix product, so ``R`` networks cost one Python-level pass.

**Batch invariance.** A restart trained in a batch must give the same bits as trained alone.
Two CPU kernels break that: batched matrix-*vector* products (``bmm`` with one result column
takes a kernel whose rounding depends on the batch size) and ``torch.sigmoid`` (vectorised and
scalar paths differ in the last bit). :func:`bmm` pads a single column to two, and the
logistic function is computed through ``tanh`` (:mod:`ga_nas.activations`).
"""

from __future__ import annotations

import torch

from ga_nas.activations import activation
from ga_nas.models.layout import ParameterLayout


def bmm(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """``torch.bmm(a, b)`` whose result for one batch entry does not depend on the batch size."""
    if b.shape[-1] == 1:
        return torch.bmm(a, torch.cat([b, torch.zeros_like(b)], dim=-1))[..., :1]
    return torch.bmm(a, b)


def baddbmm_(acc: torch.Tensor, a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """``acc += a @ b`` in place, batch-size invariant like :func:`bmm`."""
    if b.shape[-1] == 1:
        return acc.add_(bmm(a, b))
    return acc.baddbmm_(a, b)


def batched_forward(layout: ParameterLayout, theta: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
    """Outputs of ``R`` networks (differentiable in ``theta``).

    Args:
        layout: the parameter layout of the architecture.
        theta: parameters, shape ``(R, P)``.
        x: scaled inputs, shape ``(N, n_in)`` (shared by all networks) or ``(R, N, n_in)``.

    Returns:
        Scaled outputs, shape ``(R, N, n_out)``.
    """
    r = theta.shape[0]
    a = x if x.dim() == 3 else x.unsqueeze(0).expand(r, *x.shape)
    for slot in layout.layers:
        a_aug = torch.cat([a, torch.ones_like(a[..., :1])], dim=2)
        a = activation(slot.activation).torch(bmm(a_aug, layout.block(theta, slot)))
    return a
