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

import numpy as np
import torch

from ga_nas.config.training import AdamConfig
from ga_nas.training.base import BatchedTrainer, Deadline, RestartOutcome
from ga_nas.training.init import restart_streams, torch_generator
from ga_nas.training.kernels import BatchedMLP
from ga_nas.training.problem import Problem


class AdamTrainer(BatchedTrainer):
    """Adam (``kind: adam``); see the module docstring."""

    name = "adam"
    config: AdamConfig

    def __init__(self, config: AdamConfig | None = None) -> None:
        super().__init__(config or AdamConfig())

    def fit_batch(
        self, problem: Problem, theta0: torch.Tensor, *, seed: int, restart_ids: list[int], deadline: Deadline
    ) -> list[RestartOutcome]:
        cfg = self.config
        dev = problem.device
        layout = problem.layout
        x_aug, y = problem.train.x_aug, problem.train.y
        n, n_out = problem.train.n, problem.train.y.shape[1]
        full_batch = cfg.batch_size is None or cfg.batch_size >= n
        gn = BatchedMLP(layout, problem.train, problem.chunk_rows)
        gn_val = BatchedMLP(layout, problem.val, problem.chunk_rows) if problem.val else None
        n_err = problem.train.n_errors
        n_err_val = problem.val.n_errors if problem.val else 1
        n_rest = theta0.shape[0]
        shufflers = (
            None if full_batch else [torch_generator(restart_streams(seed, rid)[1]) for rid in restart_ids]
        )

        theta = theta0.clone()
        m = torch.zeros_like(theta)
        v = torch.zeros_like(theta)
        ids = list(range(n_rest))
        steps = 0
        epoch = np.zeros(n_rest, dtype=np.int64)
        wait = np.zeros(n_rest, dtype=np.int64)
        best_perf = np.full(n_rest, math.inf)
        best_vperf = np.full(n_rest, math.inf) if gn_val else None
        best_epoch = np.zeros(n_rest, dtype=np.int64)
        best_theta = theta.clone()
        hist_train: list[list[float]] = [[] for _ in range(n_rest)]
        hist_val: list[list[float]] = [[] for _ in range(n_rest)]
        reason: list[str | None] = [None] * n_rest
        first = True

        while ids:
            # -- the current weights: losses, best, stopping criteria --------------------------
            if full_batch:
                sse_t, grad = gn.sse_and_gradient(theta)
                perf_t = sse_t / n_err
            else:
                perf_t = gn.sse(theta) / n_err
            perf = perf_t.cpu().numpy().astype(np.float64)
            vperf = None
            if gn_val is not None:
                vperf = (gn_val.sse(theta) / n_err_val).cpu().numpy().astype(np.float64)
            improved = []
            for j, r in enumerate(ids):
                hist_train[r].append(float(perf[j]))
                if vperf is not None:
                    hist_val[r].append(float(vperf[j]))
                    better = vperf[j] < best_vperf[r] or (first and math.isfinite(vperf[j]))
                else:
                    better = perf[j] < best_perf[r] or first
                if better:
                    improved.append(j)
                    wait[r] = 0
                elif not first:
                    wait[r] += 1
            if improved:
                rows = torch.as_tensor(improved, dtype=torch.long, device=dev)
                targets = torch.as_tensor([ids[j] for j in improved], dtype=torch.long, device=dev)
                best_theta.index_copy_(0, targets, theta.index_select(0, rows))
                for j in improved:
                    r = ids[j]
                    best_perf[r] = perf[j]
                    best_epoch[r] = epoch[r]
                    if best_vperf is not None:
                        best_vperf[r] = vperf[j]
            first = False
            expired = deadline.expired()
            stopped: dict[int, str] = {}
            for j, r in enumerate(ids):
                if not math.isfinite(perf[j]):
                    stopped[r] = "diverged"
                elif perf[j] <= cfg.goal:
                    stopped[r] = "goal"
                elif epoch[r] >= cfg.epochs:
                    stopped[r] = "epochs"
                elif expired:
                    stopped[r] = "time"
                elif gn_val is not None and wait[r] >= cfg.patience:
                    stopped[r] = "patience"
            if stopped:
                for r, why in stopped.items():
                    reason[r] = why
                keep = [j for j, r in enumerate(ids) if r not in stopped]
                ids = [ids[j] for j in keep]
                if not ids:
                    break
                index = torch.as_tensor(keep, dtype=torch.long, device=dev)
                theta, m, v = (t.index_select(0, index) for t in (theta, m, v))
                if full_batch:
                    grad = grad.index_select(0, index)
                if shufflers is not None:
                    shufflers = [shufflers[j] for j in keep]
            # -- one epoch of Adam steps --------------------------------------------------------
            if full_batch:
                steps += 1
                theta = self._step(theta, grad / n_err, m, v, steps)
            else:
                assert shufflers is not None and cfg.batch_size is not None
                order = torch.stack([torch.randperm(n, generator=g) for g in shufflers]).to(dev)
                for start in range(0, n, cfg.batch_size):
                    idx = order[:, start : start + cfg.batch_size]
                    _, grad = gn.sse_and_gradient(theta, x_aug[idx], y[idx])
                    steps += 1
                    theta = self._step(theta, grad / (idx.shape[1] * n_out), m, v, steps)
            for r in ids:
                epoch[r] += 1

        return [
            RestartOutcome(
                status="diverged" if reason[r] == "diverged" else "ok",
                stop_reason=reason[r] or "epochs",
                epochs=int(epoch[r]),
                best_epoch=int(best_epoch[r]),
                best_train_mse=float(best_perf[r]),
                best_val_mse=None if best_vperf is None else float(best_vperf[r]),
                theta=best_theta[r].clone(),
                train_mse=hist_train[r],
                val_mse=hist_val[r],
                mu=[],
            )
            for r in range(n_rest)
        ]

    def _step(self, theta: torch.Tensor, grad: torch.Tensor, m: torch.Tensor, v: torch.Tensor, t: int) -> torch.Tensor:
        """One Adam step (torch.optim.Adam's arithmetic; AdamW's decoupled weight decay),
        written with single-rounding operations only (no fused multiply-adds), so that it
        rounds the same whatever the batch of restarts."""
        cfg = self.config
        m.mul_(cfg.beta1).add_(grad * (1.0 - cfg.beta1))
        v.mul_(cfg.beta2).add_(grad * grad * (1.0 - cfg.beta2))
        bias1 = 1.0 - cfg.beta1**t
        bias2 = 1.0 - cfg.beta2**t
        denom = v.sqrt().div_(math.sqrt(bias2)).add_(cfg.eps)
        if cfg.weight_decay:
            theta = theta * (1.0 - cfg.learning_rate * cfg.weight_decay)
        return theta - m / denom * (cfg.learning_rate / bias1)
