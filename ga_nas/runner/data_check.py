"""Is this the run's data? The check a resume and a retraining make before they continue.

Three answers, strictest first:

1. **The same bits**: the data's fingerprint is the one in run.json (always so for a data file
   that did not change, and for data generated again on a machine like the run's).
2. **The same data in other last bits**: the fingerprint differs, but the data agree with the
   digest run.json records (:mod:`ga_nas.datasets.digest`, within
   :data:`~ga_nas.datasets.digest.DIGEST_RTOL` of each column's magnitude). This is what data
   generated again on another CPU gives (numpy's SIMD loops and libm are not pinned:
   :mod:`ga_nas.machine`). The run continues on them under its own fingerprint, and the check
   says in one line what it tolerated.
3. **A run without a digest** (written before ga-nas recorded one): the networks the run kept
   are evaluated on the data, and their errors must be the ones recorded with them within
   :data:`KEPT_NETWORK_RTOL`. A network's error moves by about the data's relative change, so
   last-bit differences pass and other data do not. A run without a kept network cannot be
   checked this way and is refused.

Anything else is a :class:`~ga_nas.errors.ConfigError`: the data changed since the run started.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

from ga_nas.datasets.digest import DigestComparison, compare_digests
from ga_nas.errors import ConfigError, GaNasError, GaNasWarning
from ga_nas.runner.data import RunData
from ga_nas.storage import RunDirectory
from ga_nas.storage.run_info import RunInfo

#: How close a kept network's errors on the data must be to those recorded with it (relative).
KEPT_NETWORK_RTOL = 1e-9


@dataclass(frozen=True)
class KeptNetworkCheck:
    """What the kept-network check of an old run compared: ``networks`` evaluated, the largest
    relative difference ``worst`` of an error and where (``where``)."""

    networks: int
    worst: float
    where: str | None
    rtol: float = KEPT_NETWORK_RTOL

    @property
    def agrees(self) -> bool:
        return self.networks > 0 and self.worst <= self.rtol

    def describe(self) -> str:
        where = f" ({self.where})" if self.where else ""
        return (f"the errors of its {self.networks} kept network(s) on them agree with the recorded ones within "
                f"{self.worst:.2g}{where} (tolerance {self.rtol:g})")


def check_same_data(data: RunData, info: RunInfo, rd: RunDirectory, *, purpose: str,
                    say: Callable[[str], None] = lambda _line: None) -> RunData:
    """``data`` if it is the run's data (see the module docstring), else :class:`ConfigError`.

    Data that agree within a tolerance come back under the run's fingerprint, with what was
    tolerated in ``tolerated``; ``say`` gets the one line that tells so."""
    recorded = info.data_fingerprint
    if data.fingerprint == recorded:
        return data
    changed = (f"{data.source}: the data changed since the run started (fingerprint {data.fingerprint[:12]}..., "
               f"the run has {str(recorded)[:12]}...)")
    if isinstance(info.data_digest, dict) and data.digest is not None:
        try:
            comparison: DigestComparison | KeptNetworkCheck = compare_digests(info.data_digest, data.digest)
        except (KeyError, TypeError, ValueError, AttributeError):
            raise ConfigError(f"{rd.run_json}: data_digest is damaged; {purpose}") from None
        if not comparison.agrees:
            raise ConfigError(f"{changed}: {comparison.describe()}; {purpose}")
    else:
        comparison = kept_network_check(data, rd)
        if comparison.networks == 0:
            raise ConfigError(
                f"{changed}; the run records no digest of its data (written before ga-nas did) and keeps no "
                f"network to check them by; {purpose}"
            )
        if not comparison.agrees:
            raise ConfigError(f"{changed}: {comparison.describe()}; {purpose}")
    say(f"data: {data.source} differs from the run's data in its last bits ({comparison.describe()}); "
        "continuing on it as the run's data")
    return data.adopting(str(recorded), comparison)


def kept_network_check(data: RunData, rd: RunDirectory) -> KeptNetworkCheck:
    """Evaluate every network in ``weights/`` on ``data`` against the errors saved with it."""
    from ga_nas.models.io import load_network_with_metadata
    from ga_nas.training.base import evaluate

    n, worst, where = 0, 0.0, None
    folders = sorted(p for p in rd.weights_dir.iterdir() if p.is_dir()) if rd.weights_dir.is_dir() else []
    for folder in folders:
        try:
            with warnings.catch_warnings():  # an old folder's missing digests: its export says so
                warnings.simplefilter("ignore", GaNasWarning)
                network, meta = load_network_with_metadata(folder)
        except GaNasError:
            continue  # a damaged kept network checks nothing (its export refuses it)
        recorded = meta.get("errors")
        if not isinstance(recorded, dict):
            continue
        try:
            errors = evaluate(network, data.training.select_inputs(network.architecture.inputs))
        except (GaNasError, KeyError, ValueError):
            return KeptNetworkCheck(n + 1, math.inf, f"{folder.name}: its inputs are not in the data")
        n += 1
        for split, values in recorded.items():
            computed = errors.get(split)
            for output, value in (values or {}).items():
                new = None if computed is None else computed.rmse.get(output)
                diff = _relative(value, new)
                if diff > worst:
                    worst, where = diff, f"{folder.name}: {split} {output}"
    return KeptNetworkCheck(n, worst, where)


def _relative(a: float | None, b: float | None) -> float:
    if a is None or b is None:
        return 0.0 if a is None and b is None else math.inf
    if a == b:
        return 0.0
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.inf
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


__all__ = ["KEPT_NETWORK_RTOL", "KeptNetworkCheck", "check_same_data", "kept_network_check"]
