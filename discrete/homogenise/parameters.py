"""Parameters of the homogenisation (``docs/homogenisation.md``) and the axis frame.

Everything is SI.  Internally every vector and tensor is expressed in the *flow frame*
``(flow, span, normal)``: component 0 along the flow axis, 2 along the bed normal and 1 the
remaining (spanwise) axis.  :class:`Frame` does the permutation at the public boundary.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from continuum.validate import in_range, positive


@dataclass(frozen=True)
class Frame:
    """Axis choice: ``normal_axis`` (bed normal, default z = 2) and ``flow_axis`` (default x = 0).

    ``perm = (flow, span, normal)`` maps input axes to the flow frame; ``parity`` is +1 when
    that permutation is even (the flow frame is right-handed), -1 otherwise.  Cross products
    (torques) change sign under an odd permutation, which the rotation-stress identity uses.
    """

    normal_axis: int = 2
    flow_axis: int = 0

    def __post_init__(self):
        for name in ("normal_axis", "flow_axis"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or value not in (0, 1, 2):
                raise ValueError(f"{name} = {value!r}: must be one of 0, 1, 2")
        if self.normal_axis == self.flow_axis:
            raise ValueError(f"flow_axis = {self.flow_axis!r}: must differ from "
                             f"normal_axis = {self.normal_axis!r}")

    @property
    def span_axis(self) -> int:
        return 3 - self.normal_axis - self.flow_axis

    @property
    def perm(self) -> tuple[int, int, int]:
        return (self.flow_axis, self.span_axis, self.normal_axis)

    @property
    def parity(self) -> int:
        p = self.perm
        return 1 if p in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1

    def vectors(self, a: np.ndarray) -> np.ndarray:
        """``(..., 3)`` vectors in input axes -> flow frame."""
        return np.asarray(a, float)[..., list(self.perm)]

    def tensors(self, a: np.ndarray) -> np.ndarray:
        """``(..., 3, 3)`` tensors in input axes -> flow frame."""
        p = list(self.perm)
        return np.asarray(a, float)[..., p, :][..., :, p]

    def field(self, u: np.ndarray) -> np.ndarray:
        """A lattice vector field ``(3, n0, n1, n2)`` -> flow frame (components and axes)."""
        p = list(self.perm)
        return np.transpose(np.asarray(u, float)[p], (0, 1 + p[0], 1 + p[1], 1 + p[2]))

    def scalar_field(self, s: np.ndarray) -> np.ndarray:
        """A lattice scalar field ``(n0, n1, n2)`` -> flow-frame axis order."""
        return np.transpose(np.asarray(s), self.perm)


@dataclass(frozen=True, kw_only=True)
class HomogenisationParameters:
    """Grains, fluid and domain of a homogenised discrete run (SI).

    ``length`` (along the flow axis) and ``width`` (along the span axis) are the periodic
    horizontal box sizes: a bin of height ``h`` has volume ``length * width * h`` and the
    flux per unit width is ``sum_i V_i u_x,i / (length * width)``.  ``diameter`` is the
    reference grain diameter (``q*``, default bin width ``d/4``, ``Re_d``).  ``phi_m`` is the
    packing used by the bed-surface definition; ``None`` takes the profile's maximum.
    ``bin_width`` ``None`` (the default) means ``diameter / 4``.
    """

    diameter: float
    grain_density: float
    fluid_density: float
    viscosity: float
    length: float
    width: float
    gravity: float = 9.81
    bin_width: float | None = None
    phi_m: float | None = None
    normal_axis: int = 2
    flow_axis: int = 0

    def __post_init__(self):
        for name in ("diameter", "grain_density", "fluid_density", "viscosity", "length",
                     "width", "gravity"):
            positive(name, getattr(self, name))
        if self.bin_width is not None:
            positive("bin_width", self.bin_width)
        if self.phi_m is not None:
            in_range("phi_m", self.phi_m, 0.0, 1.0, lo_open=True, hi_open=True)
        if not self.grain_density > self.fluid_density:
            raise ValueError(f"grain_density = {self.grain_density!r}: must be > "
                             f"fluid_density = {self.fluid_density!r} (q* needs rho_s/rho_f > 1)")
        Frame(normal_axis=self.normal_axis, flow_axis=self.flow_axis)

    @property
    def frame(self) -> Frame:
        return Frame(normal_axis=self.normal_axis, flow_axis=self.flow_axis)

    @property
    def area(self) -> float:
        """Horizontal area ``L W`` [m2]."""
        return self.length * self.width

    @property
    def bin_width_value(self) -> float:
        return self.diameter / 4.0 if self.bin_width is None else self.bin_width

    @property
    def flux_scale(self) -> float:
        """``sqrt((rho_s/rho_f - 1) g d^3)`` [m2 s-1], the Einstein scale of ``q*``."""
        return math.sqrt((self.grain_density / self.fluid_density - 1.0) * self.gravity
                         * self.diameter ** 3)


