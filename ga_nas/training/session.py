"""Training a network on a dataset file: what ``ga-nas train`` calls.

:func:`architecture_from_options` and :func:`config_from_options` turn the command's options
(typed values; the command line's text forms are parsed in :mod:`ga_nas.cli.parse`) into the
validated nouns; :func:`train_file` reads the data through
:func:`ga_nas.datasets.io.read_dataset`, trains and optionally saves the network.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ga_nas.atomic import refuse_existing
from ga_nas.config.loading import apply_overrides, read_yaml
from ga_nas.config.training import TRAINER_KINDS, AdamConfig, LMConfig, TrainerSettings, parse_training_config
from ga_nas.encoding import ACTIVATIONS, Architecture
from ga_nas.errors import ConfigError, OutputExistsError, option
from ga_nas.training.data import TrainingData
from ga_nas.training.result import TrainResult


def _column_names(names: Sequence[str], name: str) -> tuple[str, ...]:
    if isinstance(names, str):
        raise ConfigError(f"{option(name)} {names!r}: give a sequence of column names, e.g. ('Fy', 'Mz', 'Fz')")
    names = tuple(names)
    if not names or any(not isinstance(n, str) or not n for n in names):
        raise ConfigError(f"{option(name)} {names!r}: give one or more column names, e.g. ('Fy', 'Mz', 'Fz')")
    if len(set(names)) != len(names):
        raise ConfigError(f"{option(name)} {','.join(names)!r}: a column is named twice")
    return names


def architecture_from_options(
    inputs: Sequence[str],
    outputs: Sequence[str],
    hidden: Sequence[int] = (),
    activation: str | Sequence[str] = "tanh",
    output_activation: str = "linear",
) -> Architecture:
    """The network that ``ga-nas train`` trains: ``inputs`` and ``outputs`` are column names,
    ``hidden`` the hidden layer sizes (``()``: no hidden layer), ``activation`` one activation
    for every hidden layer or one per layer."""
    ins, outs = _column_names(inputs, "inputs"), _column_names(outputs, "outputs")
    both = sorted(set(ins) & set(outs))
    if both:
        raise ConfigError(f"{option('inputs')} and {option('outputs')} share {both}")
    sizes = tuple(hidden)
    for size in sizes:
        if isinstance(size, bool) or not isinstance(size, int) or size < 1:
            raise ConfigError(
                f"{option('hidden')} {list(sizes)}: layer sizes must be integers >= 1 (got {size!r}); "
                "an empty sequence means no hidden layer"
            )
    names = (activation,) if isinstance(activation, str) else tuple(activation)
    for name in names:
        if name not in ACTIVATIONS:
            raise ConfigError(f"{option('activation')}: unknown activation {name!r}; allowed: {', '.join(ACTIVATIONS)}")
    if len(names) == 1:
        names = names * len(sizes)
    elif len(names) != len(sizes):
        raise ConfigError(
            f"{option('activation')} {','.join(names)!r}: give one activation for all hidden layers or one "
            f"per layer ({len(sizes)})"
        )
    if output_activation not in ACTIVATIONS:
        raise ConfigError(
            f"{option('output_activation')}: unknown activation {output_activation!r}; "
            f"allowed: {', '.join(ACTIVATIONS)}"
        )
    return Architecture(ins, outs, sizes, names, output_activation)


def config_from_options(
    trainer: str | None = None,
    config_file: str | os.PathLike[str] | None = None,
    overrides: Sequence[str] = (),
    **settings: Any,
) -> LMConfig | AdamConfig:
    """The trainer configuration: the ``training`` section of ``config_file`` (or the whole
    file if it has none; only its shared settings if ``trainer`` names another kind), then
    the ``overrides`` (``key=value`` strings, as :func:`ga_nas.config.apply_overrides` takes
    them), then the explicit ``settings`` (``epochs=...``; ``None``
    values are skipped)."""
    data: dict[str, Any] = {}
    source = None
    if config_file is not None:
        source = str(config_file)
        section = read_yaml(config_file)
        section = section.get("training", section)
        if not isinstance(section, Mapping):
            raise ConfigError(f"{config_file}: training: expected a mapping of trainer settings, got {section!r}")
        data = dict(section)
    if trainer is not None and trainer not in TRAINER_KINDS:
        raise ConfigError(f"{option('trainer')} {trainer!r}: allowed: {', '.join(TRAINER_KINDS)}")
    if trainer is not None:
        if data.get("kind", trainer) != trainer:
            # the file is for another trainer: keep only its shared settings
            data = {k: v for k, v in data.items() if k in TrainerSettings.model_fields}
        data["kind"] = trainer
    data = apply_overrides(data, overrides)
    data.update({k: v for k, v in settings.items() if v is not None})
    return parse_training_config(data, source)


@dataclass(frozen=True)
class TrainingRun:
    """The outcome of :func:`train_file`: the result, the data it came from, where it was saved."""

    result: TrainResult
    data_path: Path
    data_fingerprint: str
    data_summary: str
    saved: Path | None

    def to_dict(self) -> dict[str, Any]:
        out = self.result.to_dict(history=False)
        out["data"] = {"path": str(self.data_path), "fingerprint": self.data_fingerprint}
        out["saved"] = None if self.saved is None else str(self.saved)
        return out


def train_file(
    data_path: str | os.PathLike[str],
    architecture: Architecture,
    config: LMConfig | AdamConfig,
    *,
    seed: int = 0,
    save: str | os.PathLike[str] | None = None,
    force: bool = False,
    split_column: str = "split",
) -> TrainingRun:
    """Read ``data_path``, train ``architecture`` with ``config`` and ``seed``, and save the
    network (``model.safetensors`` + ``model.json``) into ``save`` if given.

    An existing model in ``save`` is refused before training unless ``force``.
    """
    from ga_nas.datasets.io import read_dataset
    from ga_nas.models.io import MODEL_JSON, MODEL_WEIGHTS, save_network
    from ga_nas.training.factory import make_trainer

    save_dir = None if save is None else Path(save)
    if save_dir is not None:
        refuse_existing([save_dir / MODEL_JSON, save_dir / MODEL_WEIGHTS], force=force, folder=save_dir)
        if save_dir.exists() and not save_dir.is_dir():
            raise OutputExistsError(f"{save_dir}: exists and is not a folder")
    trainer = make_trainer(config)  # a bad device is refused here, before reading data
    from ga_nas.columns import base_columns, with_derived
    from ga_nas.training.memory import check_training_fits

    what = f"{option('hidden')} {','.join(map(str, architecture.hidden)) or '(none)'}"
    fix = "use fewer hidden nodes" + (" or the adam trainer" if config.kind == "lm" else "")
    check_training_fits(architecture, 1, config, what=what, fix=fix)  # before the data is read

    columns = base_columns([*architecture.inputs, *architecture.outputs])
    dataset = read_dataset(data_path, columns=columns)
    data = TrainingData.from_frame(
        with_derived(dataset.frame, architecture.inputs), architecture.inputs, architecture.outputs,
        split_column=split_column,
        fingerprint=dataset.fingerprint,
    )
    check_training_fits(architecture, data.train.n, config, what=what, fix=fix)  # and with the data's rows
    result = trainer.train(architecture, data, seed=seed)
    if save_dir is not None:
        errors = {split: (result.rmse(split) or {}) for split in ("train", "val", "test")}
        save_network(
            result.network,
            save_dir,
            overwrite=force,
            extra={
                "errors": errors,
                "seed": seed,
                "data_fingerprint": dataset.fingerprint,
                "data_path": str(dataset.path),
                # the mu_u definition of the data (its sidecar; Eq. 3.22 lateral where none is recorded)
                "utilisation": dataset.utilisation or "lateral",
                "training": {
                    "trainer": result.trainer,
                    "status": result.status,
                    "stop_reason": result.stop_reason,
                    "epochs": result.epochs,
                    "best_restart": result.best_restart,
                    "config": dict(result.config),
                },
            },
        )
    return TrainingRun(result, Path(dataset.path), dataset.fingerprint, data.describe(), save_dir)
