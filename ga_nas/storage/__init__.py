"""Run directories, the evaluation journal and checkpoints: plain data, atomic writes. A leaf package."""

from ga_nas.atomic import atomic_open, atomic_write_bytes, atomic_write_json, atomic_write_text
from ga_nas.storage.checkpoint import Checkpoint, CheckpointStore, canonical_json, payload_digest
from ga_nas.storage.journal import Journal, JournalProblem
from ga_nas.storage.run_dir import RunDirectory, RunLock

__all__ = [
    "Checkpoint",
    "CheckpointStore",
    "Journal",
    "JournalProblem",
    "RunDirectory",
    "RunLock",
    "atomic_open",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_text",
    "canonical_json",
    "payload_digest",
]
