"""``export_c``: a friction estimator's model folder -> ``<name>.h`` + ``<name>.c``, optionally
compiled and checked against the Python estimator on a data file.

The model folder is read in one place, :func:`load_model`. The plan of the estimator
(:func:`~ga_nas.export.c.plan.describe_estimator`) is turned into C
(:func:`~ga_nas.export.c.emit.generate`); with ``check`` the files are compiled with the
machine's ``cc`` and compared with ``stream()`` (:mod:`ga_nas.export.c.check`) before anything
is written. The two files are written together (temporary files, then renamed); existing ones
are replaced only with ``force``.
"""

from __future__ import annotations

import hashlib
import keyword
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ga_nas.atomic import refuse_existing
from ga_nas.errors import ConfigError, option
from ga_nas.estimator.settings import FilterSettings, ReliabilitySettings
from ga_nas.export.c.check import CheckReport, check_generated
from ga_nas.export.c.emit import GeneratedC, generate
from ga_nas.export.c.plan import EstimatorPlan, describe_estimator
from ga_nas.export.c.precision import precision_of

DEFAULT_NAME = "friction_estimator"
_NAME = re.compile(r"[a-z][a-z0-9_]{0,30}")
#: C keywords and names a prefix must not shadow (the generated identifiers start with it)
_RESERVED = frozenset(
    "auto break case char const continue default do double else enum extern float for goto if inline int long "
    "register restrict return short signed sizeof static struct switch typedef union unsigned void volatile while "
    "main errno assert".split()
)


@dataclass(frozen=True)
class COptions:
    """What the C export makes: ``precision`` (double, float, q15, q31), ``name`` (the files'
    name and the prefix of every identifier), the ``filter`` baked in (``None``: no filter)
    and the ``reliability`` settings (``None``: the estimator's defaults)."""

    precision: str = "double"
    name: str = DEFAULT_NAME
    filter: FilterSettings | None = field(default_factory=FilterSettings)
    reliability: ReliabilitySettings | None = None

    def __post_init__(self) -> None:
        precision_of(self.precision)  # a ConfigError naming the allowed ones
        if not _NAME.fullmatch(self.name) or self.name in _RESERVED or keyword.iskeyword(self.name):
            raise ConfigError(
                f"{option('c_name')} {self.name!r}: must be a C identifier of lower-case letters, digits and "
                "underscores, starting with a letter, at most 31 characters, not a C keyword"
            )

    @property
    def file_names(self) -> tuple[str, str]:
        return f"{self.name}.h", f"{self.name}.c"


@dataclass(frozen=True)
class LoadedModel:
    """A model folder as the C export reads it: the estimator and the SHA-256 of its files."""

    estimator: Any
    digests: dict[str, str]


@dataclass(frozen=True)
class CExport:
    """The generated files (not yet written), their plan and the check, if asked for."""

    generated: GeneratedC
    plan: EstimatorPlan
    estimator: Any
    check: CheckReport | None = None


@dataclass(frozen=True)
class CExportResult:
    """What :func:`export_c` wrote."""

    folder: Path
    files: tuple[Path, ...]
    export: CExport


def load_model(model_dir: str | os.PathLike[str], *, reliability: ReliabilitySettings | None = None) -> LoadedModel:
    """The one place the C export reads a model folder (``model.json`` + weights).

    :meth:`~ga_nas.estimator.FrictionEstimator.load`, which reads the folder through the one
    integrity-checked loader (:func:`ga_nas.models.load_network_with_metadata`: the SHA-256s of
    ``model.json`` and of every file it names); the header records the SHA-256 of ``model.json``
    and the weights as read here.
    """
    from ga_nas.estimator.network import FrictionEstimator
    from ga_nas.models import MODEL_JSON, MODEL_WEIGHTS

    folder = Path(model_dir)
    estimator = FrictionEstimator.load(folder, reliability=reliability)
    weights = str(estimator.metadata.get("weights_file", MODEL_WEIGHTS))
    digests = {name: hashlib.sha256((folder / name).read_bytes()).hexdigest() for name in (MODEL_JSON, weights)}
    return LoadedModel(estimator, digests)


def build_c(
    model_dir: str | os.PathLike[str], options: COptions, *, version: str | None = None,
    check: str | os.PathLike[str] | None = None,
) -> CExport:
    """The C files of the model folder ``model_dir`` (nothing written), checked against the Python
    estimator on the data file ``check`` when given."""
    if version is None:
        from ga_nas import __version__ as version
    loaded = load_model(model_dir, reliability=options.reliability)
    plan = describe_estimator(loaded.estimator, options.filter, digests=loaded.digests)
    generated = generate(plan, precision_of(options.precision), options.name, version=str(version))
    report = None
    if check is not None:
        report = check_generated(generated, plan, loaded.estimator, check, filter=options.filter)
    return CExport(generated, plan, loaded.estimator, report)


def export_c(
    model_dir: str | os.PathLike[str],
    out_dir: str | os.PathLike[str],
    options: COptions | None = None,
    *,
    check: str | os.PathLike[str] | None = None,
    force: bool = False,
) -> CExportResult:
    """Write ``<name>.h`` and ``<name>.c`` of the estimator in ``model_dir`` into ``out_dir``.

    Raises:
        ModelFileError: the model folder is missing, damaged, or its files do not match the
            SHA-256 its ``model.json`` records.
        ConfigError: a bad option, fixed point for a network whose inputs have no finite range in
            its scaling, no C compiler (with ``check``).
        DataError: the check's data lacks a signal or holds a bad value.
        OutputExistsError: ``out_dir`` holds one of the files and ``force`` is not set.
    """
    from ga_nas.report.files import check_folder, write_files

    options = options or COptions()
    folder = Path(out_dir)
    check_folder(folder)
    refuse_existing([folder / name for name in options.file_names], force=force, folder=folder)
    export = build_c(model_dir, options, check=check)
    refuse_existing([folder / name for name in options.file_names], force=force, folder=folder)  # again: the check took a while
    written = write_files(folder, export.generated.files)
    return CExportResult(folder, tuple(written), export)


__all__ = [
    "DEFAULT_NAME",
    "CExport",
    "CExportResult",
    "COptions",
    "LoadedModel",
    "build_c",
    "export_c",
    "load_model",
]
