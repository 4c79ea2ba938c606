"""Validated configuration models (pydantic) and their YAML loader. A leaf package."""

from ga_nas.config.base import StrictModel
from ga_nas.config.loading import apply_overrides, load_config, read_yaml, validate

__all__ = ["StrictModel", "apply_overrides", "load_config", "read_yaml", "validate"]
