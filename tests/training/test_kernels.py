"""The analytic Gauss-Newton system and gradient against autograd, and batch invariance."""

from __future__ import annotations

import pytest
import torch

from ga_nas.encoding import Architecture
from ga_nas.models import ParameterLayout, batched_forward
from ga_nas.training.kernels import BatchedMLP
from ga_nas.training.problem import TensorSplit

SHAPES = [
    ((), (), "linear"),
    ((), (), "logistic"),
    ((5,), ("tanh",), "linear"),
    ((1,), ("logistic",), "linear"),
    ((5,), ("linear",), "tanh"),
    ((4, 3), ("logistic", "tanh"), "tanh"),
    ((3, 2), ("tanh", "linear"), "linear"),
    ((4, 3, 2), ("tanh", "logistic", "tanh"), "linear"),
]


def _case(hidden, acts, out_act, n_out, n=47, r=3, seed=0):
    torch.manual_seed(seed)  # test data only; the package never seeds globally
    arch = Architecture(("a", "b", "c"), tuple(f"y{i}" for i in range(n_out)), hidden, acts, out_act)
    layout = ParameterLayout.of(arch)
    x = torch.randn(n, 3, dtype=torch.float64)
    y = torch.randn(n, n_out, dtype=torch.float64)
    split = TensorSplit(torch.cat([x, torch.ones(n, 1, dtype=torch.float64)], dim=1), y)
    theta = torch.randn(r, layout.n_params, dtype=torch.float64)
    return layout, x, y, split, theta


@pytest.mark.parametrize("n_out", [1, 2, 3])
@pytest.mark.parametrize("hidden, acts, out_act", SHAPES)
def test_system_matches_the_autograd_jacobian(hidden, acts, out_act, n_out):
    layout, x, y, split, theta = _case(hidden, acts, out_act, n_out)
    jtj, jte, sse = (t.clone() for t in BatchedMLP(layout, split, chunk_rows=20).system(theta))
    for r in range(theta.shape[0]):
        def residual(t):
            return (batched_forward(layout, t[None], x)[0] - y).reshape(-1)

        jac = torch.autograd.functional.jacobian(residual, theta[r])
        e = residual(theta[r])
        assert torch.allclose(jtj[r], jac.T @ jac, rtol=1e-12, atol=1e-11)
        assert torch.allclose(jte[r], jac.T @ e, rtol=1e-12, atol=1e-11)
        assert torch.allclose(sse[r], e @ e, rtol=1e-13)


@pytest.mark.parametrize("hidden, acts, out_act", SHAPES)
def test_gradient_matches_autograd(hidden, acts, out_act):
    layout, x, y, split, theta = _case(hidden, acts, out_act, 2)
    sse, grad = BatchedMLP(layout, split, chunk_rows=20).sse_and_gradient(theta)
    t = theta.clone().requires_grad_(True)
    ref = torch.autograd.grad(((batched_forward(layout, t, x) - y) ** 2).sum(), t)[0]
    assert torch.allclose(grad, ref, rtol=1e-12, atol=1e-11)


@pytest.mark.parametrize("n_out", [1, 2])
@pytest.mark.parametrize("hidden, acts, out_act", SHAPES)
def test_a_network_gets_the_same_bits_alone_and_in_a_batch(hidden, acts, out_act, n_out):
    layout, _, _, split, theta = _case(hidden, acts, out_act, n_out, n=450, r=4)
    kernels = BatchedMLP(layout, split, chunk_rows=200)
    jtj, jte, sse = (t.clone() for t in kernels.system(theta))
    sse2, grad = kernels.sse_and_gradient(theta)
    out = kernels.outputs(theta)
    for r in range(4):
        one = theta[r : r + 1]
        j1, e1, s1 = kernels.system(one)
        assert torch.equal(j1[0], jtj[r]) and torch.equal(e1[0], jte[r]) and torch.equal(s1[0], sse[r])
        assert torch.equal(kernels.sse(one)[0], kernels.sse(theta)[r])
        assert torch.equal(kernels.sse_and_gradient(one)[1][0], grad[r])
        assert torch.equal(kernels.outputs(one)[0], out[r])



@pytest.mark.parametrize("kernel", ["syrk", "torch"])
@pytest.mark.parametrize("dtype", [torch.float64, torch.float32])
@pytest.mark.parametrize("n_out", [1, 2, 3])
@pytest.mark.parametrize("hidden, acts, out_act", SHAPES)
def test_a_reused_workspace_gives_the_bits_of_a_fresh_one(hidden, acts, out_act, n_out, dtype, kernel):
    """The kernels keep their buffers, and the views of them, between calls, and write J^T J
    and J^T e in place without clearing them first: a system built on a workspace used before,
    for other weights and for a batch of another size, is bit for bit the one of a fresh one."""
    layout, _, _, split, theta = _case(hidden, acts, out_act, n_out, n=130, r=3)
    split = TensorSplit(split.x_aug.to(dtype), split.y.to(dtype))
    theta = theta.to(dtype)
    reused = BatchedMLP(layout, split, chunk_rows=64, gram_kernel=kernel)
    for weights in (theta, theta * 0.5, theta[1:], theta * 2.0, theta):
        for buffer in reused.ws._buffers.values():  # what a call leaves behind, made visible
            buffer.fill_(float("nan"))
        fresh = BatchedMLP(layout, split, chunk_rows=64, gram_kernel=kernel).system(weights)
        for x, y in zip(reused.system(weights), fresh, strict=True):
            assert torch.equal(x, y)
    # weights that are not one contiguous block (the layers' views are then cut by the layout)
    scattered = theta.t().contiguous().t()
    assert not scattered.is_contiguous()
    expected = [t.clone() for t in reused.system(theta)]
    for x, y in zip(reused.system(scattered), expected, strict=True):
        assert torch.equal(x, y)
