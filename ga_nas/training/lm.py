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

import numpy as np
import torch

from ga_nas.config.training import LMConfig
from ga_nas.training.base import BatchedTrainer, Deadline, RestartOutcome
from ga_nas.training.kernels import BatchedMLP
from ga_nas.training.problem import Problem

MU_FLOOR = 1e-20  # trainlm: mu = max(mu * mu_dec, 1e-20)


class LMTrainer(BatchedTrainer):
    """Levenberg-Marquardt (``kind: lm``); see the module docstring for the algorithm."""

    name = "lm"
    config: LMConfig

    def __init__(self, config: LMConfig | None = None) -> None:
        super().__init__(config or LMConfig())

    def fit_batch(
        self, problem: Problem, theta0: torch.Tensor, *, seed: int, restart_ids: list[int], deadline: Deadline
    ) -> list[RestartOutcome]:
        cfg = self.config
        dev, dt = problem.device, problem.dtype
        gn = BatchedMLP(problem.layout, problem.train, problem.chunk_rows)
        gn_val = BatchedMLP(problem.layout, problem.val, problem.chunk_rows) if problem.val else None
        n_err = problem.train.n_errors
        n_err_val = problem.val.n_errors if problem.val else 1
        n_rest = theta0.shape[0]

        theta = theta0.clone()  # the active restarts' parameters (rows follow `ids`)
        ids = list(range(n_rest))
        # SSEs are kept on the host (in the training dtype) for the accept test and bookkeeping
        np_dtype = np.float32 if dt == torch.float32 else np.float64
        sse_all = gn.sse(theta).cpu().numpy().astype(np_dtype)  # indexed by restart
        perf = sse_all.astype(np.float64) / n_err
        vperf = (gn_val.sse(theta) / n_err_val).cpu().numpy().astype(np.float64) if gn_val else None
        mu = np.full(n_rest, cfg.mu)
        epoch = np.zeros(n_rest, dtype=np.int64)
        val_fail = np.zeros(n_rest, dtype=np.int64)
        best_perf = perf.copy()
        best_vperf = vperf.copy() if vperf is not None else None
        best_epoch = np.zeros(n_rest, dtype=np.int64)
        best_theta = theta.clone()
        hist_train = [[float(p)] for p in perf]
        hist_val = [[float(v)] for v in vperf] if vperf is not None else [[] for _ in range(n_rest)]
        hist_mu = [[cfg.mu] for _ in range(n_rest)]
        reason: list[str | None] = [None] * n_rest

        def rows(positions) -> torch.Tensor:
            return torch.as_tensor(np.asarray(positions, dtype=np.int64), device=dev)

        while ids:
            # -- 1. stopping criteria that need no Jacobian (trainlm order) ---------------
            expired = deadline.expired()
            stopped: dict[int, str] = {}
            for r in ids:
                if not np.isfinite(perf[r]):
                    stopped[r] = "diverged"
                elif perf[r] <= cfg.goal:
                    stopped[r] = "goal"
                elif epoch[r] >= cfg.epochs:
                    stopped[r] = "epochs"
                elif expired:
                    stopped[r] = "time"
            if stopped:
                keep = [j for j, r in enumerate(ids) if r not in stopped]
                for r, why in stopped.items():
                    reason[r] = why
                ids = [ids[j] for j in keep]
                if not ids:
                    break
                theta = theta.index_select(0, rows(keep))
            # -- 2. the Gauss-Newton system, once per epoch --------------------------------
            jtj, jte, _ = gn.system(theta)
            # A non-finite Jacobian entry makes its column's diagonal entry (a sum of squares)
            # non-finite, so the diagonal's sum and |J^T e| are enough to check.
            checks = torch.stack([torch.linalg.vector_norm(jte, dim=1), jtj.diagonal(dim1=1, dim2=2).sum(dim=1)])
            checks = checks.cpu().numpy().astype(np.float64)
            finite = np.isfinite(checks).all(axis=0)
            gradient = 2.0 * checks[0] / n_err
            for j, r in enumerate(ids):
                if not finite[j]:
                    stopped[r] = "diverged"
                elif gradient[j] <= cfg.min_grad:
                    stopped[r] = "min_grad"
                elif mu[r] >= cfg.mu_max:
                    stopped[r] = "mu_max"
                elif gn_val is not None and val_fail[r] >= cfg.max_fail:
                    stopped[r] = "max_fail"
            if any(r in stopped for r in ids):
                keep = [j for j, r in enumerate(ids) if r not in stopped]
                for r in ids:
                    if r in stopped:
                        reason[r] = stopped[r]
                ids = [ids[j] for j in keep]
                if not ids:
                    break
                index = rows(keep)
                theta, jtj, jte = theta.index_select(0, index), jtj.index_select(0, index), jte.index_select(0, index)
            # -- 3. damped steps: raise mu until the SSE falls ------------------------------
            active = np.asarray(ids)
            n_act = len(ids)
            accepted = np.zeros(n_act, dtype=bool)
            pending = np.arange(n_act)
            while pending.size:
                whole = pending.size == n_act
                index = None if whole else rows(pending)
                damped = jtj.clone() if whole else jtj.index_select(0, index)
                damped.diagonal(dim1=1, dim2=2).add_(torch.as_tensor(mu[active[pending]], dtype=dt, device=dev)[:, None])
                factor, info = torch.linalg.cholesky_ex(damped)
                rhs = (jte if whole else jte.index_select(0, index)).unsqueeze(-1)
                step = torch.cholesky_solve(rhs, factor).squeeze(-1)
                trial = (theta if whole else theta.index_select(0, index)) - step
                trial_sse = gn.sse(trial, remember=True)
                host = torch.stack([trial_sse, info.to(trial_sse.dtype)]).cpu().numpy()
                new_sse = host[0].astype(np_dtype)
                ok = (host[1] == 0) & np.isfinite(new_sse) & (new_sse < sse_all[active[pending]])
                if ok.all() and whole:
                    theta = trial
                elif ok.any():
                    theta.index_copy_(0, rows(pending[ok]), trial.index_select(0, rows(np.nonzero(ok)[0])))
                sse_all[active[pending[ok]]] = new_sse[ok]
                accepted[pending[ok]] = True
                rs = active[pending]
                mu[rs] = np.where(ok, np.maximum(mu[rs] * cfg.mu_dec, MU_FLOOR), mu[rs] * cfg.mu_inc)
                pending = pending[~ok & (mu[active[pending]] <= cfg.mu_max)]
            # -- 4. bookkeeping: validation checks and the best weights ---------------------
            epoch[active] += 1
            perf[active] = sse_all[active].astype(np.float64) / n_err
            if gn_val is not None and accepted.any():
                moved = np.nonzero(accepted)[0]
                moved_theta = theta if moved.size == n_act else theta.index_select(0, rows(moved))
                vperf[active[moved]] = (gn_val.sse(moved_theta) / n_err_val).cpu().numpy()
            improved = []
            for j, r in enumerate(ids):
                if gn_val is not None:
                    if vperf[r] < best_vperf[r]:
                        improved.append(j)
                        val_fail[r] = 0
                    elif vperf[r] > best_vperf[r]:
                        val_fail[r] += 1
                    hist_val[r].append(float(vperf[r]))
                elif perf[r] < best_perf[r]:
                    improved.append(j)
                hist_train[r].append(float(perf[r]))
                hist_mu[r].append(float(mu[r]))
            if improved:
                source = theta if len(improved) == n_act else theta.index_select(0, rows(improved))
                best_theta.index_copy_(0, rows(active[improved]), source)
                for j in improved:
                    r = ids[j]
                    best_perf[r] = perf[r]
                    best_epoch[r] = epoch[r]
                    if best_vperf is not None:
                        best_vperf[r] = vperf[r]

        outcomes = []
        for r in range(n_rest):
            why = reason[r] or "epochs"
            outcomes.append(
                RestartOutcome(
                    status="diverged" if why == "diverged" else "ok",
                    stop_reason=why,
                    epochs=int(epoch[r]),
                    best_epoch=int(best_epoch[r]),
                    best_train_mse=float(best_perf[r]),
                    best_val_mse=None if best_vperf is None else float(best_vperf[r]),
                    theta=best_theta[r].clone(),
                    train_mse=hist_train[r],
                    val_mse=hist_val[r],
                    mu=hist_mu[r],
                )
            )
        return outcomes
