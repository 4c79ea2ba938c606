"""The network friction estimator: a saved MLP (``model.json`` + ``model.safetensors``) that maps
measured tyre signals to the side slip angle and the friction coefficient (Pasterkamp 1997, Ch. 5).

What a model may hold to be used here:

- **outputs**: ``alpha`` and ``mu``, ``alpha`` and ``mu_u``, or all three, in any order
  (units ``rad`` and ``-``); ``mu`` or ``mu_u``, whichever the network lacks, is derived from
  the measured force (:mod:`ga_nas.estimator.derive`);
- **inputs**: signals of :mod:`ga_nas.columns` other than the labels (``split``,
  ``manoeuvre``, ``wheel``) and the quantities being estimated (``alpha``, ``mu``, ``mu_u``,
  ``friction``), each with the unit the column registry gives it;
- **versions**: ``schema_version`` 1 (checked by :func:`ga_nas.models.load_network`). A model
  written by a later ga-nas release series (a higher major version, or a higher minor version
  while the major is 0) is loaded with a :class:`ModelVersionWarning`: the file format is fixed
  by ``schema_version``, so such a model reads correctly, but it may rely on behaviour this
  release lacks.

Anything else is refused with a :class:`~ga_nas.errors.ModelFileError` naming ``model.json``
and the offending entry.
"""

from __future__ import annotations

import os
import re
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ga_nas.columns import COLUMNS, LABEL_COLUMNS
from ga_nas.errors import ModelFileError
from ga_nas.estimator.base import BaseFrictionEstimator, check_signal_unit
from ga_nas.estimator.derive import ESTIMATED
from ga_nas.estimator.forward import LeanMLP
from ga_nas.estimator.settings import ReliabilitySettings

#: Columns a network may not take as inputs: labels and what it is to estimate.
FORBIDDEN_INPUTS: frozenset[str] = frozenset(LABEL_COLUMNS | {"alpha", "mu", "mu_u", "friction"})


class ModelVersionWarning(UserWarning):
    """The model was written by a later ga-nas release series than the one reading it."""


class FrictionEstimator(BaseFrictionEstimator):
    """Estimates ``alpha``, ``mu_u`` and ``mu`` with a trained network.

    Build it with :meth:`load` from a model folder, or directly from a
    :class:`ga_nas.models.Network`. ``reliability``: see
    :class:`~ga_nas.estimator.settings.ReliabilitySettings`. The forward pass is
    :class:`~ga_nas.estimator.forward.LeanMLP` (float64 numpy, no torch).
    """

    def __init__(
        self,
        network: Any,
        *,
        reliability: ReliabilitySettings | None = None,
        source: str = "network",
        metadata: Mapping[str, Any] | None = None,
        utilisation: str | None = None,
    ) -> None:
        super().__init__(reliability=reliability)
        arch = network.architecture
        self.source = source
        problems = check_network_signals(arch.inputs, arch.outputs)
        if problems:
            raise ModelFileError(f"{source}: {not_a_friction_model(arch.inputs, arch.outputs, problems)}")
        self.inputs = tuple(arch.inputs)
        self.gives = tuple(arch.outputs)
        self.network = network
        self.metadata: dict[str, Any] = dict(metadata or {})
        #: The model folder it was loaded from (:meth:`load`), ``None`` for a network given directly.
        self.model_dir: Path | None = None
        self.utilisation = _utilisation(utilisation, self.metadata, source)
        self._mlp = LeanMLP.from_network(network)
        self._index = {name: i for i, name in enumerate(self.gives)}

    @classmethod
    def load(
        cls, model_dir: str | os.PathLike[str], *, reliability: ReliabilitySettings | None = None
    ) -> FrictionEstimator:
        """The estimator of a saved network (a folder with ``model.json`` and its weights).

        The folder is read by :func:`ga_nas.models.load_network_with_metadata`, which verifies
        its SHA-256s. Raises :class:`~ga_nas.errors.ModelFileError` naming ``model.json`` and the
        entry for a missing, broken or changed file, a network that is not a friction model
        (other outputs than alpha and mu or mu_u, or inputs that are not tyre signals: the
        message points to ``ga-nas predict``, which runs any network), or a unit that differs
        from the column registry; warns with :class:`ModelVersionWarning` for a model of a
        later ga-nas release series.
        """
        from ga_nas.models import MODEL_JSON, load_network_with_metadata

        model_dir = Path(model_dir)
        json_path = model_dir / MODEL_JSON
        network, doc = load_network_with_metadata(model_dir)
        arch = network.architecture
        problems = check_network_signals(arch.inputs, arch.outputs)
        if problems:
            raise ModelFileError(f"{json_path}: {not_a_friction_model(arch.inputs, arch.outputs, problems)}")
        for group in ("inputs", "outputs"):
            for i, item in enumerate(doc[group]):
                problem = check_signal_unit(item["name"], item.get("unit", ""), f"{group}[{i}]")
                if problem:
                    raise ModelFileError(f"{json_path}: {problem}")
        _check_version(doc, json_path)
        estimator = cls(network, reliability=reliability, source=str(json_path), metadata=doc)
        estimator.model_dir = model_dir
        return estimator

    def check_inputs(self, signals: Mapping[str, np.ndarray], data_name: str) -> None:
        """Warn for input columns far outside the range the network was trained on
        (:mod:`ga_nas.models.ranges`); the estimates are the same either way."""
        if not hasattr(self.network, "input_scaler"):
            return
        from ga_nas.models.ranges import warn_outside_training_range

        x = np.column_stack([signals[name] for name in self.inputs])
        warn_outside_training_range(self.network, x, data_name, self.inputs)

    @property
    def forward_pass(self) -> LeanMLP:
        """The network as :class:`~ga_nas.estimator.forward.LeanMLP` (what the estimates run on)."""
        return self._mlp

    # ------------------------------------------------------------------ estimates

    def raw_estimates(self, signals: Sequence[np.ndarray]) -> dict[str, np.ndarray]:
        y = self._mlp.forward(list(signals))
        return {name: np.ascontiguousarray(y[:, i]) for name, i in self._index.items()}

    def raw_estimate_one(self, values: Sequence[float]) -> tuple[dict[str, float], bool]:
        y = self._mlp.forward_one(values)
        return {name: y[i] for name, i in self._index.items()}, True

    def describe(self) -> dict[str, Any]:
        arch = self.network.architecture
        return {
            **super().describe(),
            "architecture": arch.describe(),
            "n_params": int(arch.n_params),
            "fitness": self.metadata.get("fitness"),
            "data_fingerprint": self.metadata.get("data_fingerprint"),
        }


