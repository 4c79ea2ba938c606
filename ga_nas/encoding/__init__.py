"""Genome <-> architecture (pure Python; no torch)."""

from ga_nas.encoding.architecture import ACTIVATIONS, Architecture

__all__ = ["ACTIVATIONS", "Architecture"]
