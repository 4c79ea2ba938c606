"""Warnings (never refusals) for settings that cannot pay off, with the numbers.

- more worker processes than CPU cores (loky, or dask on a local cluster): the extra workers
  only share the cores, each evaluation gets slower;
- a population larger than a search space of more than one network: most members are repeats
  (the cache evaluates each network once);
- a network whose Levenberg-Marquardt workspace (``J^T J`` and the Jacobian chunk,
  :func:`ga_nas.training.kernels.workspace_bytes`) would not fit in memory, estimated for the
  largest network the encoding allows before anything is trained.
"""

from __future__ import annotations

import os
from typing import Any

from ga_nas.config.run import RunConfig
from ga_nas.encoding import Architecture, GenomeLayout

#: Share of the physical memory that the workers' LM workspaces may take before a warning.
MEMORY_SHARE = 0.5


def physical_memory_bytes() -> int | None:
    """The machine's physical memory [B], or ``None`` where it cannot be read."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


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


def _gib(n: float) -> str:
    return f"{n / 2**30:.1f} GiB" if n >= 2**30 else f"{n / 2**20:.0f} MiB"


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
    if config.training.kind == "lm":
        memory = physical_memory_bytes() if memory is None else memory
        arch = largest_architecture(layout)
        need = lm_workspace_bytes(arch, train_rows, config.training)
        workers = runner.workers if local else 1
        if memory is not None and need * workers > MEMORY_SHARE * memory:
            out.append(
                f"the largest network of the encoding ({arch.describe()}, {arch.n_params:,} parameters) needs about "
                f"{_gib(need)} for Levenberg-Marquardt (J^T J of {arch.n_params:,}^2 entries and the Jacobian), "
                f"x {workers} worker(s) = {_gib(need * workers)} of {_gib(memory)} of memory: "
                "lower encoding.hidden1.max / hidden2.max or use training.kind: adam"
            )
    return out
