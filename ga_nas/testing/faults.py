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


def task(payload: tuple[str, float], context: dict[str, Any]) -> float:
    """A pool task: ``(mode, x)`` -> ``x * context["scale"]`` unless ``mode`` says otherwise."""
    mode, x = payload
    misbehave(mode)
    return x * context["scale"]
