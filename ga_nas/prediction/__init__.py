"""Any exported network on any data: predictions to a file, and accuracy per output and split.

The tyre-specific estimator (:mod:`ga_nas.estimator`) needs known tyre signals; this package
takes a network of any signals (``x1, x2 -> y``): :func:`predict_file` behind ``ga-nas
predict`` and :func:`evaluate_model_files` behind ``ga-nas evaluate``, which adds the friction
estimator's bins by utilised friction for a friction model. numpy and pandas only (no torch).
"""

from ga_nas.prediction.evaluate import (
    METRICS_CSV,
    OutputEvaluation,
    evaluate_model_files,
    evaluate_outputs,
    is_friction_model,
    write_evaluation_files,
)
from ga_nas.prediction.metrics import regression_metrics
from ga_nas.prediction.predict import (
    PREDICTION_SUFFIX,
    PredictResult,
    load_model,
    predict_file,
    predict_frame,
)

__all__ = [
    "METRICS_CSV",
    "PREDICTION_SUFFIX",
    "OutputEvaluation",
    "PredictResult",
    "evaluate_model_files",
    "evaluate_outputs",
    "is_friction_model",
    "load_model",
    "predict_file",
    "predict_frame",
    "regression_metrics",
    "write_evaluation_files",
]
