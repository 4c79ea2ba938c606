"""Two networks in series (Pasterkamp 1997, Fig. 5.17): a first network estimates signals (e.g.
the suspension network: six suspension signals -> Fx, Fy, Fz, Mz) that a second, a friction
model (e.g. a tyre network: Fy_Fz, Mz_Fz, Fz -> alpha, mu_u, mu), reads in place of measured ones.

The first network's outputs stand in for the measured signals everywhere the second would read
them: its inputs, its derived inputs (``Fy_Fz = Fy_hat / Fz_hat``), and -- where the second gives
only ``mu_u`` or only ``mu`` -- the derivation of the other and the reliability test (the planar
force and the load). The chain reads only the first network's inputs from the data. A signal the
second needs that the first neither gives nor reads is refused (:func:`check_chain`). A derived
input whose estimated load is not above 0 is NaN for that row, which makes the row unreliable
(the outputs stay finite, see :mod:`ga_nas.estimator.derive`).

On disk a chain is one folder (:data:`CHAIN_JSON` and a model folder per network, ``first/`` and
``second/``, each as ``ga-nas export`` writes it, integrity-checked when read), written by
``ga-nas export`` with the option ``chain`` (FIRST SECOND) (:func:`ga_nas.export.chain.save_chain`) and read
by :meth:`ChainedEstimator.load` (and :func:`~ga_nas.estimator.load_estimator`).
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ga_nas.columns import DERIVED, base_columns
from ga_nas.errors import ModelFileError
from ga_nas.estimator.base import BaseFrictionEstimator
from ga_nas.estimator.derive import FORCE_SIGNALS, reads_forces
from ga_nas.estimator.forward import LeanMLP
from ga_nas.estimator.settings import ReliabilitySettings

CHAIN_JSON = "chain.json"
CHAIN_KIND = "ga-nas chain"
CHAIN_SCHEMA = 1
PARTS = ("first", "second")


def check_chain(first_inputs: Sequence[str], first_outputs: Sequence[str], second: BaseFrictionEstimator) -> list[str]:
    """The signals the second network needs (its inputs' base signals and, where it derives mu or
    mu_u, ``Fy`` and ``Fz``) that the first neither gives nor reads; empty if none."""
    have = set(first_outputs) | set(base_columns(first_inputs))
    need = [*base_columns(second.inputs), *(FORCE_SIGNALS if reads_forces(second.gives) else ())]
    return [n for n in dict.fromkeys(need) if n not in have]


def chain_refusal(first: str, first_outputs: Sequence[str], second: str, lacking: Sequence[str]) -> str:
    return (f"cannot chain {first} -> {second}: the second needs {', '.join(map(repr, lacking))}, which the "
            f"first network neither gives (it gives {', '.join(first_outputs)}) nor reads")


class ChainedEstimator(BaseFrictionEstimator):
    """Two networks in series (see the module docstring): ``first`` any saved network
    (:class:`ga_nas.models.Network`), ``second`` a :class:`~ga_nas.estimator.FrictionEstimator`."""

    def __init__(self, first: Any, second: Any, *, reliability: ReliabilitySettings | None = None,
                 source: str = "chain") -> None:
        super().__init__(reliability=reliability)
        arch1 = first.architecture
        lacking = check_chain(arch1.inputs, arch1.outputs, second)
        if lacking:
            from ga_nas.errors import ConfigError

            raise ConfigError(chain_refusal("the first network", arch1.outputs, second.source, lacking))
        self.first, self.second = first, second
        self.source = source
        self.inputs = tuple(arch1.inputs)
        self.gives = tuple(second.gives)
        self.utilisation = second.utilisation
        self.provides = tuple(s for s in ("Fx", *FORCE_SIGNALS) if s in arch1.outputs)
        self.model_dir: Path | None = None
        self.metadata: dict[str, Any] = {}
        self._mlp1 = LeanMLP.from_network(first)
        self._outputs1 = tuple(arch1.outputs)
        self._mlp2 = second.forward_pass
        self._gives2 = tuple(second.gives)
        self._provided = tuple((name, self._outputs1.index(name)) for name in self.provides)
        self._plan = tuple(self._source(name) for name in second.inputs)

    def _source(self, name: str) -> tuple[Any, ...]:
        """Where one sample's value of the second network's input ``name`` comes from:
        ``(0, i)`` the i-th measured input, ``(1, j)`` the j-th estimate, ``(2, a, b)`` the ratio."""
        if name in DERIVED:
            numerator, load = DERIVED[name]
            return (2, self._source(numerator), self._source(load))
        if name in self._outputs1:
            return (1, self._outputs1.index(name))
        return (0, self.inputs.index(name))

    @classmethod
    def load(cls, folder: str | os.PathLike[str], *, reliability: ReliabilitySettings | None = None) -> ChainedEstimator:
        """The chain saved in ``folder`` (:func:`save_chain`)."""
        from ga_nas.estimator.network import FrictionEstimator
        from ga_nas.models import load_network_with_metadata

        folder = Path(folder)
        doc = read_chain_json(folder)
        first, _ = load_network_with_metadata(folder / "first")
        second = FrictionEstimator.load(folder / "second", reliability=reliability)
        chain = cls(first, second, reliability=reliability, source=str(folder / CHAIN_JSON))
        chain.metadata = doc
        return chain

    # ------------------------------------------------------------------ estimates

    def _second_inputs(self, values: dict[str, Any]) -> list[Any]:
        """The second network's inputs from the measured and the estimated signals; a derived
        input's load not above 0 gives NaN."""
        out = []
        for name in self.second.inputs:
            if name in DERIVED:
                numerator, load = DERIVED[name]
                num, den = values[numerator], values[load]
                if isinstance(den, np.ndarray):
                    with np.errstate(divide="ignore", invalid="ignore"):
                        out.append(np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan))
                else:
                    out.append(num / den if den > 0 else float("nan"))
            else:
                out.append(values[name])
        return out

    def raw_estimates(self, signals: Sequence[np.ndarray]) -> dict[str, np.ndarray]:
        values: dict[str, Any] = dict(zip(self.inputs, signals, strict=True))
        y1 = self._mlp1.forward(list(signals))
        estimated = {name: np.ascontiguousarray(y1[:, i]) for i, name in enumerate(self._outputs1)}
        values.update(estimated)
        raw = self.second.raw_estimates(self._second_inputs(values))
        return {**raw, **{name: estimated[name] for name in self.provides}}

    def raw_estimate_one(self, values: Sequence[float]) -> tuple[dict[str, float], bool]:
        y1 = self._mlp1.forward_one(values)
        sources = (values, y1)
        x2 = []
        for where in self._plan:  # the same IEEE operations as _second_inputs
            if where[0] == 2:
                (i, a), (j, b) = where[1], where[2]
                num, den = float(sources[i][a]), float(sources[j][b])
                x2.append(num / den if den > 0 else float("nan"))
            else:
                x2.append(float(sources[where[0]][where[1]]))
        y2 = self._mlp2.forward_one(x2)
        raw = {name: y2[k] for k, name in enumerate(self._gives2)}
        for name, j in self._provided:
            raw[name] = float(y1[j])
        return raw, True

    def describe(self) -> dict[str, Any]:
        arch1 = self.first.architecture
        return {**super().describe(), "chain": [
            {"architecture": arch1.describe(), "inputs": list(arch1.inputs), "outputs": list(arch1.outputs)},
            self.second.describe()], "provides": list(self.provides)}


# --------------------------------------------------------------------------- files


def read_chain_json(folder: Path) -> dict[str, Any]:
    path = folder / CHAIN_JSON
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ModelFileError(f"{path}: cannot be read as a chain ({exc})") from None
    if not isinstance(doc, dict) or doc.get("kind") != CHAIN_KIND or doc.get("schema_version") != CHAIN_SCHEMA:
        raise ModelFileError(f"{path}: not a ga-nas chain (kind {CHAIN_KIND!r}, schema_version {CHAIN_SCHEMA})")
    return doc


def is_chain(path: str | os.PathLike[str]) -> bool:
    return (Path(path) / CHAIN_JSON).is_file()


__all__ = ["CHAIN_JSON", "CHAIN_KIND", "CHAIN_SCHEMA", "PARTS", "ChainedEstimator", "chain_refusal", "check_chain", "is_chain", "read_chain_json"]
