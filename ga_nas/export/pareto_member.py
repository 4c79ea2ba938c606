"""The members ``pareto:K`` and ``pareto:max_params=N``: a member chosen from the run's front.

- ``pareto:K``: the K-th member of the Pareto front (``pareto.csv``), counted from the smallest
  network (``pareto:1`` has the fewest parameters);
- ``pareto:max_params=N``: the most accurate network with at most ``N`` parameters among all
  networks the run evaluated (ties: fewer parameters, then the key). It is on the
  accuracy-parameters front by construction, so it works for single-objective runs too.

The front is read from ``pareto.csv``; a run written before that file existed gets it computed
from its journal, in the run's ``ga.objectives``.
"""

from __future__ import annotations

import re

from ga_nas.errors import CheckpointError, ConfigError, option
from ga_nas.storage.pareto import ParetoMember, pareto_front, read_pareto
from ga_nas.storage.reader import RunSnapshot

_RANK = re.compile(r"^pareto:\s*(-?\d+)$")
_BUDGET = re.compile(r"^pareto:\s*max_params\s*=\s*(-?\d+)$")
FORMS = "pareto:K (K = 1 for the smallest member of the front) or pareto:max_params=N"


def is_pareto_spec(member: object) -> bool:
    return isinstance(member, str) and member.strip().lower().startswith("pareto:")


def front_of(snapshot: RunSnapshot) -> list[ParetoMember]:
    path = snapshot.directory.pareto_path
    if path.is_file():
        return read_pareto(path)
    return pareto_front(list(snapshot.records.values()), snapshot.objectives)


def describe_front(front: list[ParetoMember]) -> str:
    if not front:
        return "the front is empty (no network trained successfully yet)"
    return (
        f"the front has {len(front)} member(s): pareto:1 to pareto:{len(front)}, "
        f"{front[0].n_params} to {front[-1].n_params} parameters"
    )


def pareto_key(snapshot: RunSnapshot, member: str) -> str:
    """The canonical key that ``member`` (``pareto:K`` or ``pareto:max_params=N``) names.

    Raises:
        ConfigError: a malformed spec, K outside the front, N below the smallest network.
        CheckpointError: the run has no front yet.
    """
    spec = member.strip()
    rank, budget = _RANK.match(spec), _BUDGET.match(spec)
    if rank is None and budget is None:
        raise ConfigError(f"{option('member')} {member!r}: expected {FORMS}")
    front = front_of(snapshot)
    if not front:
        raise CheckpointError(f"{snapshot.path}: {describe_front(front)}; nothing to export")
    if rank is not None:
        k = int(rank.group(1))
        if not 1 <= k <= len(front):
            raise ConfigError(f"{option('member')} {member}: K must be within 1..{len(front)}; {describe_front(front)}")
        return front[k - 1].key
    n = int(budget.group(1))
    fitting = [r for r in snapshot.records.values() if r.ok and r.n_params <= n]
    if not fitting:
        raise ConfigError(
            f"{option('member')} {member}: no trained network has at most {n} parameters; {describe_front(front)}"
        )
    chosen = max(fitting, key=lambda r: (r.accuracy, -r.n_params, _reverse(r.key)))
    return chosen.key


def _reverse(key: str) -> tuple[int, ...]:
    """Sorts keys in descending order under ``max`` (so ties go to the alphabetically first key)."""
    return tuple(-ord(c) for c in key)
