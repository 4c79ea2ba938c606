"""Training a member of a run again from its record, and checking that it reproduces the run.

The member is trained exactly as the run's workers trained it: the same data (read or generated
again from the run's configuration, checked against the run's data fingerprint), the same
trainer configuration, the member's recorded seed, one torch thread, and the same evaluation
code (:func:`ga_nas.fitness.evaluate.evaluate_member`). On the machine the run was made on, the
result must then equal the record bit for bit: status, epochs, stop reason, fitness, accuracy,
the normalised errors and the RMSE of every output on every split; and, when the run kept the
member's network, every weight. On another machine (another CPU, BLAS or C library: run.json's
machine record, :mod:`ga_nas.machine`), or on data that differ from the run's in their last bits,
bits need not match: the numbers must then agree within
:data:`~ga_nas.machine.CROSS_MACHINE_RTOL` (weights relative to their layer's largest
magnitude) and the counts and words (status, epochs, stop reason) exactly. Anything else is a
:class:`RetrainMismatchError` that lists what differs.

Before training, the record's identity is checked: its architecture must have its key, its
genome must decode to it, and its seed must be the one the run's master seed gives that key.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ga_nas.errors import CheckpointError, GaNasError
from ga_nas.machine import gram_kernel_of
from ga_nas.models import Network
from ga_nas.storage.reader import RunSnapshot

if TYPE_CHECKING:
    from ga_nas.storage.opened import OpenedRun
from ga_nas.storage.records import EvaluationRecord

#: The record fields a retraining must reproduce (besides the errors and the weights).
COMPARED_FIELDS: tuple[str, ...] = ("status", "n_params", "epochs", "stop_reason", "fitness", "accuracy")


class RetrainMismatchError(CheckpointError):
    """The retrained member does not reproduce its record (or the kept weights)."""

    def __init__(self, message: str, report: RetrainReport | None = None) -> None:
        super().__init__(message)
        self.report = report


@dataclass(frozen=True, eq=False)
class Comparison:
    """One compared quantity: ``field`` (dotted, e.g. ``errors.val.alpha``), the recorded and
    the retrained value; for weights the largest absolute difference."""

    field: str
    recorded: Any
    retrained: Any
    max_abs_diff: float | None = None

    @property
    def same(self) -> bool:
        if isinstance(self.recorded, np.ndarray) or isinstance(self.retrained, np.ndarray):
            return bool(np.array_equal(self.recorded, self.retrained))
        return _same(self.recorded, self.retrained)

    def within(self, rtol: float) -> bool:
        """Equal, or numbers (and weights, relative to their largest magnitude) within ``rtol``."""
        if self.same:
            return True
        a, b = self.recorded, self.retrained
        if isinstance(a, np.ndarray) and isinstance(b, np.ndarray):
            scale = max(float(np.max(np.abs(a), initial=0.0)), float(np.max(np.abs(b), initial=0.0)), 1e-300)
            return a.shape == b.shape and self.max_abs_diff is not None and self.max_abs_diff <= rtol * scale
        if isinstance(a, float) and isinstance(b, float) and math.isfinite(a) and math.isfinite(b):
            return abs(a - b) <= rtol * max(abs(a), abs(b))
        return False

    def describe(self) -> str:
        if self.max_abs_diff is not None:
            return f"{self.field}: largest difference {self.max_abs_diff:.3g}"
        return f"{self.field}: recorded {self.recorded!r}, retrained {self.retrained!r}" + _relative(self)

    def to_dict(self) -> dict[str, Any]:
        if self.max_abs_diff is not None or isinstance(self.recorded, np.ndarray):
            return {"field": self.field, "same": self.same, "max_abs_diff": self.max_abs_diff or 0.0}
        return {"field": self.field, "same": self.same, "recorded": self.recorded, "retrained": self.retrained}


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return a == b or (math.isnan(a) and math.isnan(b))
    return a == b


def _relative(c: Comparison) -> str:
    a, b = c.recorded, c.retrained
    if isinstance(a, float) and isinstance(b, float) and a != b and math.isfinite(a) and math.isfinite(b):
        return f" (relative difference {abs(a - b) / max(abs(a), abs(b), 1e-300):.2g})"
    return ""


@dataclass(frozen=True)
class RetrainReport:
    """The outcome of retraining one member.

    Attributes:
        key: the member's key.
        comparisons: every compared quantity, in order.
        weights_compared: whether the run kept the member's network to compare the weights with.
        network: the retrained network.
        record: the retrained evaluation record.
        time_s: the wall time of the retraining [s].
    """

    key: str
    comparisons: tuple[Comparison, ...]
    weights_compared: bool
    network: Network
    record: dict[str, Any] = field(repr=False)
    time_s: float = 0.0
    #: ``None``: bit for bit required (the run's machine and data bits); else the tolerance, and why
    tolerance: float | None = None
    why_tolerance: str | None = None

    @property
    def exact(self) -> bool:
        """Every compared value equal to the bit."""
        return all(c.same for c in self.comparisons)

    @property
    def matches(self) -> bool:
        """Reproduced: bit for bit, or within :attr:`tolerance` where one applies."""
        return not self.differences

    @property
    def differences(self) -> list[Comparison]:
        if self.tolerance is None:
            return [c for c in self.comparisons if not c.same]
        return [c for c in self.comparisons if not c.within(self.tolerance)]

    def to_dict(self) -> dict[str, Any]:
        return {
            "reproduced": self.matches,
            "bit_for_bit": self.exact,
            "tolerance": self.tolerance,
            **({"why_tolerance": self.why_tolerance} if self.why_tolerance else {}),
            "threads": 1,
            "weights_compared": self.weights_compared,
            "time_s": round(self.time_s, 3),
            "compared": [c.to_dict() for c in self.comparisons],
        }


def check_identity(snapshot: RunSnapshot, record: EvaluationRecord, config: Any) -> None:
    """The record's key, architecture, genome and seed agree with each other and with the run."""
    from ga_nas.encoding import GenomeLayout
    from ga_nas.evolution import evaluation_seed

    key = record.key
    problems = []
    arch = record.architecture  # validated when the record was read
    if arch.key != key:
        problems.append(f"its architecture has the key {arch.key!r}")
    layout = GenomeLayout.from_config(config.encoding, config.data.inputs, config.data.outputs)
    try:
        decoded = layout.key(record.genome)
    except (GaNasError, ValueError) as exc:
        problems.append(f"its genome {record.genome!r} does not fit the run's layout ({exc})")
    else:
        if decoded != key:
            problems.append(f"its genome {record.genome!r} decodes to {decoded!r}")
    expected = evaluation_seed(config.seed, key)
    if record.seed != expected:
        problems.append(f"its seed is {record.seed!r}, the run's seed {config.seed} gives {expected}")
    if problems:
        raise RetrainMismatchError(
            f"{snapshot.directory.journal_path}: the record of {key} is inconsistent: " + "; ".join(problems)
        )


