"""The friction estimator (Pasterkamp 1997, Ch. 5): side slip angle, utilised friction and the
tyre-road friction coefficient from the tyre's forces and moment, on-line and after the fact.

- :class:`FrictionEstimator`: a trained network (``FrictionEstimator.load(model_dir)``).
- :class:`LookupTableEstimator`: the table look-up baseline with the similarity method (Sec. 4.2).
- Both: ``predict(frame, filter=...)`` (batch) and ``stream(filter=...).update(sample)``
  (on-line, the same numbers), see :class:`~ga_nas.estimator.base.BaseFrictionEstimator`.
- :class:`MovingAverageFilter` / :func:`filter_batch`: the weighted moving average (Sec. 5.4.4).
- :func:`accuracy_by_utilisation`: errors in bins of ``|mu_u|`` (Fig. 5.33).

numpy only: loading a saved network goes through :func:`ga_nas.models.load_network`, nothing
here runs torch.
"""

from ga_nas.estimator.accuracy import AccuracyTable, accuracy_by_utilisation, plot_accuracy
from ga_nas.estimator.base import (
    ESTIMATE_COLUMNS,
    FILTER_COLUMNS,
    BaseFrictionEstimator,
    Estimate,
    EstimateStream,
)
from ga_nas.estimator.evaluation import (
    Evaluation,
    estimate_file,
    evaluate_estimator,
    evaluate_files,
    load_estimator,
)
from ga_nas.estimator.filtering import MovingAverageFilter, filter_batch
from ga_nas.estimator.forward import LeanMLP
from ga_nas.estimator.lookup import LookupTableEstimator
from ga_nas.estimator.network import FrictionEstimator, ModelVersionWarning
from ga_nas.estimator.settings import FilterSettings, LookupSettings, ReliabilitySettings

__all__ = [
    "ESTIMATE_COLUMNS",
    "FILTER_COLUMNS",
    "AccuracyTable",
    "BaseFrictionEstimator",
    "Estimate",
    "EstimateStream",
    "Evaluation",
    "FilterSettings",
    "FrictionEstimator",
    "LeanMLP",
    "LookupSettings",
    "LookupTableEstimator",
    "ModelVersionWarning",
    "MovingAverageFilter",
    "ReliabilitySettings",
    "accuracy_by_utilisation",
    "estimate_file",
    "evaluate_estimator",
    "evaluate_files",
    "filter_batch",
    "load_estimator",
    "plot_accuracy",
]
