"""The tyre section of a dataset spec: a Magic Formula from a .tir file, or the brush model.

A leaf: it imports nothing of ga-nas but :mod:`ga_nas.config.base`.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import Field, FiniteFloat, model_validator

from ga_nas.config.base import StrictModel


class MagicFormulaTyreSpec(StrictModel):
    """A Magic Formula tyre from a .tir property file.

    ``tir``: ``builtin:tvd3``, ``builtin:pac2002_185_80R14`` or a path; a relative path is
    taken relative to the folder of the spec file. ``pressure``: inflation pressure [Pa] for
    the MF 6.x pressure terms, or null for the file's inflation (else nominal) pressure.
    ``limit_checks``: keep the inputs within the ranges of the file (operating points outside
    them are refused, since the model would clip them); ``false`` evaluates the formula
    anywhere, as fitted or not. ``scale_lmux``: the ``friction`` level scales LMUX as well as
    LMUY (for designs with longitudinal slip, where both peaks should follow the road).
    ``residuals``: ``mfeval`` (default; the residual side force and moment scale with friction,
    as MFeval) or ``thesis`` (Pasterkamp Sec. 3.3.3: independent of friction within the
    potential mu Fz; see :mod:`ga_nas.tyres.magic_formula`). ``utilisation``: the
    definition of the ``mu_u`` label, ``lateral`` (default, Eq. 3.22: ``Fy / (mu Fz)``) or
    ``resultant`` (``hypot(Fx, Fy) / (mu Fz)``).
    """

    kind: Literal["magic_formula"]
    tir: Annotated[str, Field(min_length=1)] = Field(
        "builtin:tvd3",
        description="builtin:tvd3, builtin:pac2002_185_80R14 or a .tir file (relative to the spec file)",
    )
    pressure: Annotated[float, Field(gt=0, allow_inf_nan=False)] | None = Field(
        None,
        description="inflation pressure [Pa] for the MF 6.x pressure terms; null: the file's",
    )
    limit_checks: bool = Field(True, description="refuse operating points outside the file's input ranges")
    scale_lmux: bool = Field(False, description="the friction level scales LMUX as well as LMUY")
    residuals: Literal["mfeval", "thesis"] = Field(
        "mfeval",
        description="mfeval: SVy and Mzr scale with LMUY as MFeval does; thesis: residual force and torque independent of friction (Sec. 3.3.3)",
    )
    utilisation: Literal["lateral", "resultant"] = Field(
        "lateral",
        description="mu_u definition: lateral, Fy / (mu Fz) (Eq. 3.22); resultant, hypot(Fx, Fy) / (mu Fz)",
    )


PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]


class BrushTyreSpec(StrictModel):
    """The brush tyre model (Pasterkamp Sec. 3.2), given either by

    - ``c_p`` [N/m^2] (tread stiffness per unit length) and ``Q`` [m/N^0.5] (``a = Q sqrt(Fz)``), or
    - ``cornering_stiffness`` [N/rad] (magnitude) and ``half_length`` [m] at ``Fz_nominal`` [N].

    The remaining parameters are those of :class:`ga_nas.tyres.BrushTyre`.
    """

    kind: Literal["brush"]
    c_p: PositiveFloat | None = Field(None, description="tread stiffness per unit length [N/m^2] (with Q)")
    Q: PositiveFloat | None = Field(
        None,
        description="contact half-length factor, a = Q sqrt(Fz) [m/N^0.5] (with c_p)",
    )
    cornering_stiffness: PositiveFloat | None = Field(
        None,
        description="cornering stiffness at Fz_nominal [N/rad] (instead of c_p, Q)",
    )
    half_length: PositiveFloat | None = Field(None, description="contact half-length at Fz_nominal [m]")
    Fz_nominal: PositiveFloat | None = Field(
        None,
        description="load of cornering_stiffness and half_length [N]",
    )
    camber_force_ratio: FiniteFloat = Field(
        0.0,
        description="C_Fgamma / C_Falpha [-]: Fy is evaluated at alpha + ratio * gamma",
    )
    camber_moment_ratio: FiniteFloat = Field(
        0.0,
        description="C_Mgamma / C_Malpha [-]: the moment -t Fy is evaluated at alpha + ratio * gamma",
    )
    carcass_stiffness_x: PositiveFloat | None = Field(
        None,
        description="longitudinal carcass stiffness [N/m]; null: rigid carcass",
    )
    carcass_stiffness_y: PositiveFloat | None = Field(
        None,
        description="lateral carcass stiffness [N/m]; null: rigid carcass",
    )
    carcass_eps_x: float = Field(1.0, ge=0, le=1, description="rolling-effect factor eps_x of Eq. 3.71 [-]")
    carcass_eps_y: float = Field(1.0, ge=0, le=1, description="rolling-effect factor eps_y of Eq. 3.71 [-]")
    fx_offset: FiniteFloat = Field(
        0.0,
        description="offset s of the line of action of Fx (Eq. 3.71), Mz += s Fx [m]",
    )
    utilisation: Literal["lateral", "resultant"] = Field(
        "lateral",
        description="mu_u definition: lateral, Fy / (mu Fz) (Eq. 3.22); resultant, hypot(Fx, Fy) / (mu Fz)",
    )

    @model_validator(mode="after")
    def _one_parameter_set(self) -> BrushTyreSpec:
        direct = {"c_p": self.c_p, "Q": self.Q}
        stiffness = {
            "cornering_stiffness": self.cornering_stiffness,
            "half_length": self.half_length,
            "Fz_nominal": self.Fz_nominal,
        }
        direct_given = [k for k, v in direct.items() if v is not None]
        stiffness_given = [k for k, v in stiffness.items() if v is not None]
        if direct_given and stiffness_given:
            raise ValueError(
                f"give either c_p and Q or cornering_stiffness, half_length and Fz_nominal, not both "
                f"(got {', '.join(direct_given + stiffness_given)})"
            )
        if direct_given and len(direct_given) < 2:
            raise ValueError(f"c_p and Q go together; {', '.join(sorted(set(direct) - set(direct_given)))} is missing")
        if stiffness_given and len(stiffness_given) < 3:
            missing = [k for k in stiffness if k not in stiffness_given]
            raise ValueError(
                f"cornering_stiffness, half_length and Fz_nominal go together; missing {', '.join(missing)}"
            )
        if not direct_given and not stiffness_given:
            raise ValueError("give c_p and Q, or cornering_stiffness, half_length and Fz_nominal")
        return self

    def model_parameters(self) -> dict[str, Any]:
        """Keyword arguments of ``BrushTyre`` besides ``c_p``/``Q`` (or the stiffness form)."""
        return {
            "camber_force_ratio": self.camber_force_ratio,
            "camber_moment_ratio": self.camber_moment_ratio,
            "carcass_stiffness_x": self.carcass_stiffness_x,
            "carcass_stiffness_y": self.carcass_stiffness_y,
            "carcass_eps_x": self.carcass_eps_x,
            "carcass_eps_y": self.carcass_eps_y,
            "fx_offset": self.fx_offset,
            "utilisation": self.utilisation,
        }


TyreSpec = Annotated[Union[MagicFormulaTyreSpec, BrushTyreSpec], Field(discriminator="kind")]  # noqa: UP007


__all__ = ["BrushTyreSpec", "MagicFormulaTyreSpec", "PositiveFloat", "TyreSpec"]
