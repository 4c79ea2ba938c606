"""Which member of a run to export: ``best``, a rank (1 = best), a canonical key, or one of the Pareto front."""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from pathlib import Path

from ga_nas.errors import CheckpointError, ConfigError, option
from ga_nas.export.pareto_member import is_pareto_spec, pareto_key
from ga_nas.storage.reader import RunSnapshot
from ga_nas.storage.records import EvalStatus, EvaluationRecord


@dataclass(frozen=True)
class ChosenMember:
    """A member of a run and where its network is.

    Attributes:
        record: its journal record (``evaluations.jsonl``).
        rank: its place among the run's trained networks, by fitness (1 = best).
        weights_dir: the folder of its kept network in ``weights/``; ``None`` if not kept.
    """

    record: EvaluationRecord
    rank: int
    weights_dir: Path | None

    @property
    def key(self) -> str:
        return self.record.key


def resolve_member(snapshot: RunSnapshot, member: str | int = "best", *, retrain: bool = False) -> ChosenMember:
    """The member that ``member`` names in ``snapshot``.

    ``member``: ``"best"`` (rank 1), a rank ``1, 2, ...`` (only ranks whose weights are kept,
    unless ``retrain``), or a canonical key (``in=Fy+Mz+Fz|h=8:tanh|out=alpha+mu:linear``; with
    ``retrain`` any evaluated key, kept or not), or ``pareto:K`` / ``pareto:max_params=N``
    (:mod:`ga_nas.export.pareto_member`).

    Raises:
        ConfigError: an unknown member, a rank out of range, or a member without a network
            (failed or diverged).
        CheckpointError: the run holds no evaluated network, or no kept one (without ``retrain``).
    """
    ranking = snapshot.ranking()
    kept = [r for r, rec in enumerate(ranking, start=1) if weights_dir_of(snapshot, rec.key) is not None]
    where = str(snapshot.path)
    if isinstance(member, str) and member.strip().lower() == "best":
        member = 1
    if is_pareto_spec(member):
        member = pareto_key(snapshot, str(member))
    if isinstance(member, str) and member.strip().isdigit():
        member = int(member.strip())
    if isinstance(member, int) and not isinstance(member, bool):
        if not ranking:
            raise CheckpointError(f"{where}: no network has been trained in this run yet; nothing to export")
        if not retrain and not kept:
            raise CheckpointError(
                f"{where}: the run keeps no network (weights/ is empty or missing); train a member again "
                f"from its record with {option('retrain')}"
            )
        if member < 1:
            raise ConfigError(f"{option('member')} {member}: ranks start at 1 (the best member)")
        if member > len(ranking) or (not retrain and member not in kept):
            raise ConfigError(f"{option('member')} {member}: {_available(kept, len(ranking), retrain)}")
        record = ranking[member - 1]
        return _chosen(snapshot, record, member)

    key = str(member)
    record = snapshot.records.get(key)
    if record is None:
        hint = difflib.get_close_matches(key, list(snapshot.records), n=1, cutoff=0.6)
        raise ConfigError(
            f"{option('member')} {key!r}: no network of the run {where} has this key; give best, a rank "
            f"({_available(kept, len(ranking), retrain)}) or a canonical key as evaluations.jsonl lists it"
            + (f" (did you mean {hint[0]!r}?)" if hint else "")
        )
    if record.status is EvalStatus.FAILED:
        raise ConfigError(f"{option('member')} {key!r}: its evaluation failed ({record.reason}); it has no network")
    if not record.ok:
        raise ConfigError(
            f"{option('member')} {key!r}: its training {record.status} ({record.reason}); it has no usable network"
        )
    rank = next(r for r, rec in enumerate(ranking, start=1) if rec.key == key)
    if not retrain and weights_dir_of(snapshot, key) is None:
        raise ConfigError(
            f"{option('member')} {key!r} (rank {rank}): its weights were not kept "
            f"({_available(kept, len(ranking), False)}); add {option('retrain')} to train it again from its record"
        )
    return _chosen(snapshot, record, rank)


def _chosen(snapshot: RunSnapshot, record: EvaluationRecord, rank: int) -> ChosenMember:
    if not record.ok:
        raise ConfigError(
            f"rank {rank} ({record.key}): its training {record.status} ({record.reason}); it has no usable network"
        )
    return ChosenMember(record=record, rank=rank, weights_dir=weights_dir_of(snapshot, record.key))


def weights_dir_of(snapshot: RunSnapshot, key: str) -> Path | None:
    """The folder of ``key``'s kept network: ``weights/<slug>`` (even if its files are damaged:
    loading it then says what is wrong), or the folder whose ``model.json`` names the key."""
    folder = snapshot.directory.weights_of(key)
    if folder.is_dir():
        return folder
    return snapshot.weights.get(key)


def _available(kept: list[int], n_trained: int, retrain: bool) -> str:
    if retrain:
        return f"ranks 1 to {n_trained} were evaluated"
    if not kept:
        return "no rank has kept weights"
    return f"ranks with kept weights: {_ranges(kept)} of {n_trained} trained; others need {option('retrain')}"


def _ranges(values: list[int]) -> str:
    parts, start, prev = [], values[0], values[0]
    for v in values[1:] + [None]:  # type: ignore[list-item]
        if v is not None and v == prev + 1:
            prev = v
            continue
        parts.append(str(start) if start == prev else f"{start}-{prev}")
        if v is not None:
            start = prev = v
    return ", ".join(parts)
