"""Accuracy of one output: RMSE, MAE (in the output's units) and the coefficient of
determination R^2 = 1 - SSE / SST (``None`` when the true values do not vary)."""

from __future__ import annotations

from typing import Any

import numpy as np


def regression_metrics(y_true: Any, y_pred: Any) -> dict[str, float | int | None]:
    """``{"n", "rmse", "mae", "r2"}`` of the predictions ``y_pred`` of ``y_true`` (1-D, same length)."""
    t = np.asarray(y_true, dtype=np.float64).ravel()
    p = np.asarray(y_pred, dtype=np.float64).ravel()
    if t.shape != p.shape:
        raise ValueError(f"regression_metrics: {t.shape} true values but {p.shape} predictions")
    n = int(t.size)
    if n == 0:
        return {"n": 0, "rmse": None, "mae": None, "r2": None}
    error = p - t
    sse = float(np.dot(error, error))
    centred = t - t.mean()
    sst = float(np.dot(centred, centred))
    return {
        "n": n,
        "rmse": float(np.sqrt(sse / n)),
        "mae": float(np.mean(np.abs(error))),
        "r2": None if sst == 0.0 else 1.0 - sse / sst,
    }
