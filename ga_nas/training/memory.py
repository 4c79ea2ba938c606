"""The memory one training needs and the memory the machine has: a training that cannot fit is
refused before it allocates anything (``ga-nas train``, and for the largest network of a run's
encoding, ``ga-nas run``).

The estimates are lower bounds of what the trainers allocate for one restart (restarts trained
together in a batch, ``restart_batch``, multiply them): a request above the machine's physical
memory cannot succeed, while one below it may still be slow (a run warns about those,
:mod:`ga_nas.runner.guards`).
"""

from __future__ import annotations

import os
from typing import Any

from ga_nas.encoding import Architecture
from ga_nas.errors import ConfigError


def physical_memory_bytes() -> int | None:
    """The machine's physical memory [B] (``os.sysconf``, else ``/proc/meminfo``), or ``None``."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        pass
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemTotal:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def gib(n: float) -> str:
    """``n`` bytes for a message: ``"1.5 GiB"``, ``"300 MiB"``, ``"4.2e+09 GiB"``."""
    if n >= 2**30 * 1e6:
        return f"{n / 2**30:.2g} GiB"
    return f"{n / 2**30:,.1f} GiB" if n >= 2**30 else f"{n / 2**20:.0f} MiB"


def training_bytes(architecture: Architecture, train_rows: int, config: Any) -> int:
    """At least the memory [B] one training of ``architecture`` on ``train_rows`` rows needs with
    the trainer settings ``config`` (an ``LMConfig``/``AdamConfig`` or its mapping).

    Levenberg-Marquardt: ``J^T J`` and its companions (``3 p^2``) and the Jacobian of one chunk
    (:func:`ga_nas.training.kernels.workspace_bytes`). Adam: the weights, their gradient and two
    moments (``4 p``), and the activations of one batch forward and backward. Any other trainer:
    the weights and one forward pass.
    """
    import torch

    from ga_nas.models.layout import ParameterLayout
    from ga_nas.training.kernels import workspace_bytes
    from ga_nas.training.problem import default_chunk_rows

    settings = dict(config) if isinstance(config, dict) else config.model_dump()
    dtype = torch.float32 if settings.get("dtype") == "float32" else torch.float64
    itemsize = torch.finfo(dtype).bits // 8
    layout = ParameterLayout.of(architecture)
    rows = max(1, int(train_rows))
    batch = settings.get("restart_batch") or 1
    width = sum(s.n_out for s in layout.layers)
    kind = settings.get("kind")
    if kind == "lm":
        chunk = settings.get("chunk_rows") or default_chunk_rows(layout, dtype)
        need = workspace_bytes(layout, min(rows, chunk), itemsize)
    elif kind == "adam":
        step_rows = min(rows, settings.get("batch_size") or rows)
        need = itemsize * (4 * layout.n_params + 2 * step_rows * width)
    else:
        need = itemsize * (layout.n_params + rows * width)
    return need * min(batch, int(settings.get("restarts") or 1))


def check_training_fits(
    architecture: Architecture, train_rows: int, config: Any, *, what: str, fix: str, memory: int | None = None,
) -> int:
    """Raise :class:`ConfigError` if one training of ``architecture`` needs more than the
    machine's memory (``memory`` [B], default this machine's); returns the estimate [B].

    ``what`` names the request in the message (a key or option and its value), ``fix`` what to do.
    """
    need = training_bytes(architecture, train_rows, config)
    memory = physical_memory_bytes() if memory is None else memory
    if memory is not None and need > memory:
        kind = dict(config).get("kind") if isinstance(config, dict) else getattr(config, "kind", None)
        trainer = {"lm": "Levenberg-Marquardt", "adam": "Adam"}.get(str(kind), str(kind))
        raise ConfigError(
            f"{what}: the network {architecture.describe()} ({architecture.n_params:,} parameters) needs at least "
            f"{gib(need)} for one {trainer} training, more than this machine's {gib(memory)} of memory; {fix}; "
            "nothing was started"
        )
    return need


__all__ = ["check_training_fits", "gib", "physical_memory_bytes", "training_bytes"]
