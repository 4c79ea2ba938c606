"""Helpers for testing ga-nas and code built on it (shipped with the package, like optuna.testing).

They live in the package, not in ``tests/``, because worker processes (loky, Dask) must be able to
import them by name.
"""
