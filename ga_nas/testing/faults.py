"""Tasks that misbehave on purpose: raise, kill their worker process, or hang."""

from __future__ import annotations

import os
import time
from typing import Any


def misbehave(mode: str) -> None:
    """Do what ``mode`` says: ``"raise"``, ``"exit"`` (``os._exit(3)``), ``"hang"``, or nothing."""
    if mode == "raise":
        raise RuntimeError("injected failure")
    if mode == "exit":
        os._exit(3)
    if mode == "hang":
        time.sleep(3600)


def slow_marked_task(payload: tuple[str, str, float], context: Any) -> str:
    """A pool task ``(name, folder, seconds)``: write this process's pid to ``folder/<name>.pid``
    (a test kills that process while the task runs), take ``seconds``, return ``name * context``."""
    name, folder, seconds = payload
    _write_pid(os.path.join(folder, f"{name}.pid"))
    time.sleep(seconds)
    return name * context


def _write_pid(path: str) -> bool:
    """Create ``path`` holding this process's pid, unless it exists (atomic: the first one wins);
    whether this call created it."""
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    except FileExistsError:
        return False
    with os.fdopen(fd, "w") as fh:
        fh.write(str(os.getpid()))
    return True


def task(payload: tuple[str, float], context: dict[str, Any]) -> float:
    """A pool task: ``(mode, x)`` -> ``x * context["scale"]`` unless ``mode`` says otherwise."""
    mode, x = payload
    misbehave(mode)
    return x * context["scale"]


def kernels(payload: Any, context: Any) -> dict[str, Any]:
    """A pool task: the worker's :func:`ga_nas.machine.kernel_record` (with MKL's branch where the
    worker has loaded torch already; loading it here could take longer than a test's time limit)."""
    from ga_nas.machine import kernel_record

    return kernel_record()


class FaultyTrainer:
    """A trainer that misbehaves for chosen networks and trains the others normally.

    ``faults`` maps an architecture key to ``"raise"``, ``"exit"`` or ``"hang"``; ``config`` is
    the training section of the real trainer (a mapping, as ``make_trainer`` takes it).
    ``pid_file``: the first training of the run (in whichever worker) creates this file with its
    process id, for a test that kills that worker while it trains. ``delay_s``: every training
    sleeps this long first (a slow evaluation, for tests that interrupt a run); with
    ``delay_only_first``, only the training that creates ``pid_file``. Picklable, so that the
    runner can ship it to worker processes.
    """

    def __init__(
        self, config: dict[str, Any], faults: dict[str, str] | None = None, *, delay_s: float = 0.0,
        pid_file: str | None = None, delay_only_first: bool = False,
    ) -> None:
        if delay_only_first and pid_file is None:
            raise ValueError("FaultyTrainer: delay_only_first needs a pid_file (it marks the first training)")
        self.config = dict(config)
        self.faults = dict(faults or {})
        self.delay_s = delay_s
        self.pid_file = pid_file
        self.delay_only_first = delay_only_first
        self._inner: Any = None

    def train(self, architecture: Any, data: Any, *, seed: int) -> Any:
        first = self.pid_file is not None and _write_pid(self.pid_file)
        misbehave(self.faults.get(architecture.key, ""))
        if self.delay_s and (first or not self.delay_only_first):
            time.sleep(self.delay_s)
        if self._inner is None:
            from ga_nas.training import make_trainer

            self._inner = make_trainer(self.config)
        return self._inner.train(architecture, data, seed=seed)

    def __getstate__(self) -> dict[str, Any]:
        return {"config": self.config, "faults": self.faults, "delay_s": self.delay_s, "pid_file": self.pid_file,
                "delay_only_first": self.delay_only_first, "_inner": None}
