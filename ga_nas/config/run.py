"""The run configuration: what ``ga-nas run CONFIG.yaml`` reads.

The schema is a contract with users' files (keys may be added, never renamed)::

    name: thesis-run1
    seed: 1
    data: {path: datasets/x.parquet, inputs: [Fy, Mz, Fz], outputs: [alpha, mu],
           split: {column: split}, scaling: minmax}
    encoding: {select_inputs: true, hidden1: {max: 16}, hidden2: {max: 8},
               activations: {hidden: [linear, logistic, tanh], output: [linear, logistic, tanh]}}
    training: {kind: lm, epochs: 200, restarts: 2}
    fitness: {accuracy: inverse_nrmse, INI: 0.0, HNI1: 0.05, HNI2: 0.1}
    ga: {population: 20, generations: 20, selection: {kind: tournament, size: 3}, elitism: 1,
         crossover: {kind: one_point, prob: 0.8}, mutation: {bit_prob: 0.05}, immigrants: 0.1,
         stop: {fitness_goal: null, stagnation: null}}
    runner: {backend: loky, workers: 2, eval_timeout_s: 600, retries: 1}

``data`` takes ``generate: <dataset spec>`` (see :mod:`ga_nas.config.dataset`) instead of
``path``, so that a config carries its own data; ``split`` also takes
``{fractions: [0.7, 0.15, 0.15]}`` (seeded by ``seed``) or ``{kind: by_value, column: Fz, test: [4000]}``;
``where: {wheel: FR}`` keeps only the rows whose column has (one of) the given value(s), and
``every: 10`` every tenth of those (a 100 Hz time series at 10 Hz). ``generate`` also takes a
vehicle manoeuvre spec (``kind: manoeuvres``) or the path of a spec file, which is inlined.
Paths in a config file (``data.path``, a spec file under ``data.generate``, ``tyre.tir``,
``vehicle``) are relative to the config file's folder (:mod:`ga_nas.config.paths`); the
generated reference of every key is ``docs/configuration.md``.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from pydantic import BeforeValidator, Discriminator, Field, Tag, model_validator

from ga_nas.config.base import StrictModel
from ga_nas.config.dataset import DatasetSpec
from ga_nas.config.ga import EncodingConfig, FitnessConfig, GaConfig
from ga_nas.config.splits import ByValueSplit, RandomSplit
from ga_nas.config.training import LMConfig, TrainingConfig
from ga_nas.config.vehicle import ManoeuvreDatasetSpec

_Name = Annotated[str, Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")]
_Column = Annotated[str, Field(min_length=1, max_length=100)]


class ColumnSplit(StrictModel):
    """Take the train/val/test labels from a column of the data (default ``split``)."""

    kind: Literal["column"] = "column"
    column: _Column = Field("split", description="the column holding the labels train, val, test")


def _split_shorthand(value: Any) -> Any:
    # The contract writes {column: split} and {fractions: [...]} without a kind.
    if isinstance(value, dict) and "kind" not in value:
        if "fractions" in value:  # seeded by the run's seed
            return {"kind": "random", **value}
        if "column" in value:
            return {"kind": "column", **value}
    if isinstance(value, str):
        return {"kind": "column", "column": value}
    return value


DataSplit = Annotated[
    Annotated[Union[ColumnSplit, RandomSplit, ByValueSplit], Field(discriminator="kind")],  # noqa: UP007
    BeforeValidator(_split_shorthand),
]

_Scalar = Union[str, int, float, bool]  # noqa: UP007


def _spec_not_a_path(value: Any) -> Any:
    # A spec file is read and inlined before validation (ga_nas.config.paths, by load_config
    # and validate); the model itself reads no files.
    if isinstance(value, (str, Path)):
        raise ValueError(
            f"a spec file ({value}) is read by ga_nas.config.load_config or ga_nas.config.validate, "
            "which inline it; RunConfig.model_validate takes the spec itself"
        )
    return value


def _spec_kind(value: Any) -> str:
    kind = value.get("kind") if isinstance(value, dict) else getattr(value, "kind", None)
    return "manoeuvres" if kind == "manoeuvres" else "tyre"


GenerateSpec = Annotated[
    Union[  # noqa: UP007
        Annotated[DatasetSpec, Tag("tyre")],
        Annotated[ManoeuvreDatasetSpec, Tag("manoeuvres")],
    ],
    Discriminator(_spec_kind),
    BeforeValidator(_spec_not_a_path),
]


class DataConfig(StrictModel):
    """Where the data comes from, and which columns the networks read and estimate."""

    path: Path | None = Field(None, description="a CSV or Parquet file (relative to the config file)")
    generate: GenerateSpec | None = Field(
        None, description="a dataset spec (tyre designs or vehicle manoeuvres), inline or a spec file, to generate the data from"
    )
    inputs: list[_Column] = Field(min_length=1, description="the candidate input signals")
    outputs: list[_Column] = Field(min_length=1, description="the estimated quantities")
    split: DataSplit = Field(default_factory=ColumnSplit)
    scaling: Literal["minmax", "standard"] = Field(
        "minmax",
        description="input and output scaling for training: min-max to [-1, 1] or standardisation",
    )
    where: dict[_Column, _Scalar | list[_Scalar]] = Field(
        default_factory=dict, description="keep only rows whose column equals (one of) the value(s)"
    )
    every: int = Field(1, ge=1, le=10000, description="keep every n-th of those rows (thin out time series)")

    @model_validator(mode="after")
    def _one_source(self) -> DataConfig:
        if (self.path is None) == (self.generate is None):
            raise ValueError("give exactly one of data.path or data.generate")
        for group in ("inputs", "outputs"):
            names = getattr(self, group)
            repeated = sorted({n for n in names if names.count(n) > 1})
            if repeated:
                raise ValueError(f"data.{group} lists {', '.join(repeated)} more than once")
        both = sorted(set(self.inputs) & set(self.outputs))
        if both:
            raise ValueError(f"{', '.join(both)} cannot be both an input and an output")
        return self


class RunnerConfig(StrictModel):
    """How members are evaluated: worker processes on this machine, or a Dask cluster."""

    backend: Literal["loky", "dask", "inline"] = Field(
        "loky", description="loky: worker processes here; dask: a Dask cluster; inline: this process (debugging)"
    )
    workers: int = Field(2, ge=1, le=1024, description="worker processes (loky; dask with scheduler: local)")
    scheduler: str = Field("local", min_length=1, description="dask only: a scheduler address, or local")
    eval_timeout_s: float | None = Field(
        600.0, gt=0,
        description="time limit of one evaluation [s]; null: none",
    )
    retries: int = Field(1, ge=0, le=10, description="further attempts of an evaluation that failed")
    dashboard: str | None = Field(
        None, min_length=1, description="dask, scheduler local: address of the Dask dashboard (e.g. 127.0.0.1:8787); null: none"
    )


class StorageConfig(StrictModel):
    """What the run directory keeps."""

    keep_checkpoints: int = Field(3, ge=1, le=1000, description="newest checkpoints kept")
    keep_best: int = Field(5, ge=1, le=1000, description="networks of the best members kept as weights")


class RunConfig(StrictModel):
    name: _Name = Field(description="run name: the run directory is runs/<name>-<time>")
    seed: int = Field(
        ge=0, lt=2**63,
        description="master seed: the GA, the random splits and every member's initial weights derive from "
        "it",
    )
    data: DataConfig
    encoding: EncodingConfig
    training: TrainingConfig = Field(default_factory=LMConfig)
    fitness: FitnessConfig = Field(
        default_factory=FitnessConfig, description="a member's fitness: validation accuracy and size penalties (Eq. 4.14)"
    )
    ga: GaConfig = Field(default_factory=GaConfig)
    runner: RunnerConfig = Field(default_factory=RunnerConfig)
    storage: StorageConfig = Field(default_factory=StorageConfig)

    @model_validator(mode="before")
    @classmethod
    def _training_kind_default(cls, data: Any) -> Any:
        if isinstance(data, dict) and isinstance(data.get("training"), dict) and "kind" not in data["training"]:
            data = {**data, "training": {"kind": "lm", **data["training"]}}
        return data

    @model_validator(mode="after")
    def _scaling_in_one_place(self) -> RunConfig:
        # The contract puts scaling under data; a trainer's own scaling setting must agree.
        if "scaling" in self.training.model_fields_set and self.training.scaling != self.data.scaling:
            raise ValueError(
                f"training.scaling ({self.training.scaling}) contradicts data.scaling ({self.data.scaling}); "
                "set it under data only"
            )
        return self

    @model_validator(mode="after")
    def _fidelity_fits_the_training(self) -> RunConfig:
        fidelity = self.fitness.fidelity
        if fidelity.kind == "successive_halving":
            if fidelity.min_epochs > self.training.epochs:
                raise ValueError(
                    f"fitness.fidelity.min_epochs = {fidelity.min_epochs} is above training.epochs = "
                    f"{self.training.epochs}: a rung cannot train longer than the full training; allowed: "
                    f"1..{self.training.epochs}"
                )
            if self.ga.selection.kind == "roulette":
                raise ValueError(
                    "fitness.fidelity: successive_halving compares members at equal fidelity first, which "
                    "a fitness-proportionate ga.selection (roulette) cannot; allowed with it: tournament, "
                    "rank, nsga2"
                )
        return self

    @classmethod
    def resolve_file_paths(
        cls,
        data: dict[str, Any],
        base: Path,
        cli_keys: Iterable[str] = (),
        source: str = "the config file",
        *,
        specs_only: bool = False,
    ) -> dict[str, Any]:
        """The raw config with its file references absolute relative to ``base`` (see
        :mod:`ga_nas.config.paths`); with ``specs_only`` only a spec file under
        ``data.generate`` read and inlined (a config built in Python)."""
        from ga_nas.config.paths import inline_spec_files, resolve_config_paths

        if specs_only:
            return inline_spec_files(data, base)
        return resolve_config_paths(data, base, cli_keys=cli_keys, source=source)

    def trainer_config(self) -> Any:
        """The training section with the data's scaling applied."""
        return self.training.model_copy(update={"scaling": self.data.scaling})


