"""Parameters of the DEM-LBM coupling (docs/coupling.md)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .lubrication import Lubrication


def _bad(name, value, allowed):
    raise ValueError(f"{name} = {value!r}: must be {allowed}")


@dataclass(frozen=True, kw_only=True)
class CouplingParameters:
    """How the DEM and the LBM are stepped together.

    n_sub
        DEM steps per fluid step (default 50); the LBM's ``dt`` must equal
        ``n_sub * dt_dem``.
    shrink
        ``SK``: clump member spheres are seen by the fluid with radius ``r - SK dx``
        (``SK`` in [0, 0.7]); free spheres and the solid side are unchanged.
    travel_warn, travel_limit
        a grain's travel per fluid step in lattice spacings above which the coupler warns
        (default 0.01) and raises :class:`~discrete.coupling.errors.GrainTooFast` (0.02, the
        largest allowed: the LBM itself refuses more).
    average
        use the mean of the current and previous fluid steps' force and torque on the DEM
        (it damps the oscillation of the interstitial fluid; ``False`` only for studies of
        the averaging itself).
    moving_boundary_impulse
        add to the momentum exchange the momentum of the fluid nodes a grain covers and
        subtract that of the nodes it uncovers (refilled), so fluid + grains conserve
        momentum (see docs/coupling.md).
    reference_pressure
        subtract the momentum exchange of the fluid at rest at the reference density from
        each link, so that grains touching each other or a wall (no fluid node between) are
        not pressed together by the absolute lattice pressure ``rho c_s^2``; it cancels
        exactly on a fully wetted grain (:func:`~discrete.coupling.exchange.reference_pressure_links`).
    mass_correction_every
        every this many fluid steps, set the mean lattice density of the fluid nodes back to
        its value at the first mapping by adding the difference at rest to every fluid node
        (``0``: never).  Moving spheres change the fluid mass a little each step (moving
        bounce-back links, covered and refilled nodes: +0.3 % per second on the compact
        bedload bed without it); the correction changes no momentum
        (:mod:`discrete.lbm.mass`, docs/coupling.md).
    lubrication
        ``None`` (the default: no correction) or a
        :class:`~discrete.coupling.lubrication.Lubrication`: add the normal lubrication
        force the lattice does not resolve to every free sphere closer than its cut-off to a
        plane wall or (``Lubrication.pairs``, the default) to another sphere that is not a
        clump member, each fluid step, from the spheres' current velocities (not averaged).
    """

    n_sub: int = 50
    shrink: float = 0.0
    travel_warn: float = 0.01
    travel_limit: float = 0.02
    average: bool = True
    moving_boundary_impulse: bool = True
    reference_pressure: bool = True
    mass_correction_every: int = 100
    lubrication: Lubrication | None = None

    def __post_init__(self):
        if isinstance(self.n_sub, bool) or int(self.n_sub) != self.n_sub or self.n_sub < 1:
            _bad("n_sub", self.n_sub, "an integer >= 1")
        object.__setattr__(self, "n_sub", int(self.n_sub))
        if not (isinstance(self.shrink, (int, float)) and 0.0 <= self.shrink <= 0.7):
            _bad("shrink", self.shrink, "in [0, 0.7] (SK, lattice spacings)")
        for name in ("travel_warn", "travel_limit"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                _bad(name, v, "a finite number > 0 (lattice spacings per fluid step)")
        if self.travel_limit > 0.02:
            _bad("travel_limit", self.travel_limit, "in (0, 0.02] (the LBM refuses more)")
        if self.travel_warn > self.travel_limit:
            _bad("travel_warn", self.travel_warn,
                 f"<= travel_limit = {self.travel_limit!r}")
        m = self.mass_correction_every
        if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or m < 0:
            _bad("mass_correction_every", m, "an integer >= 0 (fluid steps; 0 = never)")
        object.__setattr__(self, "mass_correction_every", int(m))
        if self.lubrication is not None and not isinstance(self.lubrication, Lubrication):
            _bad("lubrication", self.lubrication, "None or a Lubrication")
        for name in ("average", "moving_boundary_impulse", "reference_pressure"):
            if not isinstance(getattr(self, name), bool):
                _bad(name, getattr(self, name), "True or False")