def retrain_member(
    run: OpenedRun, record: EvaluationRecord, *, kept: Network | None = None, setup: Any = None
) -> RetrainReport:
    """Train ``record``'s member of the opened ``run`` again and compare (see the module docstring).

    ``kept``: the run's copy of the network, compared weight by weight when given. The run's
    setup (configuration, data, evaluation context) is the one a resume builds
    (:func:`ga_nas.runner.setup.setup_of`); ``setup``: one already built by it.

    Returns the report whether or not the retraining matches; the caller decides
    (``report.matches``). Raises :class:`RetrainMismatchError` when the record itself is
    inconsistent, :class:`ConfigError` when the data changed since the run.
    """
    from ga_nas.runner.setup import setup_of

    snapshot = run.snapshot
    check_identity(snapshot, record, run.valid_config)
    if setup is None:
        setup = setup_of(run, purpose="the member can only be retrained on the run's data")
    with gram_kernel_of(run.info.machine):  # the Gauss-Newton kernel the run computed with
        return _retrain(run, record, kept, setup)


def _retrain(run: OpenedRun, record: EvaluationRecord, kept: Network | None, setup: Any) -> RetrainReport:
    from ga_nas.fitness.evaluate import EvaluationTask, evaluate_member

    snapshot = run.snapshot
    tolerance, why = _tolerance(snapshot, setup.data)
    task = EvaluationTask(
        key=record.key, genome=record.genome, architecture=record.architecture.to_dict(), seed=record.seed,
        generation=record.generation,
    )
    started = time.perf_counter()
    from ga_nas.training.threads import compute_threads

    with compute_threads(1):  # one thread, torch's and the BLAS's, as the run's workers train
        for cap in _rungs_of(run, record) or (None,):  # a multi-fidelity record: its rungs again, in turn
            result = evaluate_member(replace(task, epochs=cap), setup.context)
            new = result.record
            task = replace(task, resume=new.resume)
    elapsed = time.perf_counter() - started
    new = result.record
    recorded, retrained = record.to_json(), new.to_json()
    comparisons = [Comparison(name, recorded.get(name), retrained.get(name)) for name in COMPARED_FIELDS]
    outputs = list(record.architecture.outputs)
    for output in outputs:
        comparisons.append(Comparison(f"nrmse.{output}", _get(recorded, "nrmse", output), _get(retrained, "nrmse", output)))
    for split in ("train", "val", "test"):
        for output in outputs:
            comparisons.append(Comparison(f"errors.{split}.{output}", record.error(split, output), new.error(split, output)))
    network = result.network
    if network is None:
        raise RetrainMismatchError(f"{record.key}: the retraining diverged; the record says {record.status.value!r}")
    if kept is not None:
        comparisons += _weight_comparisons(kept, network)
    return RetrainReport(
        key=record.key, comparisons=tuple(comparisons), weights_compared=kept is not None,
        network=network, record=retrained, time_s=elapsed, tolerance=tolerance, why_tolerance=why,
    )