def resolve_run_paths(config: RunConfig, base: Path) -> RunConfig:
    """``config`` with its file references absolute, as a run starts: a relative ``data.path``
    against the working folder (where it would be read from), a relative ``tyre.tir`` or
    ``vehicle`` of a generated dataset against ``base`` (the config file's folder; the working
    folder for a config built in Python). ``config`` itself if nothing changes. Nothing is read."""
    from ga_nas.config.paths import absolute_ref

    data = config.data
    update: dict[str, Any] = {}
    if data.path is not None and not data.path.is_absolute():
        update["path"] = (Path.cwd() / data.path).resolve()
    spec = data.generate
    if spec is not None:
        tyre = getattr(spec, "tyre", None)
        tir = getattr(tyre, "tir", None)
        if isinstance(tir, str) and absolute_ref(tir, base) != tir:
            spec = spec.model_copy(update={"tyre": tyre.model_copy(update={"tir": absolute_ref(tir, base)})})
        vehicle = getattr(spec, "vehicle", None)
        if isinstance(vehicle, str) and absolute_ref(vehicle, base) != vehicle:
            spec = spec.model_copy(update={"vehicle": absolute_ref(vehicle, base)})
        if spec is not data.generate:
            update["generate"] = spec
    if not update:
        return config
    return config.model_copy(update={"data": data.model_copy(update=update)})


#: Keys that ``ga-nas resume`` may change; any other change to a run's config is refused.
RESUMABLE_CHANGES: tuple[str, ...] = (
    "ga.generations",
    "runner.workers",
    "runner.backend",
    "runner.scheduler",
    "runner.dashboard",
)

#: Keys added after run directories had been written, with the value that reproduces how those
#: runs were made. A run's identity (its config hash, and what a resume compares) leaves such a key
#: out while it holds this value, so the runs written before the key existed keep resuming.
LATER_KEYS: dict[str, Any] = {
    "encoding.activation_codes": "spread",
    "ga.stop.max_epochs": None,
    "fitness.fidelity": {"kind": "full"},
}
