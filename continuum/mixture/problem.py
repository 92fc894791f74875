"""The wide wall-free (WWF) bedload problem (docs/model.md): what is given.

Bed-aligned axes (``x`` downstream, ``z`` bed-normal up), slope ``S = tan(theta)``, a fixed
no-slip base at ``z = 0`` and a free surface at ``z = Z``; the sediment inventory per unit
bed area ``V_s = bed_diameters * d * phi_m``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from continuum.closures.drag import DEFAULT_DRAG, get_drag_law
from continuum.closures.fluidity import NGFParameters
from continuum.closures.rheology import FlowRule
from continuum.closures.turbulence import Turbulence
from continuum.parameters import Channel, Fluid, Grains, check_density_ratio
from continuum.validate import in_range

#: the flow rules of the grains
FLOW_RULES = ("local", "ngf")

#: the smallest water depth accepted, in grain diameters
MIN_DEPTH_DIAMETERS = 2.0


@dataclass(frozen=True, kw_only=True)
class WideWallFree:
    """Grains, fluid, channel and closures of one WWF problem.

    ``resolution`` is the number of cells per grain diameter (default 20).  ``flow_rule``:
    ``"local"`` (the mu(I_m) rule of :mod:`continuum.closures.rheology` everywhere) or
    ``"ngf"`` (coupled mode: the nonlocal granular fluidity of
    :mod:`continuum.closures.fluidity` with constants ``ngf`` wherever the bed is dense,
    ``phi >= ngf_dense_packing``, and the local rule above).
    """

    grains: Grains = field(default_factory=Grains)
    fluid: Fluid = field(default_factory=Fluid)
    channel: Channel = field(default_factory=Channel)
    rheology: FlowRule = field(default_factory=FlowRule)
    turbulence: Turbulence = field(default_factory=Turbulence)
    drag: str = DEFAULT_DRAG
    resolution: float = 20.0
    flow_rule: str = "local"
    ngf: NGFParameters = field(default_factory=NGFParameters)
    ngf_dense_packing: float = 0.5

    def __post_init__(self):
        check_density_ratio(self.grains, self.fluid)
        get_drag_law(self.drag)
        in_range("resolution", self.resolution, 2.0, 400.0)
        if self.flow_rule not in FLOW_RULES:
            raise ValueError(f"flow_rule = {self.flow_rule!r}: choose one of "
                             f"{', '.join(FLOW_RULES)}")
        in_range("ngf_dense_packing", self.ngf_dense_packing, 0.0, self.rheology.phi_m,
                 lo_open=True, hi_open=True)

    # derived quantities -------------------------------------------------------------------
    @property
    def theta(self) -> float:
        return math.atan(self.channel.slope)

    @property
    def g_x(self) -> float:
        return self.channel.gravity * math.sin(self.theta)

    @property
    def g_n(self) -> float:
        """Magnitude of the bed-normal gravity component ``g cos(theta)``."""
        return self.channel.gravity * math.cos(self.theta)

    @property
    def inventory(self) -> float:
        """Sediment volume per unit bed area ``V_s`` [m]."""
        return self.channel.bed_diameters * self.grains.diameter * self.rheology.phi_m

    @property
    def bed_height(self) -> float:
        """Height of the inventory packed at ``phi_m`` [m]."""
        return self.channel.bed_diameters * self.grains.diameter

    @property
    def delta_rho(self) -> float:
        return self.grains.density - self.fluid.density

    def depth_for_shields(self, tau_star: float) -> float:
        """Water depth giving ``tau* = rho_f g H S / ((rho_s - rho_f) g d)``."""
        return tau_star * self.delta_rho * self.grains.diameter / (
            self.fluid.density * self.channel.slope)

    def shields_for_depth(self, depth: float) -> float:
        return self.fluid.density * depth * self.channel.slope / (
            self.delta_rho * self.grains.diameter)

    def bed_shear_stress(self, depth: float) -> float:
        """``tau_b = rho_f g H S`` (wide channel)."""
        return self.fluid.density * self.channel.gravity * depth * self.channel.slope

    def check_depth(self, depth: float, name: str = "water_depth") -> None:
        lo = MIN_DEPTH_DIAMETERS * self.grains.diameter
        if not (math.isfinite(depth) and depth >= lo):
            raise ValueError(f"{name} = {depth!r} m: must be at least {MIN_DEPTH_DIAMETERS:g} d "
                             f"= {lo:g} m (a continuum column needs a few grain sizes of water)")
        if depth > 1000 * self.grains.diameter:
            raise ValueError(f"{name} = {depth!r} m: must be at most 1000 d")

    def check_shields(self, tau_star: float) -> None:
        if not (math.isfinite(tau_star) and tau_star > 0):
            raise ValueError(f"tau_star = {tau_star!r}: must be a finite number > 0")
        self.check_depth(self.depth_for_shields(tau_star),
                         name=f"water depth implied by tau_star = {tau_star!r}")