def _rungs_of(run: OpenedRun, record: EvaluationRecord) -> tuple[int, ...]:
    """The epoch caps a multi-fidelity record was trained through (rung 0 to the rung its training
    id names: ``<unit>~e<cap>``); ``()`` for a full training of the default evaluation."""
    if record.fidelity is None or record.training is None or "~e" not in record.training:
        return ()
    config = run.valid_config
    reached = int(record.training.rsplit("~e", 1)[1])
    return tuple(c for c in config.fitness.fidelity.rungs(int(config.training.epochs)) if c <= reached)


def _tolerance(snapshot: RunSnapshot, data: Any) -> tuple[float | None, str | None]:
    """Bit for bit on the run's machine and data; :data:`CROSS_MACHINE_RTOL` elsewhere, and why."""
    from ga_nas.machine import CROSS_MACHINE_RTOL, machine_differences, machine_record

    here = machine_record()
    reasons = list(dict.fromkeys(d for m in snapshot.info.machines() for d in machine_differences(m, here)))
    if data.tolerated is not None:
        reasons.append(f"the data differ from the run's in their last bits ({data.tolerated.describe()})")
    return (CROSS_MACHINE_RTOL, "; ".join(reasons)) if reasons else (None, None)


def _weight_comparisons(kept: Network, network: Network) -> list[Comparison]:
    out = []
    for i, (a, b) in enumerate(zip(kept.layers, network.layers, strict=True)):
        for part in ("weight", "bias"):
            x, y = getattr(a, part), getattr(b, part)
            diff = float(np.max(np.abs(x - y))) if x.shape == y.shape else math.inf
            out.append(Comparison(f"weights.layers.{i}.{part}", x, y, max_abs_diff=diff))
    out.append(Comparison("weights.input_scaling", kept.input_scaler == network.input_scaler, True))
    out.append(Comparison("weights.output_scaling", kept.output_scaler == network.output_scaler, True))
    return out


def _get(doc: Any, *path: str) -> Any:
    for part in path:
        if not isinstance(doc, Mapping):
            return None
        doc = doc.get(part)
    return doc
