"""What a study runs: its seeds, the configuration of every run, the fixed baselines, its identity.

- **Seeds.** Seed ``i`` (``i = 0 .. N-1``) is ``config.seed + i``. Each run is then exactly
  ``ga-nas run`` of the config with its seed set to it, a study of more seeds extends a smaller one, and the
  seeds need no table to be read. The runs' random streams are still independent: the GA draws
  from ``SeedSequence(seed, spawn_key=...)`` and the trainings from SHA-256 of the seed and the
  network's key (:mod:`ga_nas.evolution.seeding`), both of which mix neighbouring seeds fully.
- **Identity.** A study is its configuration: :func:`study_hash` is the SHA-256 of the config
  document without where the work runs (:data:`FREE_KEYS`: ``runner.workers``, ``backend``,
  ``scheduler``, ``dashboard``, which change no result). A study folder refuses a config with
  another hash, naming the keys that differ.
- **Baselines.** A :class:`Baseline` is a fixed architecture trained over the same seeds: each of
  its runs is an ordinary run of the study's config whose search space holds that network alone
  (no input bits, hidden sizes ``min = max``, one activation per layer; population 2, one
  generation, so one training), on the same data and split, with the same trainer and restarts.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ga_nas.config import validate
from ga_nas.config.run import RunConfig
from ga_nas.encoding import ACTIVATIONS, Architecture
from ga_nas.errors import ConfigError, option
from ga_nas.storage.identity import config_document, differences, identity_document

#: How the seeds derive from the config (written into ``study.json``).
SEED_RULE = "config.seed + i, i = 0 .. seeds - 1"
#: Config keys a study may change between its runs and its resumptions: where the work runs.
FREE_KEYS: tuple[str, ...] = ("runner.workers", "runner.backend", "runner.scheduler", "runner.dashboard")
_MAX_SEED = 2**63 - 1


def study_seeds(config: RunConfig, n_seeds: int) -> tuple[int, ...]:
    """The seeds of a study of ``n_seeds`` runs of ``config``: ``config.seed + i``."""
    if isinstance(n_seeds, bool) or not isinstance(n_seeds, int) or n_seeds < 1:
        raise ConfigError(f"{option('seeds')} {n_seeds!r}: a study needs at least one seed (an integer >= 1)")
    if config.seed + n_seeds - 1 > _MAX_SEED:
        raise ConfigError(f"{option('seeds')} {n_seeds}: seed {config.seed} + {n_seeds - 1} exceeds 2**63 - 1")
    return tuple(config.seed + i for i in range(n_seeds))


def study_document(config: RunConfig) -> dict[str, Any]:
    """What identifies a study: the config document without :data:`FREE_KEYS`."""
    return identity_document(config_document(config), FREE_KEYS)


def study_hash(config: RunConfig) -> str:
    """SHA-256 of :func:`study_document` (``study.json``'s ``config_hash``)."""
    return hashlib.sha256(json.dumps(study_document(config), sort_keys=True).encode()).hexdigest()


def changed_keys(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    """The dotted keys in which two configuration documents differ, :data:`FREE_KEYS` aside."""
    return differences(identity_document(old, FREE_KEYS), identity_document(new, FREE_KEYS))


def with_changes(config: RunConfig, changes: Mapping[str, Any], source: str) -> RunConfig:
    """``config`` with dotted ``changes`` (``{"seed": 3, "runner.workers": 1}``), validated again."""
    doc = config_document(config)
    for dotted, value in changes.items():
        node = doc
        *parents, last = dotted.split(".")
        for part in parents:
            node = node[part]
        node[last] = value
    return validate(RunConfig, doc, source)


@dataclass(frozen=True)
class Baseline:
    """A fixed architecture trained over the study's seeds (the 6-30-3 network of Sec. 5.4.3).

    Attributes:
        hidden: the hidden layer sizes (at most two, as the encoding's; ``()``: none).
        activation: the activation of every hidden layer.
        output_activation: the activation of the output layer.
        inputs: the inputs it reads (``None``: every candidate input of the config).
    """

    hidden: tuple[int, ...]
    activation: str = "tanh"
    output_activation: str = "linear"
    inputs: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "hidden", tuple(self.hidden))
        if self.inputs is not None:
            object.__setattr__(self, "inputs", tuple(self.inputs))
        if len(self.hidden) > 2 or any(isinstance(h, bool) or not isinstance(h, int) or h < 1 for h in self.hidden):
            raise ConfigError(f"{option('baseline')} {list(self.hidden)}: up to two hidden layers of >= 1 nodes each")
        for name in (self.activation, self.output_activation):
            if name not in ACTIVATIONS:
                raise ConfigError(f"{option('baseline')}: unknown activation {name!r}; allowed: {', '.join(ACTIVATIONS)}")

    def architecture(self, config: RunConfig) -> Architecture:
        """The network on ``config``'s data (its candidate inputs unless :attr:`inputs` says)."""
        inputs = self.inputs if self.inputs is not None else tuple(config.data.inputs)
        unknown = [n for n in inputs if n not in config.data.inputs]
        if unknown:
            raise ConfigError(
                f"{option('baseline')}: input(s) {', '.join(unknown)} are not candidates of the config "
                f"({', '.join(config.data.inputs)})"
            )
        return Architecture(inputs, tuple(config.data.outputs), self.hidden, (self.activation,) * len(self.hidden),
                            self.output_activation)

    def slug(self, config: RunConfig) -> str:
        """The folder name of its runs: ``6-30tanh-3linear`` (inputs named when not all)."""
        text = re.sub(r"[()]", "", self.architecture(config).describe())
        if self.inputs is not None and set(self.inputs) != set(config.data.inputs):
            text = "+".join(self.inputs) + "-" + text
        return re.sub(r"[^A-Za-z0-9_.+-]", "_", text)

    def to_json(self) -> dict[str, Any]:
        return {"hidden": list(self.hidden), "activation": self.activation,
                "output_activation": self.output_activation,
                "inputs": None if self.inputs is None else list(self.inputs)}

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> Baseline:
        inputs = doc.get("inputs")
        return cls(tuple(int(h) for h in doc.get("hidden", ())), str(doc.get("activation", "tanh")),
                   str(doc.get("output_activation", "linear")), None if inputs is None else tuple(inputs))


def baseline_config(config: RunConfig, baseline: Baseline) -> RunConfig:
    """The run config that trains ``baseline`` once: ``config`` with a search space of one network."""
    arch = baseline.architecture(config)
    doc = config_document(config)
    doc["name"] = f"{config.name}-baseline"[:64]
    doc["data"]["inputs"] = list(arch.inputs)
    sizes = [*arch.hidden, 0, 0][:2]
    doc["encoding"] = {
        **doc["encoding"], "select_inputs": False, "activation_codes": "spread",
        "hidden1": {"min": sizes[0], "max": sizes[0]}, "hidden2": {"min": sizes[1], "max": sizes[1]},
        "activations": {"hidden": [baseline.activation], "output": [baseline.output_activation]},
    }
    doc["ga"] = {**doc["ga"], "population": 2, "generations": 1, "elitism": 1, "immigrants": 0.0,
                 "selection": {"kind": "tournament", "size": 1}, "stop": {"fitness_goal": None, "stagnation": None}}
    doc["storage"] = {**doc["storage"], "keep_best": 1}
    return validate(RunConfig, doc, f"baseline {arch.describe()}")


def baselines_of(docs: Sequence[Mapping[str, Any]]) -> tuple[Baseline, ...]:
    return tuple(Baseline.from_json(d) for d in docs)
