"""Levenberg-Marquardt training, as MATLAB's ``trainlm``, for a batch of restarts.

Each epoch, for every network still training:

1. stop if the training MSE is at or below ``goal``, after ``epochs`` epochs, or when
   ``max_time_s`` has passed;
2. build ``J^T J`` and ``J^T e`` once (:class:`~ga_nas.training.kernels.BatchedMLP`,
   on the sum of squared errors of the scaled outputs) and stop if the gradient of the
   training MSE, ``|2 J^T e| / (N K)``, is at or below ``min_grad``, if ``mu >= mu_max``, or
   after ``max_fail`` epochs in a row without a better validation MSE;
3. solve ``(J^T J + mu I) dw = -J^T e`` (Cholesky) and evaluate the training SSE at
   ``w + dw``: a lower SSE is accepted and ``mu *= mu_dec`` (not below 1e-20); otherwise
   (or when the damped matrix is not positive definite: MATLAB's singular-matrix check)
   ``mu *= mu_inc`` and only the solve and the forward pass are repeated, while
   ``mu <= mu_max``. An uphill step is never taken.

The damping acts on the SSE-level ``J^T J`` as in the classic trainlm; MATLAB since R2012
normalises ``J^T J`` and ``J^T e`` by the number of errors for ``mse`` (its ``perfNorm``), which
makes the same ``mu`` ``N K`` times stronger there. ``goal`` and ``min_grad`` are on the training
MSE and its gradient, as MATLAB's ``tr.perf`` and ``tr.gradient``.

The returned weights are those of the best validation MSE (of the last accepted step
without a validation split). Restarts train as one batch: a batched Cholesky, batched
forward passes, each restart with its own ``mu`` and stopping state; finished restarts leave
the batch, so the cost follows the restarts still running.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import torch

from ga_nas.config.training import LMConfig
from ga_nas.training.base import BatchedTrainer
from ga_nas.training.kernels import BatchedMLP
from ga_nas.training.problem import Problem
from ga_nas.training.registry import register_trainer
from ga_nas.training.restarts import BatchState, RestartBook

MU_FLOOR = 1e-20  # trainlm: mu = max(mu * mu_dec, 1e-20)


@register_trainer
class LMTrainer(BatchedTrainer):
    """Levenberg-Marquardt (``kind: lm``); see the module docstring for the algorithm."""

    name = "lm"
    config_class = LMConfig
    config: LMConfig
    validation_failure = "worse"  # trainlm: val_fail grows only when the validation MSE rises
    extra_history = ("mu",)

    def __init__(self, config: LMConfig | None = None) -> None:
        super().__init__(config or LMConfig())

    def start(
        self, problem: Problem, theta0: torch.Tensor, book: RestartBook, *, seed: int, restart_ids: list[int]
    ) -> _LMBatch:
        return _LMBatch(self.config, problem, theta0, book)


class _LMBatch(BatchState):
    """The damping factors, SSEs and Gauss-Newton system of a batch of restarts."""

    def __init__(self, cfg: LMConfig, problem: Problem, theta0: torch.Tensor, book: RestartBook) -> None:
        self.cfg, self.book = cfg, book
        self.dtype, self.device = problem.dtype, problem.device
        self.on_cpu = self.device.type == "cpu"
        self.gn = BatchedMLP(problem.layout, problem.train, problem.chunk_rows)
        self.gn_val = BatchedMLP(problem.layout, problem.val, problem.chunk_rows) if problem.val else None
        self.n_err = problem.train.n_errors
        self.n_err_val = problem.val.n_errors if problem.val else 1
        self.theta = theta0.clone()
        # SSEs are kept on the host (in the training dtype) for the accept test, by restart
        self.np_dtype = np.float32 if self.dtype == torch.float32 else np.float64
        self.sse = self.gn.sse(self.theta).cpu().numpy().astype(self.np_dtype)
        self.vperf = self._val_mse(self.theta) if self.gn_val else None
        self.mu = np.full(theta0.shape[0], cfg.mu)
        self.accepted: np.ndarray | None = None  # after an epoch: which running restarts moved
        self.jtj: torch.Tensor | None = None
        self.jte: torch.Tensor | None = None

    def _val_mse(self, theta: torch.Tensor) -> np.ndarray:
        assert self.gn_val is not None
        return (self.gn_val.sse(theta) / self.n_err_val).cpu().numpy().astype(np.float64)

    def losses(self) -> tuple[np.ndarray, np.ndarray | None, Mapping[str, np.ndarray]]:
        active = np.asarray(self.book.ids)
        if self.vperf is not None and self.accepted is not None and self.accepted.any():
            moved = np.nonzero(self.accepted)[0]
            theta = self.theta if moved.size == active.size else self.theta.index_select(0, self.book.rows(moved))
            self.vperf[active[moved]] = self._val_mse(theta)
        perf = self.sse[active].astype(np.float64) / self.n_err
        vperf = None if self.vperf is None else self.vperf[active]
        return perf, vperf, {"mu": self.mu[active]}

    def checks(self) -> dict[int, str]:
        """Build ``J^T J`` and ``J^T e`` once per epoch; stop on a non-finite system,
        ``min_grad``, ``mu_max`` and ``max_fail`` (trainlm's order)."""
        cfg, book = self.cfg, self.book
        self.jtj, self.jte, _ = self.gn.system(self.theta)
        # A non-finite Jacobian entry makes its column's diagonal entry (a sum of squares)
        # non-finite, so the diagonal's sum and |J^T e| are enough to check.
        checks = torch.stack(
            [torch.linalg.vector_norm(self.jte, dim=1), self.jtj.diagonal(dim1=1, dim2=2).sum(dim=1)]
        )
        checks = checks.cpu().numpy().astype(np.float64)
        finite = np.isfinite(checks).all(axis=0)
        gradient = 2.0 * checks[0] / self.n_err
        stopped: dict[int, str] = {}
        for j, r in enumerate(book.ids):
            if not finite[j]:
                stopped[r] = "diverged"
            elif gradient[j] <= cfg.min_grad:
                stopped[r] = "min_grad"
            elif self.mu[r] >= cfg.mu_max:
                stopped[r] = "mu_max"
            elif book.has_val and book.failures[r] >= cfg.max_fail:
                stopped[r] = "max_fail"
        return stopped

    def snapshot(self, position: int) -> dict[str, Any]:
        """The damping factor, the training SSE and the validation MSE of the current weights."""
        r = self.book.ids[position]
        out: dict[str, Any] = {"mu": float(self.mu[r]), "sse": float(self.sse[r])}
        if self.vperf is not None:
            out["vperf"] = float(self.vperf[r])
        return out

    def restore(self, states: Sequence[Mapping[str, Any]]) -> None:
        for r, st in zip(self.book.ids, states, strict=True):
            self.mu[r], self.sse[r] = st["mu"], st["sse"]
            if self.vperf is not None:
                self.vperf[r] = st["vperf"]

    def keep(self, positions: Sequence[int]) -> None:
        index = self.book.rows(positions)
        self.theta = self.theta.index_select(0, index)
        if self.jtj is not None and self.jte is not None:
            self.jtj, self.jte = self.jtj.index_select(0, index), self.jte.index_select(0, index)

    def epoch(self) -> None:
        """Damped steps: raise mu until the SSE falls (or mu passes mu_max)."""
        cfg, rows = self.cfg, self.book.rows
        jtj, jte, mu, sse = self.jtj, self.jte, self.mu, self.sse
        assert jtj is not None and jte is not None
        active = np.asarray(self.book.ids)
        n_act = active.size
        accepted = np.zeros(n_act, dtype=bool)
        pending = np.arange(n_act)
        # With the whole batch pending, the damping goes onto J^T J's own diagonal for the
        # factorisation and its saved values are put back after it (the factor is of the same
        # matrix as of a damped copy, without copying the matrix each step).
        diagonal = jtj.diagonal(dim1=1, dim2=2)
        undamped = diagonal.clone()
        while pending.size:
            whole = pending.size == n_act
            index = None if whole else rows(pending)
            rs = active[pending]
            damping = torch.as_tensor(mu[rs], dtype=self.dtype, device=self.device)[:, None]
            if whole:
                try:
                    diagonal.add_(damping)
                    factor, info = torch.linalg.cholesky_ex(jtj)
                finally:
                    diagonal.copy_(undamped)
            else:
                damped = jtj.index_select(0, index)
                damped.diagonal(dim1=1, dim2=2).add_(damping)
                factor, info = torch.linalg.cholesky_ex(damped)
            rhs = (jte if whole else jte.index_select(0, index)).unsqueeze(-1)
            step = torch.cholesky_solve(rhs, factor).squeeze(-1)
            trial = (self.theta if whole else self.theta.index_select(0, index)) - step
            trial_sse = self.gn.sse(trial, remember=True)
            if self.on_cpu:
                new_sse, factored = trial_sse.numpy().astype(self.np_dtype), info.numpy() == 0
            else:  # one transfer from the device
                host = torch.stack([trial_sse, info.to(trial_sse.dtype)]).cpu().numpy()
                new_sse, factored = host[0].astype(self.np_dtype), host[1] == 0
            ok = factored & np.isfinite(new_sse) & (new_sse < sse[rs])
            if ok.all() and whole:
                self.theta = trial
            elif ok.any():
                self.theta.index_copy_(0, rows(pending[ok]), trial.index_select(0, rows(np.nonzero(ok)[0])))
            sse[rs[ok]] = new_sse[ok]
            accepted[pending[ok]] = True
            mu[rs] = np.where(ok, np.maximum(mu[rs] * cfg.mu_dec, MU_FLOOR), mu[rs] * cfg.mu_inc)
            pending = pending[~ok & (mu[rs] <= cfg.mu_max)]
        self.accepted = accepted
        self.jtj = self.jte = None
