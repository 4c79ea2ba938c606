"""Checks before generation 0: an external Dask scheduler answers, the device exists, the run
folder is writable, a small training works.

A run that cannot work should fail in seconds with the reason, before it has started workers or
written anything, not after training a whole GA whose every member failed (a CUDA device that
is not there, a read-only folder, a trainer that cannot run on the data, a scheduler that is
down or refuses this process's credentials).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ga_nas.errors import ConfigError, GaNasError

#: How long the check waits for an external Dask scheduler to answer [s].
SCHEDULER_PROBE_S = 5.0


def check_scheduler(runner: Any, probe: Callable[[str, float], None]) -> None:
    """``runner.scheduler``, an external Dask scheduler, accepts a connection from this process
    with its TLS credentials within :data:`SCHEDULER_PROBE_S`. Made before the data is loaded.

    ``probe(address, timeout_s)`` connects or raises (:func:`ga_nas.runner.dask_pool.probe_scheduler`;
    passed in, since only the pool modules import Dask).
    """
    if runner.backend != "dask" or runner.scheduler == "local":
        return
    probe(runner.scheduler, SCHEDULER_PROBE_S)


def check_device(device: str) -> None:
    """``training.device`` names a device this machine has."""
    if not device.startswith("cuda"):
        return
    import torch

    if not torch.cuda.is_available():
        raise ConfigError(
            f"training.device: {device!r}, but this machine has no usable CUDA device "
            f"(torch {torch.__version__}: torch.cuda.is_available() is False); use training.device=cpu"
        )
    index = int(device.split(":", 1)[1]) if ":" in device else 0
    if index >= torch.cuda.device_count():
        raise ConfigError(
            f"training.device: {device!r}, but this machine has {torch.cuda.device_count()} CUDA device(s) "
            f"(cuda:0 to cuda:{torch.cuda.device_count() - 1})"
        )


def check_writable(folder: Path) -> None:
    """``folder`` (or, if it does not exist yet, its nearest existing parent) accepts a new file."""
    probe = Path(folder)
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir():
        raise ConfigError(f"{folder}: {probe} is a file, not a folder; choose another run directory")
    try:
        fd, name = tempfile.mkstemp(prefix=".ga-nas-preflight.", dir=probe)
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, str(probe)) from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(name)


def check_training(config: Any, data: Any) -> None:
    """Train the smallest network (no hidden layer) for two epochs in this process."""
    from ga_nas.encoding import Architecture
    from ga_nas.training import make_trainer

    settings = config.trainer_config()
    settings = settings.model_copy(update={"epochs": min(settings.epochs, 2), "restarts": 1})
    arch = Architecture(inputs=tuple(config.data.inputs), outputs=tuple(config.data.outputs))
    try:
        make_trainer(settings).train(arch, data.training.select_inputs(arch.inputs), seed=0)
    except GaNasError:
        raise
    except Exception as exc:
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        raise ConfigError(
            f"preflight: a trial training ({arch.key}, 2 epochs) failed with {type(exc).__name__}"
            + (f": {text}" if text else "") + "; nothing was started"
        ) from None


def preflight(config: Any, data: Any, run_dir: Path) -> None:
    """All the checks, cheapest first; raises the first problem found."""
    check_device(config.training.device)
    check_writable(run_dir)
    check_training(config, data)
