"""The precision of a generated estimator: the interface's real type, its literals and its
<math.h> functions, and the network's arithmetic (floating point or a fixed-point format).

``double`` and ``float`` run every step in that type. ``q15`` and ``q31`` run the network in
integers (:mod:`ga_nas.export.c.fixed`) and the few scalar steps around it (the derived inputs,
the scaling, the derivation of mu, the tests, the filter) in ``float``, the interface's type.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ga_nas.errors import ConfigError, option
from ga_nas.export.c.fixed import FORMATS, FixedFormat


@dataclass(frozen=True)
class Precision:
    """How the generated code computes (see the module docstring)."""

    name: str
    real: str
    fixed: FixedFormat | None = None

    @property
    def single(self) -> bool:
        return self.real == "float"

    def literal(self, value: float) -> str:
        """``value`` as a C literal of the real type that reads back as the value in that type
        (``float``: rounded to single precision first)."""
        value = float(value)
        if not np.isfinite(value):  # pragma: no cover - the plans hold finite numbers only
            raise ValueError(f"no C literal for {value!r}")
        if self.single:
            text = format(float(np.float32(value)), ".9g")
        else:
            text = repr(value)
        if "e" not in text and "." not in text:
            text += ".0"
        if "e" in text and "." not in text.split("e")[0]:
            mantissa, exponent = text.split("e")
            text = f"{mantissa}.0e{exponent}"
        return text + ("f" if self.single else "")

    def math(self, function: str) -> str:
        """The <math.h> function of the real type (``tanh`` -> ``tanhf`` for float)."""
        return function + ("f" if self.single else "")

    @property
    def uses_stdint(self) -> bool:
        return self.fixed is not None


PRECISIONS: dict[str, Precision] = {
    "double": Precision("double", "double"),
    "float": Precision("float", "float"),
    "q15": Precision("q15", "float", FORMATS["q15"]),
    "q31": Precision("q31", "float", FORMATS["q31"]),
}


def precision_of(name: str) -> Precision:
    """The precision called ``name``; a :class:`~ga_nas.errors.ConfigError` naming the allowed ones."""
    try:
        return PRECISIONS[str(name).strip().lower()]
    except KeyError:
        raise ConfigError(f"{option('precision')} {name!r}: allowed are {', '.join(PRECISIONS)}") from None


__all__ = ["PRECISIONS", "Precision", "precision_of"]
