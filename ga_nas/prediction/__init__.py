"""Any exported network on any data: predictions to a file, and accuracy per output and split.

This package takes a network of any signals (``x1, x2 -> y``): :func:`predict_file` behind
``ga-nas predict``, :func:`evaluate_outputs` (RMSE, MAE, R^2) and the choice of rows and output
files every evaluation makes (:mod:`~ga_nas.prediction.selection`). The tyre-specific estimator
(:mod:`ga_nas.estimator`) builds on it; ``ga-nas evaluate`` is
:func:`ga_nas.estimator.model_evaluation.evaluate_model_files`. numpy and pandas only (no torch).
"""

from ga_nas.prediction.evaluate import METRICS_CSV, OutputEvaluation, evaluate_outputs, write_evaluation_files
from ga_nas.prediction.metrics import regression_metrics
from ga_nas.prediction.predict import (
    PREDICTION_SUFFIX,
    PredictResult,
    load_model,
    predict_file,
    predict_frame,
)
from ga_nas.prediction.selection import SPLIT_ALL, check_output_file, select_split

__all__ = [
    "METRICS_CSV",
    "PREDICTION_SUFFIX",
    "SPLIT_ALL",
    "OutputEvaluation",
    "PredictResult",
    "check_output_file",
    "evaluate_outputs",
    "load_model",
    "predict_file",
    "predict_frame",
    "regression_metrics",
    "select_split",
    "write_evaluation_files",
]
