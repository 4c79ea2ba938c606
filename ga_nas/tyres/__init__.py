"""Tyre models (vectorised numpy, ISO-W axes, SI units).

- :class:`MagicFormula`: MF 5.2 (PAC2002), 6.1 and 6.2 from a .tir file, evaluated as MFeval 4.0
  (``MagicFormula.from_tir("builtin:tvd3")``).
- :class:`BrushTyre`: the brush model of Pasterkamp (1997) Sec. 3.2 (pure and combined slip).
- :func:`read_tir` / :class:`TirFile`: the .tir reader.
- :class:`TyreModel`: the protocol both models follow (``evaluate``, ``stiffnesses``,
  ``contact_half_length``, ``describe``); see :mod:`ga_nas.tyres.base`.
"""

from ga_nas.tyres.base import STIFFNESS_KEYS, TyreModel, camber_equivalent_slip
from ga_nas.tyres.brush import BrushTyre
from ga_nas.tyres.magic_formula import MagicFormula, TyreRangeWarning
from ga_nas.tyres.tir import BUILTIN_TIR, TirFile, read_tir

__all__ = [
    "BUILTIN_TIR",
    "STIFFNESS_KEYS",
    "BrushTyre",
    "MagicFormula",
    "TirFile",
    "TyreModel",
    "TyreRangeWarning",
    "camber_equivalent_slip",
    "read_tir",
]
