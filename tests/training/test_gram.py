"""The two kernels of J^T J (issue 22, point 4): the syrk path equals the torch path within
1e-12 relative (norm-wise: the largest difference over the largest entry) on random matrices and
on the Gauss-Newton systems of random networks of the shapes the encoding allows; each keeps a
network's bits independent of its batch; the rule that picks one."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import torch

from ga_nas.encoding import Architecture
from ga_nas.machine import GRAM_KERNEL_VARIABLE, gram_kernel
from ga_nas.models import ParameterLayout
from ga_nas.training.gram import LowerGram, SyrkGram, add_gram_, kernel_for
from ga_nas.training.kernels import BatchedMLP, _Workspace
from ga_nas.training.problem import TensorSplit

RTOL = 1e-12


def _close(a: torch.Tensor, b: torch.Tensor) -> bool:
    """Norm-wise relative agreement, per network."""
    for x, y in zip(a, b, strict=True):
        scale = float(y.abs().max())
        if float((x - y).abs().max()) > RTOL * max(scale, 1e-300):
            return False
    return True


@pytest.mark.parametrize("rows, n_split, extra, r", [(2000, 120, 2, 1), (2000, 120, 2, 3), (37, 5, 1, 2),
                                                      (450, 183, 1, 2), (1, 3, 1, 1)])
def test_the_syrk_gram_equals_the_lower_block_gram(rows, n_split, extra, r):
    gen = torch.Generator().manual_seed(rows + n_split)
    chunks = [torch.randn(r, rows, n_split + extra, generator=gen, dtype=torch.float64) for _ in range(2)]
    grams = [LowerGram(_Workspace(), "g", r, n_split, n_split + extra, chunks[0]),
             SyrkGram(_Workspace(), "g", r, n_split, n_split + extra, chunks[0])]
    blocks = []
    for gram in grams:
        for chunk in chunks:  # accumulated over chunks, as the system is
            gram.add_(chunk)
        out = torch.empty(r, n_split, n_split, dtype=torch.float64)
        gram.a_block(out)
        blocks.append((out, gram.b_cross().clone()))
    (a_torch, b_torch), (a_syrk, b_syrk) = blocks
    full = sum(c.transpose(1, 2) @ c for c in chunks)
    assert _close(a_syrk, a_torch) and _close(b_syrk, b_torch)
    assert _close(a_syrk, full[:, :n_split, :n_split]) and _close(b_syrk, full[:, n_split:, :n_split])
    assert torch.equal(a_syrk, a_syrk.transpose(1, 2))  # exactly symmetric, as the torch path


def test_add_gram_of_both_kernels_agrees_and_accumulates():
    x = torch.randn(4, 300, 31, dtype=torch.float64, generator=torch.Generator().manual_seed(3))
    accs = {k: torch.zeros(4, 31, 31, dtype=torch.float64) for k in ("torch", "syrk")}
    for kernel, acc in accs.items():
        add_gram_(acc, x, kernel)
        add_gram_(acc, x[:, :100], kernel)
    assert _close(accs["syrk"], accs["torch"])


#: Architectures of the shapes the encoding allows: no, one or two hidden layers (up to the
#: thesis's 16 and 8 nodes), 1 to 6 inputs, 1 to 3 outputs, each activation.
SHAPES = [
    (n_in, hidden, acts, out_act, n_out)
    for n_in, (hidden, acts), out_act, n_out in itertools.product(
        (1, 6),
        [((), ()), ((16,), ("tanh",)), ((1,), ("logistic",)), ((16, 8), ("logistic", "tanh")),
         ((5, 3), ("tanh", "linear"))],
        ("linear", "tanh"),
        (1, 3),
    )
]


@pytest.mark.parametrize("n_in, hidden, acts, out_act, n_out", SHAPES)
def test_the_gauss_newton_system_on_syrk_equals_the_torch_one(n_in, hidden, acts, out_act, n_out):
    gen = torch.Generator().manual_seed(n_in * 100 + n_out + len(hidden))
    arch = Architecture(tuple(f"x{i}" for i in range(n_in)), tuple(f"y{i}" for i in range(n_out)), hidden, acts,
                        out_act)
    layout = ParameterLayout.of(arch)
    n = 300
    x = torch.rand(n, n_in, generator=gen, dtype=torch.float64) * 2 - 1
    split = TensorSplit(torch.cat([x, torch.ones(n, 1, dtype=torch.float64)], dim=1),
                        torch.rand(n, n_out, generator=gen, dtype=torch.float64) * 2 - 1)
    theta = torch.randn(3, layout.n_params, generator=gen, dtype=torch.float64)
    systems = {k: [t.clone() for t in BatchedMLP(layout, split, 128, gram_kernel=k).system(theta)]
               for k in ("torch", "syrk")}
    for old, new in zip(systems["torch"], systems["syrk"], strict=True):
        assert _close(new if new.dim() > 1 else new[:, None], old if old.dim() > 1 else old[:, None])


@pytest.mark.parametrize("kernel", ["torch", "syrk"])
def test_each_kernel_gives_a_network_the_same_bits_alone_and_in_a_batch(kernel):
    arch = Architecture(("a", "b", "c"), ("y0", "y1"), (16, 8), ("tanh", "logistic"), "linear")
    layout = ParameterLayout.of(arch)
    gen = torch.Generator().manual_seed(1)
    x = torch.randn(450, 3, generator=gen, dtype=torch.float64)
    split = TensorSplit(torch.cat([x, torch.ones(450, 1, dtype=torch.float64)], dim=1),
                        torch.randn(450, 2, generator=gen, dtype=torch.float64))
    theta = torch.randn(4, layout.n_params, generator=gen, dtype=torch.float64)
    kernels = BatchedMLP(layout, split, 200, gram_kernel=kernel)
    jtj, jte, _ = (t.clone() for t in kernels.system(theta))
    for r in range(4):
        j1, e1, _ = kernels.system(theta[r : r + 1])
        assert torch.equal(j1[0], jtj[r]) and torch.equal(e1[0], jte[r])


def test_the_rule_syrk_on_the_cpu_torch_elsewhere_and_the_override(monkeypatch):
    monkeypatch.delenv(GRAM_KERNEL_VARIABLE, raising=False)
    like = torch.zeros(1, dtype=torch.float64)
    assert gram_kernel() == "syrk" and kernel_for(like) == "syrk"
    monkeypatch.setenv(GRAM_KERNEL_VARIABLE, "torch")
    assert gram_kernel() == "torch" and kernel_for(like) == "torch" and kernel_for(like, "syrk") == "syrk"
    monkeypatch.setenv(GRAM_KERNEL_VARIABLE, "gemm")
    with pytest.raises(ValueError, match="gram kernel 'gemm'"):
        kernel_for(like)
    if torch.cuda.is_available():  # pragma: no cover - a GPU machine
        assert kernel_for(like.cuda(), "syrk") == "torch"


def test_float32_systems_agree_within_float32_rounding():
    arch = Architecture(("a", "b"), ("y",), (8,), ("tanh",), "linear")
    layout = ParameterLayout.of(arch)
    gen = torch.Generator().manual_seed(2)
    x = torch.randn(200, 2, generator=gen)
    split = TensorSplit(torch.cat([x, torch.ones(200, 1)], dim=1), torch.randn(200, 1, generator=gen))
    theta = torch.randn(2, layout.n_params, generator=gen)
    a, b = (BatchedMLP(layout, split, 64, gram_kernel=k).system(theta)[0].clone() for k in ("torch", "syrk"))
    assert np.allclose(a.numpy(), b.numpy(), rtol=1e-5, atol=1e-5 * float(b.abs().max()))


_SYSTEM_DIGEST = """
import hashlib, torch
from ga_nas.encoding import Architecture
from ga_nas.models import ParameterLayout
from ga_nas.training.kernels import BatchedMLP
from ga_nas.training.problem import TensorSplit
torch.set_num_threads(1)
g = torch.Generator().manual_seed(5)
h = hashlib.sha256()
for hidden, acts in (((30,), ("tanh",)), ((16, 8), ("logistic", "tanh"))):
    arch = Architecture(("a", "b", "c"), ("y0", "y1"), hidden, acts, "linear")
    layout = ParameterLayout.of(arch)
    x = torch.randn(2000, 3, generator=g, dtype=torch.float64)
    split = TensorSplit(torch.cat([x, torch.ones(2000, 1, dtype=torch.float64)], dim=1),
                        torch.randn(2000, 2, generator=g, dtype=torch.float64))
    theta = torch.randn(2, layout.n_params, generator=g, dtype=torch.float64)
    for t in BatchedMLP(layout, split, 2000, gram_kernel="syrk").system(theta):
        h.update(t.numpy().tobytes())
print(h.hexdigest())
"""


@pytest.mark.multiprocess
def test_the_syrk_kernel_gives_the_same_bits_on_one_and_on_two_blas_threads():
    """An inline run computes in the main process, whose OpenBLAS may run several threads; the
    workers run one: the products must not depend on it."""
    import os
    import subprocess
    import sys

    digests = set()
    for threads in ("1", "2"):
        env = {**os.environ, "OPENBLAS_NUM_THREADS": threads, "OMP_NUM_THREADS": threads}
        out = subprocess.run([sys.executable, "-c", _SYSTEM_DIGEST], env=env, capture_output=True, text=True,
                             timeout=300)
        assert out.returncode == 0, out.stderr
        digests.add(out.stdout.strip())
    assert len(digests) == 1
