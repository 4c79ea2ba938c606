"""``ga-nas config init``: a commented starter run configuration for a data file of one's own.

The written file names the data by a path relative to the config file (so it runs from any
folder), picks the split the data allows (its ``split`` column, else a seeded random split
70/15/15), and sets a small search with a penalty on inputs (``fitness.INI``) so that useless
columns are left out. It is validated as a run configuration before anything is written.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import yaml

from ga_nas.atomic import atomic_write_text, refuse_existing
from ga_nas.errors import ConfigError, option

_TEMPLATE = """\
# A starter run configuration for {data_name}, written by `ga-nas config init`.
# Every key is described in docs/configuration.md (or: ga-nas config schema).
# Paths are relative to this file's folder.
#
#   ga-nas run {config_name}
{usage}name: {name}
seed: 1                      # the whole run (GA, splits, initial weights) follows from it
data:
  path: {data_path}
{inputs_line}# candidate inputs: the GA chooses which to use
  outputs: {outputs}
{split_line}# {split_note}
  scaling: minmax            # inputs and outputs scaled to [-1, 1] for training
encoding:
  select_inputs: true        # one genome bit per candidate input
  hidden1: {{max: 16}}         # at most 16 nodes in the first hidden layer (0: no hidden layer)
  hidden2: {{max: 8}}          # at most 8 in the second (0: one hidden layer)
  activations: {{hidden: [logistic, tanh], output: [linear]}}
training: {{kind: lm, epochs: 200, restarts: 2}}   # Levenberg-Marquardt; best of 2 initialisations on val
# Eq. 4.14: fitness = accuracy on val x (1 + INI (1 - inputs used / inputs) + HNI1 (...) + HNI2 (...)).
# INI > 0 rewards leaving inputs out, so a column that does not help is dropped
# (the thesis's first run used INI = 0 with six physical signals).
fitness: {{accuracy: inverse_nrmse, INI: 0.05, HNI1: 0.05, HNI2: 0.1}}
ga:
  population: 20
  generations: 20
  selection: {{kind: tournament, size: 3}}
  elitism: 1
  crossover: {{kind: one_point, prob: 0.8}}
  mutation: {{bit_prob: 0.05}}
  immigrants: 0.1
runner: {{backend: loky, workers: {workers}}}     # worker processes; at most the CPU cores
"""


@dataclass(frozen=True)
class StarterConfig:
    """What :func:`write_starter_config` wrote."""

    path: Path
    text: str
    rows: int
    split: str


def _flow(names: Sequence[str]) -> str:
    return yaml.safe_dump(list(names), default_flow_style=True, width=10_000).strip()


def _name_from(stem: str) -> str:
    name = re.sub(r"[^A-Za-z0-9_.-]+", "-", stem).strip("-_.")[:64]
    return name if name and name[0].isalnum() else f"run-{name}".strip("-")[:64] or "run"


def starter_text(
    data: str | os.PathLike[str],
    inputs: Sequence[str],
    outputs: Sequence[str],
    out: str | os.PathLike[str],
    *,
    name: str | None = None,
    usage: Sequence[str] = (),
) -> tuple[str, int, str]:
    """The text of the starter config for ``data`` to be written at ``out``, the data's row
    count and the split it uses. Reads and checks the data (columns present, numeric, finite).

    The header shows how to run the config (``ga-nas run``), then each line of ``usage`` (the
    command line passes the commands that come after the run: export, predict, evaluate)."""
    from ga_nas.columns import base_columns
    from ga_nas.datasets.io import read_dataset

    if not inputs:
        raise ConfigError(f"{option('inputs')}: give at least one input column")
    if not outputs:
        raise ConfigError(f"{option('outputs')}: give at least one output column")
    data = Path(data)
    dataset = read_dataset(data, columns=base_columns([*inputs, *outputs]))
    frame = dataset.frame
    if "split" in frame.columns:
        split, note = "{column: split}", "train/val/test labels from the data's split column"
        kind = "column"
    else:
        split = "{fractions: [0.7, 0.15, 0.15]}"
        note = "no split column: a random split (train, val, test), seeded by seed"
        kind = "fractions"
    out = Path(out)
    rel = os.path.relpath(data.resolve(), out.resolve().parent)
    text = _TEMPLATE.format(
        data_name=data.name,
        config_name=out.name,
        usage="".join(f"#   {line}\n" for line in usage),
        name=name or _name_from(data.stem),
        data_path=yaml.safe_dump(Path(rel).as_posix(), default_style=None).splitlines()[0],
        inputs_line=f"  inputs: {_flow(inputs)}".ljust(29) + " ",
        outputs=_flow(outputs),
        split_line=f"  split: {split}".ljust(29) + " ",
        split_note=note,
        workers=max(1, min(2, os.cpu_count() or 1)),
    )
    return text, len(frame), kind


def write_starter_config(
    data: str | os.PathLike[str],
    inputs: Sequence[str],
    outputs: Sequence[str],
    out: str | os.PathLike[str],
    *,
    name: str | None = None,
    force: bool = False,
    usage: Sequence[str] = (),
) -> StarterConfig:
    """Write the starter config (validated as a run configuration first; atomically); ``usage``:
    as :func:`starter_text`."""
    from ga_nas.config import validate
    from ga_nas.config.run import RunConfig

    out = Path(out)
    if out.suffix.lower() not in (".yaml", ".yml"):
        raise ConfigError(f"{option('out')} {out}: a configuration is written as a .yaml file")
    refuse_existing([out], force=force)
    if not out.resolve().parent.is_dir():
        raise ConfigError(f"{option('out')} {out}: the folder {out.parent} does not exist")
    text, rows, split = starter_text(data, inputs, outputs, out, name=name, usage=usage)
    raw = RunConfig.resolve_file_paths(yaml.safe_load(text), out.resolve().parent, [], str(out))
    validate(RunConfig, raw, str(out))
    atomic_write_text(out, text)
    return StarterConfig(out, text, rows, split)
