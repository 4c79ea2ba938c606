"""Adam training for a batch of restarts: full batch or mini-batches, decoupled weight decay,
early stopping on the validation MSE with patience, the best-validation weights returned.

The loss is the MSE of the scaled outputs of each network; its gradient comes from the
batched back-propagation of :class:`~ga_nas.training.kernels.BatchedMLP` (no autograd), per
restart, and the Adam moments are elementwise, so restarts are independent (and bitwise the
same alone or in a batch). Each restart shuffles its
mini-batches with its own generator (its seed stream's second child). At the start of each
epoch: record the training and validation MSE of the current weights, keep the best, and
stop on divergence (non-finite loss), ``goal``, ``epochs``, ``max_time_s`` or ``patience``
(epochs in a row without a better validation MSE; only with a validation split).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import torch

from ga_nas.config.training import AdamConfig
from ga_nas.training.base import BatchedTrainer
from ga_nas.training.init import restart_streams, torch_generator
from ga_nas.training.kernels import BatchedMLP
from ga_nas.training.problem import Problem
from ga_nas.training.registry import register_trainer
from ga_nas.training.restarts import BatchState, RestartBook


@register_trainer
class AdamTrainer(BatchedTrainer):
    """Adam (``kind: adam``); see the module docstring."""

    name = "adam"
    config_class = AdamConfig
    config: AdamConfig

    def __init__(self, config: AdamConfig | None = None) -> None:
        super().__init__(config or AdamConfig())

    def start(
        self, problem: Problem, theta0: torch.Tensor, book: RestartBook, *, seed: int, restart_ids: list[int]
    ) -> _AdamBatch:
        return _AdamBatch(self.config, problem, theta0, book, seed, restart_ids)


class _AdamBatch(BatchState):
    """The moments, step count and mini-batch shufflers of a batch of restarts."""

    def __init__(
        self, cfg: AdamConfig, problem: Problem, theta0: torch.Tensor, book: RestartBook, seed: int,
        restart_ids: list[int],
    ) -> None:
        self.cfg, self.book = cfg, book
        self.x_aug, self.y = problem.train.x_aug, problem.train.y
        self.n, self.n_out = problem.train.n, problem.train.y.shape[1]
        self.full_batch = cfg.batch_size is None or cfg.batch_size >= self.n
        self.gn = BatchedMLP(problem.layout, problem.train, problem.chunk_rows)
        self.gn_val = BatchedMLP(problem.layout, problem.val, problem.chunk_rows) if problem.val else None
        self.n_err = problem.train.n_errors
        self.n_err_val = problem.val.n_errors if problem.val else 1
        # each restart shuffles its mini-batches with its own generator (its seed stream's second child)
        self.shufflers = (
            None if self.full_batch else [torch_generator(restart_streams(seed, rid)[1]) for rid in restart_ids]
        )
        self.theta = theta0.clone()
        self.m = torch.zeros_like(self.theta)
        self.v = torch.zeros_like(self.theta)
        self.grad: torch.Tensor | None = None  # full batch: the gradient at the recorded weights
        self.steps = 0

    def losses(self) -> tuple[np.ndarray, np.ndarray | None, Mapping[str, np.ndarray]]:
        if self.full_batch:
            sse, self.grad = self.gn.sse_and_gradient(self.theta)
            perf = sse / self.n_err
        else:
            perf = self.gn.sse(self.theta) / self.n_err
        vperf = None
        if self.gn_val is not None:
            vperf = (self.gn_val.sse(self.theta) / self.n_err_val).cpu().numpy().astype(np.float64)
        return perf.cpu().numpy().astype(np.float64), vperf, {}

    def checks(self) -> dict[int, str]:
        """``patience``: epochs in a row without a better validation MSE (with a validation split)."""
        book = self.book
        if not book.has_val:
            return {}
        return {r: "patience" for r in book.ids if book.failures[r] >= self.cfg.patience}

    def snapshot(self, position: int) -> dict[str, Any]:
        """The moments, the step count and (with mini-batches) the shuffler's generator state."""
        def host(t: torch.Tensor) -> np.ndarray:
            return t[position].detach().to("cpu", torch.float64).numpy().copy()

        out: dict[str, Any] = {"m": host(self.m), "v": host(self.v), "steps": self.steps}
        if self.shufflers is not None:
            out["shuffler"] = self.shufflers[position].get_state().numpy().copy()
        return out

    def restore(self, states: Sequence[Mapping[str, Any]]) -> None:
        """The moments and shufflers back; the full-batch gradient at the current weights again
        (the pause came after the losses that computed it)."""
        steps = {int(st["steps"]) for st in states}
        if len(steps) != 1:
            raise ValueError(f"restarts trained together have one step count, got {sorted(steps)}")
        self.steps = steps.pop()
        like = self.theta
        self.m = torch.stack([torch.as_tensor(st["m"]) for st in states]).to(like)
        self.v = torch.stack([torch.as_tensor(st["v"]) for st in states]).to(like)
        if self.shufflers is not None:
            for g, st in zip(self.shufflers, states, strict=True):
                g.set_state(torch.as_tensor(np.asarray(st["shuffler"], dtype=np.uint8)))
        else:
            _, self.grad = self.gn.sse_and_gradient(self.theta)

    def keep(self, positions: Sequence[int]) -> None:
        index = self.book.rows(positions)
        self.theta, self.m, self.v = (t.index_select(0, index) for t in (self.theta, self.m, self.v))
        if self.grad is not None:
            self.grad = self.grad.index_select(0, index)
        if self.shufflers is not None:
            self.shufflers = [self.shufflers[j] for j in positions]

    def epoch(self) -> None:
        """One epoch of Adam steps: one full-batch step, or one step per mini-batch."""
        if self.full_batch:
            assert self.grad is not None
            self.steps += 1
            self.theta = self._step(self.theta, self.grad / self.n_err, self.m, self.v, self.steps)
            return
        assert self.shufflers is not None and self.cfg.batch_size is not None
        order = torch.stack([torch.randperm(self.n, generator=g) for g in self.shufflers]).to(self.theta.device)
        for start in range(0, self.n, self.cfg.batch_size):
            idx = order[:, start : start + self.cfg.batch_size]
            _, grad = self.gn.sse_and_gradient(self.theta, self.x_aug[idx], self.y[idx])
            self.steps += 1
            self.theta = self._step(self.theta, grad / (idx.shape[1] * self.n_out), self.m, self.v, self.steps)

    def _step(self, theta: torch.Tensor, grad: torch.Tensor, m: torch.Tensor, v: torch.Tensor, t: int) -> torch.Tensor:
        """One Adam step (torch.optim.Adam's arithmetic; AdamW's decoupled weight decay),
        written with single-rounding operations only (no fused multiply-adds), so that it
        rounds the same whatever the batch of restarts."""
        cfg = self.cfg
        m.mul_(cfg.beta1).add_(grad * (1.0 - cfg.beta1))
        v.mul_(cfg.beta2).add_(grad * grad * (1.0 - cfg.beta2))
        bias1 = 1.0 - cfg.beta1**t
        bias2 = 1.0 - cfg.beta2**t
        denom = v.sqrt().div_(math.sqrt(bias2)).add_(cfg.eps)
        if cfg.weight_decay:
            theta = theta * (1.0 - cfg.learning_rate * cfg.weight_decay)
        return theta - m / denom * (cfg.learning_rate / bias1)
