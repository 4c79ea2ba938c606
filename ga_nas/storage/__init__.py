"""Run directories and their typed data: records, history, run info and state, the journal,
checkpoints, the reader. Plain data, written atomically (:mod:`ga_nas.atomic`, imported from there)."""

from ga_nas.storage.checkpoint import Checkpoint, CheckpointStore, canonical_json, payload_digest
from ga_nas.storage.history import HISTORY_COLUMNS, TIMING_COLUMNS, GenerationRow, GenerationStats
from ga_nas.storage.journal import Journal, JournalProblem
from ga_nas.storage.records import EvalStatus, EvaluationRecord, FailureKind, RunStatus, rank_key, ranking
from ga_nas.storage.run_dir import RunDirectory, RunLock, weights_slug
from ga_nas.storage.run_info import RunInfo, RunState

__all__ = [
    "HISTORY_COLUMNS",
    "TIMING_COLUMNS",
    "Checkpoint",
    "CheckpointStore",
    "EvalStatus",
    "EvaluationRecord",
    "FailureKind",
    "GenerationRow",
    "GenerationStats",
    "Journal",
    "JournalProblem",
    "RunDirectory",
    "RunInfo",
    "RunLock",
    "RunState",
    "RunStatus",
    "canonical_json",
    "payload_digest",
    "rank_key",
    "ranking",
    "weights_slug",
]
