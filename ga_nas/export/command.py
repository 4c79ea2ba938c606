"""``run_export``: what ``ga-nas export`` does, for a run directory or an exported model folder.

- A run directory: :func:`~ga_nas.export.export_member` (``model.json`` + weights, history,
  plots, TorchScript/ONNX as asked) and, with the format ``c``, the C files made from the staged
  model folder and written with the others.
- A model folder (``model.json`` + weights, no run): the format ``c`` only,
  :func:`~ga_nas.export.c.export_c`.

The C options (``precision``, ``c_name``, ``filter``, ``check``) apply to the format ``c``
only; naming one without it is refused.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ga_nas.errors import ConfigError, option
from ga_nas.estimator.settings import FilterSettings
from ga_nas.export.c.api import DEFAULT_NAME, CExport, CExportResult, COptions, build_c, export_c
from ga_nas.export.exporter import FORMATS, ExportResult, export_member

C_FORMAT = "c"
ALL_FORMATS: tuple[str, ...] = (*FORMATS, C_FORMAT)
#: ``filter`` left at its default: the estimator's default filter (:class:`FilterSettings`).
DEFAULT_FILTER: Any = object()


@dataclass(frozen=True)
class ExportOutcome:
    """What :func:`run_export` wrote: the member's export (from a run) and the C files."""

    member: ExportResult | None
    c: CExportResult | None

    @property
    def c_export(self) -> CExport | None:
        return self.c.export if self.c is not None else None


class _CFiles:
    """The C files of a staged model folder, for :func:`export_member`'s ``extra``."""

    def __init__(self, options: COptions, check: str | os.PathLike[str] | None) -> None:
        self.options, self.check = options, check
        self.names = options.file_names
        self.export: CExport | None = None

    def __call__(self, stage: Path) -> Mapping[str, bytes]:
        self.export = build_c(stage, self.options, check=self.check)
        return self.export.generated.files


def split_formats(formats: str | Iterable[str] | None) -> tuple[tuple[str, ...], bool]:
    """``(formats of the network export, whether C is asked for)``; unknown ones refused."""
    if formats is None:
        items: list[str] = []
    elif isinstance(formats, str):
        items = formats.split(",")
    else:
        items = [part for f in formats for part in str(f).split(",")]
    names = [f.strip().lower() for f in items if f.strip()]
    unknown = [f for f in names if f not in ALL_FORMATS]
    if unknown:
        raise ConfigError(f"{option('formats')}: unknown format(s) {', '.join(unknown)}; allowed: {', '.join(ALL_FORMATS)}")
    return tuple(f for f in names if f != C_FORMAT), C_FORMAT in names


def is_model_folder(path: str | os.PathLike[str]) -> bool:
    """A folder with ``model.json`` and no ``run.json``: an exported (or saved) network."""
    from ga_nas.models import MODEL_JSON

    folder = Path(path)
    return (folder / MODEL_JSON).is_file() and not (folder / "run.json").exists()


def run_export(
    source: str | os.PathLike[str],
    out_dir: str | os.PathLike[str],
    *,
    member: str | int = "best",
    formats: str | Iterable[str] | None = ("safetensors",),
    retrain: bool = False,
    force: bool = False,
    precision: str | None = None,
    c_name: str | None = None,
    filter: Any = DEFAULT_FILTER,
    check: str | os.PathLike[str] | None = None,
) -> ExportOutcome:
    """Export from ``source`` (a run directory or a model folder) into ``out_dir`` (see the
    module docstring). ``filter``: the filter baked into the C (``None``: none; default
    :class:`FilterSettings`); ``check``: a data file to compile and check the C on."""
    network_formats, want_c = split_formats(formats)
    given = [name for name, value in (("precision", precision), ("c_name", c_name), ("check", check))
             if value is not None] + (["filter"] if filter is not DEFAULT_FILTER else [])
    if given and not want_c:
        raise ConfigError(f"{', '.join(option(g) for g in given)}: for the C export only; add c to {option('formats')}")
    options = None
    if want_c:
        options = COptions(
            precision=precision or "double", name=c_name or DEFAULT_NAME,
            filter=FilterSettings() if filter is DEFAULT_FILTER else filter,
        )
    if Path(source).is_file():
        raise ConfigError(f"{source}: a file, not a run directory or a model folder (a look-up table is not a "
                          "network: only networks are exported)")
    from ga_nas.estimator.chain import is_chain

    if is_chain(source):
        raise ConfigError(f"{source}: a chain of two networks (chain.json), already exported: its ONNX graph is "
                          f"model.onnx in the folder; the C export of a chain is not available (export "
                          f"{option('formats')} c of each part, first/ and second/)")
    if is_model_folder(source):
        extra = [f for f in network_formats if f != "safetensors"]
        if extra or options is None:
            raise ConfigError(
                f"{source}: a model folder (no run) exports to {option('formats')} c only"
                + (f", not {', '.join(extra)} (export those from the run)" if extra else "")
            )
        return ExportOutcome(None, export_c(source, out_dir, options, check=check, force=force))
    hook = _CFiles(options, check) if options is not None else None
    result = export_member(source, out_dir, member=member, formats=network_formats, retrain=retrain, force=force,
                           extra=hook)
    c_result = None
    if hook is not None and hook.export is not None:
        names = set(hook.names)
        c_result = CExportResult(result.folder, tuple(p for p in result.files if p.name in names), hook.export)
    return ExportOutcome(result, c_result)


__all__ = ["ALL_FORMATS", "C_FORMAT", "DEFAULT_FILTER", "ExportOutcome", "is_model_folder", "run_export",
           "split_formats"]
