"""Training of MLPs: the :class:`Trainer` protocol, Levenberg-Marquardt (:class:`LMTrainer`),
Adam (:class:`AdamTrainer`), seeded restarts trained as one batch, and :class:`TrainResult`.

Trainers register by kind (:mod:`ga_nas.training.registry`); :func:`make_trainer` builds the one
a ``training`` configuration names."""

from ga_nas.training.adam import AdamTrainer
from ga_nas.training.base import BatchedTrainer, RestartOutcome, Trainer, evaluate
from ga_nas.training.data import SPLIT_NAMES, Split, TrainingData
from ga_nas.training.factory import make_trainer
from ga_nas.training.init import (
    initial_parameters,
    initial_parameters_batch,
    restart_streams,
    torch_generator,
)
from ga_nas.training.lm import LMTrainer
from ga_nas.training.problem import Problem
from ga_nas.training.registry import TRAINERS, register_trainer
from ga_nas.training.restarts import BatchState, RestartBook
from ga_nas.training.result import STOP_REASONS, History, RestartSummary, SplitErrors, TrainResult

__all__ = [
    "SPLIT_NAMES",
    "STOP_REASONS",
    "TRAINERS",
    "AdamTrainer",
    "BatchState",
    "BatchedTrainer",
    "History",
    "LMTrainer",
    "Problem",
    "RestartBook",
    "RestartOutcome",
    "RestartSummary",
    "Split",
    "SplitErrors",
    "TrainResult",
    "Trainer",
    "TrainingData",
    "evaluate",
    "initial_parameters",
    "initial_parameters_batch",
    "make_trainer",
    "register_trainer",
    "restart_streams",
    "torch_generator",
]
