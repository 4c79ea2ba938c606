"""Tyre models (vectorised numpy, ISO-W axes)."""
