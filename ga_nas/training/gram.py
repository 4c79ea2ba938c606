"""The symmetric products ``X^T X`` of the Gauss-Newton system (``J^T J``), on one of two kernels.

* ``torch``: batched ``baddbmm`` of block columns of the lower triangle (:class:`LowerGram`,
  about 5/8 of the products of the full gram; torch has no ``syrk``), through torch's MKL.
* ``syrk``: one BLAS ``syrk`` per network on the contiguous rows (:class:`SyrkGram`), through
  numpy's BLAS (OpenBLAS, pinned to its Haswell kernels by :mod:`ga_nas.machine`): numpy's
  ``matmul`` spots ``A.T @ A`` and calls ``syrk``, half the arithmetic of a ``gemm``.

Which kernel runs is :func:`ga_nas.machine.gram_kernel`'s rule, set from measurements
(``bench/lm_peers.py``, docs/benchmarks.md): ``syrk`` on the CPU (numpy's ``syrk`` of the
reference ``J^T J`` took 0.45x torch's ``gemm`` on an AMD EPYC, where torch's MKL takes its
``AUTO`` branch, and 0.7-0.8x on the development machine), ``torch`` on a GPU.
``GA_NAS_GRAM_KERNEL`` (``torch`` or ``syrk``) overrides the rule; run.json records it with the
kernel variables, and the kernel in its kernel record.

Both kernels give the same gram up to float rounding (the sums are ordered differently:
``tests/training/test_gram.py``, within 1e-12 relative), and both keep a network's bits
independent of the batch it is trained in: ``syrk`` works on one network at a time, and the
``torch`` products are matrix-matrix products of the whole batch.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from ga_nas.models.functional import baddbmm_

KERNELS = ("torch", "syrk")


def kernel_for(like: torch.Tensor, kernel: str | None = None) -> str:
    """The gram kernel for tensors like ``like``: ``kernel`` if given, else the machine's rule
    (:func:`ga_nas.machine.gram_kernel`); always ``torch`` off the CPU."""
    from ga_nas.machine import gram_kernel

    chosen = gram_kernel() if kernel is None else kernel
    if chosen not in KERNELS:
        raise ValueError(f"gram kernel {chosen!r}: expected one of {', '.join(KERNELS)}")
    return chosen if like.device.type == "cpu" else "torch"


def add_gram_(acc: torch.Tensor, x: torch.Tensor, kernel: str) -> None:
    """``acc += x^T x`` per batch entry: ``acc`` ``(B, n, n)``, ``x`` ``(B, rows, n)``."""
    if kernel == "torch":
        baddbmm_(acc, x.transpose(1, 2), x)
        return
    xn = x.contiguous().numpy()
    an = acc.numpy()  # a view: the workspace buffers are contiguous CPU tensors
    tmp = np.empty(an.shape[1:], dtype=an.dtype)
    for b in range(xn.shape[0]):
        np.matmul(xn[b].T, xn[b], out=tmp)  # syrk, the other triangle mirrored by numpy
        an[b] += tmp


class LowerGram:
    """Accumulates the symmetric gram ``X^T X`` of ``X = [A | B]`` (``A``: the first ``n_split``
    columns, ``B``: the rest, e.g. residuals) from block columns of its lower triangle only:
    the ``A`` columns are cut into ``groups``; group ``j`` adds ``X[:, b_j:]^T X[:, b_j:b_(j+1)]``,
    ``(groups + 1) / (2 groups)`` of the products of the full gram (the ``torch`` kernel).
    :meth:`a_block` writes ``A^T A`` (mirrored), :meth:`b_cross` returns ``B^T A``."""

    def __init__(self, ws: Any, name: str, r: int, n_split: int, n_cols: int, like: torch.Tensor,
                 groups: int = 4) -> None:
        groups = max(1, min(groups, n_split))
        self.bounds = [round(j * n_split / groups) for j in range(groups + 1)]
        self.n_split = n_split
        self.parts = [
            ws.get(f"{name}{j}", (r, n_cols - self.bounds[j], self.bounds[j + 1] - self.bounds[j]), like, True)
            for j in range(groups)
        ]

    def add_(self, x: torch.Tensor) -> None:
        """``x``: ``(R, rows, n_cols)``."""
        for j, part in enumerate(self.parts):
            lo, hi = self.bounds[j], self.bounds[j + 1]
            baddbmm_(part, x[..., lo:].transpose(1, 2), x[..., lo:hi])

    def a_block(self, out: torch.Tensor) -> None:
        """Write ``A^T A`` into ``out`` ``(R, n_split, n_split)``."""
        n = self.n_split
        for j, part in enumerate(self.parts):
            lo, hi = self.bounds[j], self.bounds[j + 1]
            out[:, lo:n, lo:hi] = part[:, : n - lo]
        for j in range(1, len(self.parts)):
            lo, hi = self.bounds[j], self.bounds[j + 1]
            out[:, :lo, lo:hi] = out[:, lo:hi, :lo].transpose(1, 2)

    def b_cross(self) -> torch.Tensor:
        """``B^T A``, shape ``(R, n_cols - n_split, n_split)``."""
        n = self.n_split
        return torch.cat([part[:, n - self.bounds[j] :] for j, part in enumerate(self.parts)], dim=2)


class SyrkGram:
    """:class:`LowerGram`'s interface on the ``syrk`` kernel: the whole gram ``X^T X`` of each
    network, one ``syrk`` per network and chunk. :meth:`block` reads the gram of a band of
    columns ``X[:, offset:]`` (several grams taken from one ``syrk`` of their columns side by side)."""

    def __init__(self, ws: Any, name: str, r: int, n_split: int, n_cols: int, like: torch.Tensor) -> None:
        self.n_split, self.offset = n_split, 0
        self.acc = ws.get(name, (r, n_cols, n_cols), like, True)

    def add_(self, x: torch.Tensor) -> None:
        add_gram_(self.acc, x, "syrk")

    def block(self, offset: int, n_split: int) -> SyrkGram:
        """The gram of the columns from ``offset`` on, split after ``n_split`` of them."""
        view = object.__new__(SyrkGram)
        view.acc, view.offset, view.n_split = self.acc, offset, n_split
        return view

    def a_block(self, out: torch.Tensor) -> None:
        lo, hi = self.offset, self.offset + self.n_split
        out.copy_(self.acc[:, lo:hi, lo:hi])

    def b_cross(self) -> torch.Tensor:
        lo, hi = self.offset, self.offset + self.n_split
        return self.acc[:, hi:, lo:hi]


def lower_gram(ws: Any, name: str, r: int, n_split: int, n_cols: int, like: torch.Tensor,
               kernel: str) -> LowerGram | SyrkGram:
    """The gram accumulator of ``kernel``."""
    cls = SyrkGram if kernel == "syrk" else LowerGram
    return cls(ws, name, r, n_split, n_cols, like)
