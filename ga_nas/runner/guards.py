"""Refusals of requests the machine cannot hold, and warnings for settings that cannot pay off,
with the numbers.

Refused (:func:`check_sizes`, a :class:`ConfigError` before anything is allocated or written):

- a population whose members, kept for every generation (the GA, ``generations.json``, the
  checkpoints), would take more than the machine's physical memory (:func:`population_bytes`);
- an encoding whose largest network needs more memory for one training than the machine has
  (:func:`ga_nas.training.memory.training_bytes`; local workers only: an external Dask
  cluster's machines are not this one).

Warned about (:func:`cost_warnings`):

- more worker processes than CPU cores (loky, or dask on a local cluster): the extra workers
  only share the cores, each evaluation gets slower;
- a population larger than a search space of more than one network: most members are repeats
  (the cache evaluates each network once);
- a population that would take more than :data:`MEMORY_SHARE` of the memory;
- a network whose Levenberg-Marquardt workspace (``J^T J`` and the Jacobian chunk,
  :func:`ga_nas.training.kernels.workspace_bytes`) would not fit in memory with every worker
  training one, estimated for the largest network the encoding allows before anything is trained.
"""

from __future__ import annotations

import os
from typing import Any

from ga_nas.config.run import RunConfig
from ga_nas.encoding import Architecture, GenomeLayout
from ga_nas.errors import ConfigError
from ga_nas.training.memory import check_training_fits, gib, physical_memory_bytes

#: Share of the physical memory that the workers' LM workspaces may take before a warning.
MEMORY_SHARE = 0.5

#: Memory per member of a population [B], measured (rounded down, so the estimate is a lower
#: bound): the GA's member (genome, architecture, key), and per generation the member's entry in
#: the kept populations (a dict in memory, its JSON in generations.json and the checkpoint).
GA_MEMBER_BYTES = 600
KEPT_MEMBER_BYTES = 1000


def population_bytes(config: RunConfig) -> int:
    """At least the memory [B] the main process needs for the run's populations."""
    ga = config.ga
    return ga.population * (GA_MEMBER_BYTES + ga.generations * KEPT_MEMBER_BYTES)


def largest_of_encoding(config: RunConfig) -> Architecture:
    """The network with every candidate input and the most hidden nodes the ``encoding`` allows,
    found from the configuration alone (the genome layout of a huge range is itself large)."""
    hidden: list[int] = []
    for layer in (config.encoding.hidden1, config.encoding.hidden2):
        if layer.max == 0:
            break
        hidden.append(layer.max)
    data = config.data
    return Architecture(tuple(data.inputs), tuple(data.outputs), tuple(hidden), tuple("tanh" for _ in hidden), "linear")


def check_sizes(config: RunConfig, train_rows: int | None = None, *, memory: int | None = None) -> None:
    """:class:`ConfigError` if the run asks for more memory than the machine has (module
    docstring); made from the configuration alone, before the genome layout or the data exist
    (``train_rows`` ``None``: the networks' estimate then leaves out the data, which a second
    call after the data is read adds); ``memory`` [B] defaults to this machine's."""
    memory = physical_memory_bytes() if memory is None else memory
    if memory is None:
        return
    ga = config.ga
    need = population_bytes(config)
    if need > memory:
        raise ConfigError(
            f"ga.population = {ga.population:,} with ga.generations = {ga.generations:,}: the run would hold at least "
            f"{gib(need)} in memory ({GA_MEMBER_BYTES} B per member and {KEPT_MEMBER_BYTES} B per member and "
            f"generation, kept for the checkpoints), more than this machine's {gib(memory)}; lower ga.population "
            "or ga.generations; nothing was started"
        )
    if not _local(config):
        return
    enc = config.encoding
    what = f"encoding.hidden1.max = {enc.hidden1.max:,}, encoding.hidden2.max = {enc.hidden2.max:,}"
    fix = "lower encoding.hidden1.max / hidden2.max" + (" or use training.kind: adam" if config.training.kind == "lm" else "")
    check_training_fits(largest_of_encoding(config), train_rows or 1, config.training, what=what, fix=fix, memory=memory)


def _local(config: RunConfig) -> bool:
    runner = config.runner
    return runner.backend in ("loky", "inline") or (runner.backend == "dask" and runner.scheduler == "local")


def cpu_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def largest_architecture(layout: GenomeLayout) -> Architecture:
    """The network with every candidate input and the most hidden nodes the layout allows."""
    hidden = tuple(h for h in layout.hidden_max if h > 0)
    acts = tuple("tanh" for _ in hidden)
    return Architecture(tuple(layout.inputs), tuple(layout.outputs), hidden, acts, "linear")


def lm_workspace_bytes(architecture: Architecture, train_rows: int, config: Any) -> int:
    """About the memory one LM training of ``architecture`` needs [B] (one restart at a time)."""
    import torch

    from ga_nas.models.layout import ParameterLayout
    from ga_nas.training.kernels import workspace_bytes
    from ga_nas.training.problem import default_chunk_rows

    dtype = torch.float32 if config.dtype == "float32" else torch.float64
    layout = ParameterLayout.of(architecture)
    chunk = config.chunk_rows or default_chunk_rows(layout, dtype)
    return workspace_bytes(layout, min(train_rows, chunk), torch.finfo(dtype).bits // 8)


def cost_warnings(
    config: RunConfig,
    layout: GenomeLayout,
    train_rows: int,
    *,
    cores: int | None = None,
    memory: int | None = None,
) -> list[str]:
    """The warnings for ``config`` (empty if none); ``cores`` and ``memory`` [B] default to this machine's."""
    out: list[str] = []
    runner = config.runner
    cores = cpu_cores() if cores is None else cores
    local = runner.backend == "loky" or (runner.backend == "dask" and runner.scheduler == "local")
    memory = physical_memory_bytes() if memory is None else memory
    if local and runner.workers > cores:
        out.append(
            f"runner.workers = {runner.workers} but this machine has {cores} CPU core(s): the extra workers only "
            f"share the cores (use {cores} workers)"
        )
    n_designs = layout.n_architectures
    # one network (a fixed architecture: a study's baseline) is one training whatever the population
    if config.ga.population > n_designs > 1:
        out.append(
            f"ga.population = {config.ga.population:,} but the search space holds only {n_designs:,} distinct "
            f"networks (genome of {layout.length} bits, {2 ** layout.length:,} bit strings): most members are repeats"
        )
    kept = population_bytes(config)
    if memory is not None and kept > MEMORY_SHARE * memory:
        out.append(
            f"ga.population = {config.ga.population:,} with ga.generations = {config.ga.generations:,} holds about "
            f"{gib(kept)} of this machine's {gib(memory)} of memory in the main process (the populations kept "
            "for the checkpoints)"
        )
    if config.training.kind == "lm":
        arch = largest_architecture(layout)
        need = lm_workspace_bytes(arch, train_rows, config.training)
        workers = runner.workers if local else 1
        if memory is not None and need * workers > MEMORY_SHARE * memory:
            out.append(
                f"the largest network of the encoding ({arch.describe()}, {arch.n_params:,} parameters) needs about "
                f"{gib(need)} for Levenberg-Marquardt (J^T J of {arch.n_params:,}^2 entries and the Jacobian), "
                f"x {workers} worker(s) = {gib(need * workers)} of {gib(memory)} of memory: "
                "lower encoding.hidden1.max / hidden2.max or use training.kind: adam"
            )
    return out
