"""Public entry point of the WWF solver: the steady state as a dataset."""
from __future__ import annotations

import xarray as xr

from continuum.closures.drag import DEFAULT_DRAG
from continuum.closures.fluidity import NGFParameters
from continuum.closures.rheology import FlowRule
from continuum.closures.turbulence import Turbulence
from continuum.mixture.output import profile_dataset
from continuum.mixture.problem import WideWallFree
from continuum.mixture.steady import solve_column
from continuum.parameters import Channel, Fluid, Grains

#: default resolution (cells per grain diameter) of the public API
DEFAULT_RESOLUTION = 10.0


def steady_state(*, grains: Grains | None = None, fluid: Fluid | None = None,
                 channel: Channel | None = None, tau_star: float | None = None,
                 water_depth: float | None = None, drag: str = DEFAULT_DRAG,
                 rheology: FlowRule | None = None, turbulence: Turbulence | None = None,
                 resolution: float = DEFAULT_RESOLUTION, flow_rule: str = "local",
                 ngf: NGFParameters | None = None, history: str | None = None
                 ) -> xr.Dataset:
    """Steady, fully developed two-phase bedload over a wide channel.

    Give exactly one of ``tau_star`` (the column height is iterated until the realised
    Shields number ``rho_f g H S / ((rho_s - rho_f) g d)`` matches it to 1e-4 relative) and
    ``water_depth`` ``H`` [m] above the bed surface.  The state is the one connected to rest:
    reached by marching the transient equations from a settled bed under a clear-water
    shear flow on a coarse grid, then refined and polished by Newton's method.

    ``flow_rule="ngf"`` is the coupled mode: the nonlocal granular fluidity (constants
    ``ngf``, docs/ngf.md) is the grains' flow rule wherever the bed is dense, so the creep of the
    bed below the surface comes out of the same solve (:mod:`continuum.mixture.coupled`).

    Returns the profile dataset (docs/user-guide.md, Datasets) with the scalars (``bed_surface``,
    ``water_depth``, ``tau_star``, ``q_star``, ...), residuals and iteration counts as
    attributes.  Raises :class:`continuum.errors.ConvergenceError` (with the residual
    history) if a solve does not converge, ``ValueError`` for bad input.
    """
    problem = make_problem(grains=grains, fluid=fluid, channel=channel, drag=drag,
                           rheology=rheology, turbulence=turbulence, resolution=resolution,
                           flow_rule=flow_rule, ngf=ngf)
    disc, x, diag = solve_column(problem, tau_star=tau_star, water_depth=water_depth)
    return profile_dataset(disc, x, diag, history=history)


def make_problem(*, grains=None, fluid=None, channel=None, drag=DEFAULT_DRAG, rheology=None,
                 turbulence=None, resolution=DEFAULT_RESOLUTION, flow_rule="local",
                 ngf=None) -> WideWallFree:
    return WideWallFree(grains=grains or Grains(), fluid=fluid or Fluid(),
                        channel=channel or Channel(), drag=drag, rheology=rheology or FlowRule(),
                        turbulence=turbulence or Turbulence(), resolution=resolution,
                        flow_rule=flow_rule, ngf=ngf or NGFParameters())
