"""Physical parameters of a run: frozen, keyword-only, validated, SI, with the model's
default values (docs/model.md).

A bad value raises ``ValueError`` naming the parameter, its value and the allowed range.
"""
from __future__ import annotations

from dataclasses import dataclass

from continuum.closures.rheology import FlowRule
from continuum.closures.turbulence import Turbulence
from continuum.validate import in_range, positive

GRAVITY = 9.81  #: m s-2, default gravitational acceleration

__all__ = ["Grains", "Fluid", "Channel", "FlowRule", "Turbulence", "GRAVITY"]


@dataclass(frozen=True, kw_only=True)
class Grains:
    """Grain diameter ``d`` [m] and density ``rho_s`` [kg m-3] (defaults: 5 mm, 2550)."""

    diameter: float = 5e-3
    density: float = 2550.0

    def __post_init__(self):
        in_range("diameter", self.diameter, 0.0, 1.0, lo_open=True)
        positive("density", self.density)


@dataclass(frozen=True, kw_only=True)
class Fluid:
    """Fluid density ``rho_f`` [kg m-3] and dynamic viscosity ``eta`` [Pa s] (defaults: water)."""

    density: float = 1000.0
    viscosity: float = 1e-3

    def __post_init__(self):
        positive("density", self.density)
        positive("viscosity", self.viscosity)


@dataclass(frozen=True, kw_only=True)
class Channel:
    """Wide channel: bed slope ``S = tan(theta)`` in (0, 0.2], the sediment inventory as a bed
    of ``bed_diameters`` grain diameters at ``phi_m`` (default 10), and gravity [m s-2]."""

    slope: float = 0.016
    bed_diameters: float = 10.0
    gravity: float = GRAVITY

    def __post_init__(self):
        in_range("slope", self.slope, 0.0, 0.2, lo_open=True)
        in_range("bed_diameters", self.bed_diameters, 1.0, 1000.0)
        positive("gravity", self.gravity)


def check_density_ratio(grains: Grains, fluid: Fluid) -> None:
    """Sediment must be heavier than the fluid (``rho_s > rho_f``)."""
    if not grains.density > fluid.density:
        raise ValueError(f"density = {grains.density!r}: grain density must exceed the fluid "
                         f"density {fluid.density!r} kg m-3")
