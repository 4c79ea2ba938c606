"""Tyre models (vectorised numpy, ISO-W axes, SI units).

- :class:`BrushTyre`: the brush model of Pasterkamp (1997) Sec. 3.2 (pure and combined slip).
- :class:`TyreModel`: the protocol both models follow (``evaluate``, ``stiffnesses``,
  ``contact_half_length``, ``describe``); see :mod:`ga_nas.datasets.tyres.base`.
"""

from ga_nas.datasets.tyres.base import STIFFNESS_KEYS, TyreModel, camber_equivalent_slip
from ga_nas.datasets.tyres.brush import BrushTyre

__all__ = ["STIFFNESS_KEYS", "BrushTyre", "TyreModel", "camber_equivalent_slip"]