def _utilisation(given: str | None, metadata: Mapping[str, Any], source: str) -> str:
    """The ``mu_u`` definition of a network: as given, else ``model.json``'s ``utilisation`` (the
    training data's), else ``resultant`` for a saved model from before it was recorded (the only
    definition then), else ``lateral`` (Eq. 3.22)."""
    from ga_nas.tyres.base import UTILISATIONS

    value = given if given is not None else metadata.get("utilisation")
    if value is None:
        value = "resultant" if "schema_version" in metadata else "lateral"
    if value not in UTILISATIONS:
        raise ModelFileError(f"{source}: utilisation {value!r} is not one of {', '.join(UTILISATIONS)}")
    return str(value)


def not_a_friction_model(inputs: Sequence[str], outputs: Sequence[str], problems: Sequence[str]) -> str:
    """Why the friction estimator refuses a network (``problems`` from :func:`check_network_signals`),
    with the command that runs any network."""
    gives = f"it gives {', '.join(outputs)} from {', '.join(inputs)}"
    if any(p.startswith("outputs") for p in problems):
        what = "not a friction model"
        need = "a friction model gives alpha and mu or mu_u from tyre signals"
    else:
        what = "not a network the friction estimator can use"
        need = "its inputs must be measured tyre signals"
    return (f"{what}: {gives}; {need} ({problems[0]}); run any network with `ga-nas predict` "
            "(and score it with `ga-nas evaluate`)")


def check_network_signals(inputs: Sequence[str], outputs: Sequence[str]) -> list[str]:
    """What is wrong with a network's input and output names for friction estimation (empty
    if nothing)."""
    problems = []
    for i, name in enumerate(outputs):
        if name not in ESTIMATED:
            problems.append(
                f"outputs[{i}] {name!r} is not a quantity the friction estimator estimates "
                f"(allowed outputs: {', '.join(ESTIMATED)})"
            )
    if "alpha" not in outputs:
        problems.append(f"outputs {list(outputs)} lack 'alpha' (the side slip angle)")
    if "mu" not in outputs and "mu_u" not in outputs:
        problems.append(f"outputs {list(outputs)} need 'mu' or 'mu_u' (or both)")
    for i, name in enumerate(inputs):
        if name in FORBIDDEN_INPUTS:
            problems.append(
                f"inputs[{i}] {name!r} cannot be an input of a friction estimator "
                "(a label or a quantity it estimates)"
            )
        elif name not in COLUMNS:
            problems.append(f"inputs[{i}] {name!r} is not a known signal (known: {', '.join(COLUMNS)})")
    return problems


_VERSION = re.compile(r"^(\d+)\.(\d+)")


def _release_series(version: str) -> tuple[int, int] | None:
    """``(major, minor)`` for 0.x releases (where a minor release may break), ``(major, 0)``
    otherwise; ``None`` if ``version`` cannot be read."""
    match = _VERSION.match(version or "")
    if not match:
        return None
    major, minor = int(match.group(1)), int(match.group(2))
    return (0, minor) if major == 0 else (major, 0)


def _check_version(doc: Mapping[str, Any], json_path: Path) -> None:
    from ga_nas import __version__

    versions = doc.get("versions")
    written = versions.get("ga_nas") if isinstance(versions, Mapping) else None
    if not isinstance(written, str):
        return  # a hand-written model need not say
    ours, theirs = _release_series(__version__), _release_series(written)
    if ours is None or theirs is None or "+unknown" in __version__:
        return
    if theirs > ours:
        warnings.warn(
            f"{json_path}: written by ga-nas {written}, a later release series than this ga-nas "
            f"{__version__}; the format (schema_version {doc.get('schema_version')}) is read as usual",
            ModelVersionWarning,
            stacklevel=3,
        )


__all__ = ["FORBIDDEN_INPUTS", "FrictionEstimator", "ModelVersionWarning", "check_network_signals", "not_a_friction_model"]
