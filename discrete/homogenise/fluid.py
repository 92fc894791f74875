"""Fluid profiles from a lattice field: ``u_f`` and ``tau_f`` (``docs/homogenisation.md``).

Input (:class:`FluidField`): node velocities ``(3, n0, n1, n2)`` [m s-1] in the input axes,
a fluid mask (True at fluid nodes), the node spacing ``dx`` [m], the position of node
``(0, 0, 0)`` [m] and optionally a node field of dynamic eddy viscosity ``eta_t`` [Pa s]
(e.g. the Smagorinsky ``rho_f (C_s dx)^2 |S|``).  Node ``k`` along the bed normal stands for
the cell ``[z_k - dx/2, z_k + dx/2]``; a cell straddling bin edges is shared by length.
The horizontal directions are periodic.

- ``u_f,b``: mean over the **fluid nodes** of the bin (intrinsic average), all components;
  NaN where a bin holds no fluid node.
- ``tau_f,b = (1 - phi_b^lat) [<(eta + eta_t) gamma_xz> + <-rho_f u'_x u'_z>]``: the
  shear stress of the fluid phase per unit *mixture* area (superficial, like the solid
  stresses, so that ``tau_s + tau_f`` is the total shear stress), where ``<.>`` is the mean
  over the bin's fluid nodes, ``1 - phi^lat`` the bin's fraction of fluid nodes and:
  - viscous + eddy-viscous: ``gamma_xz = du_x/dz + du_z/dx`` at a fluid node from central
    differences over fluid neighbours, one-sided where only one neighbour along that axis is
    fluid; nodes with neither neighbour fluid along an axis are left out of this mean;
  - Reynolds (+ dispersive) stress: ``u' = u - u_f,b`` about the bin's instantaneous mean,
    so it holds both the turbulent and the spatially dispersive (wake) correlations.
  The pressure and the fluid stress inside the grains are not part of ``tau_f``: the
  fluid's action on the grains is the solid fluid-traction stress.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from continuum.validate import positive

from .bins import Bins, as_array, segment_overlaps
from .parameters import Frame


@dataclass(frozen=True, kw_only=True)
class FluidField:
    """One lattice snapshot (see the module docstring); arrays in the input axes."""

    velocity: np.ndarray
    mask: np.ndarray
    spacing: float
    origin: tuple = (0.0, 0.0, 0.0)
    eddy_viscosity: np.ndarray | None = None

    def __post_init__(self):
        u = as_array("velocity", self.velocity, (3, -1, -1, -1))
        mask = np.asarray(self.mask)
        if mask.shape != u.shape[1:]:
            raise ValueError(f"mask: shape {mask.shape}, must be {u.shape[1:]} (the velocity's nodes)")
        if mask.dtype != bool:
            raise ValueError(f"mask: dtype {mask.dtype}, must be bool (True at fluid nodes)")
        positive("spacing", self.spacing)
        origin = as_array("origin", self.origin, (3,))
        object.__setattr__(self, "velocity", u)
        object.__setattr__(self, "origin", tuple(float(o) for o in origin))
        if self.eddy_viscosity is not None:
            et = as_array("eddy_viscosity", self.eddy_viscosity, u.shape[1:])
            if np.any(et < 0):
                raise ValueError(f"eddy_viscosity: min {float(et.min())!r}, must be >= 0")
            object.__setattr__(self, "eddy_viscosity", et)


@dataclass(frozen=True)
class FluidProfiles:
    """Per-bin fluid results (flow frame): ``velocity`` (nb, 3), ``fluid_fraction`` (fluid
    nodes / nodes), stresses [Pa] ``viscous``, ``eddy``, ``reynolds`` and ``tau_f`` (their
    sum); ``fluid_nodes`` and ``velocity_sum`` (weighted counts and sums, for time means)."""

    velocity: np.ndarray
    fluid_fraction: np.ndarray
    viscous: np.ndarray
    eddy: np.ndarray
    reynolds: np.ndarray
    fluid_nodes: np.ndarray
    velocity_sum: np.ndarray

    @property
    def tau_f(self) -> np.ndarray:
        return self.viscous + self.eddy + self.reynolds


def _derivative(u: np.ndarray, fluid: np.ndarray, axis: int, dx: float, periodic: bool):
    """Derivative of ``u`` along ``axis`` over fluid neighbours, and where it is defined."""
    if periodic:
        up, dn = np.roll(u, -1, axis), np.roll(u, 1, axis)
        fup, fdn = np.roll(fluid, -1, axis), np.roll(fluid, 1, axis)
    else:
        n = u.shape[axis]
        pad = [(0, 0)] * u.ndim
        pad[axis] = (1, 1)
        up_p = np.pad(u, pad)
        fp = np.pad(fluid, pad)  # False outside the lattice
        sl = lambda a, b: tuple(slice(a, b) if k == axis else slice(None) for k in range(u.ndim))
        up, dn = up_p[sl(2, n + 2)], up_p[sl(0, n)]
        fup, fdn = fp[sl(2, n + 2)], fp[sl(0, n)]
    both, only_up, only_dn = fup & fdn, fup & ~fdn, fdn & ~fup
    d = np.where(both, (up - dn) / (2.0 * dx),
                 np.where(only_up, (up - u) / dx, np.where(only_dn, (u - dn) / dx, 0.0)))
    return d, fluid & (fup | fdn)


def fluid_profiles(field: FluidField, bins: Bins, *, viscosity: float, fluid_density: float,
                   frame: Frame = Frame()) -> FluidProfiles:
    """``u_f`` and the parts of ``tau_f`` per bin (module docstring)."""
    positive("viscosity", viscosity)
    positive("fluid_density", fluid_density)
    u = frame.field(field.velocity)                       # (3, nx, ny, nz), flow frame
    fluid = frame.scalar_field(field.mask)
    eta_t = (np.zeros(fluid.shape) if field.eddy_viscosity is None
             else frame.scalar_field(field.eddy_viscosity))
    dx = field.spacing
    nz = u.shape[3]
    z0 = field.origin[frame.normal_axis]
    zk = z0 + dx * np.arange(nz)
    ov = segment_overlaps(zk - 0.5 * dx, np.full(nz, dx), bins)
    nodes_layer = u.shape[1] * u.shape[2]
    nf_layer = fluid.sum(axis=(0, 1)).astype(float)
    usum_layer = np.einsum("cxyz,xyz->zc", u, fluid.astype(float))
    nodes = bins.sum(ov, ov.amount * nodes_layer)
    fnodes = bins.sum(ov, ov.amount * nf_layer[ov.item])
    vsum = bins.sum(ov, ov.amount[:, None] * usum_layer[ov.item])
    mean = np.full((bins.n, 3), np.nan)
    has = fnodes > 0
    mean[has] = vsum[has] / fnodes[has, None]
    dudz, okz = _derivative(u[0], fluid, 2, dx, periodic=False)
    dwdx, okx = _derivative(u[2], fluid, 0, dx, periodic=True)
    gamma = dudz + dwdx
    ok = okz & okx
    visc_layer = (viscosity * gamma * ok).sum(axis=(0, 1))
    eddy_layer = (eta_t * gamma * ok).sum(axis=(0, 1))
    nok_layer = ok.sum(axis=(0, 1)).astype(float)
    nok = bins.sum(ov, ov.amount * nok_layer[ov.item])
    visc_b = bins.sum(ov, ov.amount * visc_layer[ov.item])
    eddy_b = bins.sum(ov, ov.amount * eddy_layer[ov.item])
    # Reynolds stress about each bin's own mean, pair by pair (two-pass)
    rey = np.zeros(bins.n)
    for k, b, a in zip(ov.item, ov.bin, ov.amount):
        f = fluid[:, :, k]
        if not f.any():
            continue
        ux = u[0, :, :, k][f] - mean[b, 0]
        uz = u[2, :, :, k][f] - mean[b, 2]
        rey[b] += a * np.sum(ux * uz)
    frac = np.zeros(bins.n)
    frac[nodes > 0] = fnodes[nodes > 0] / nodes[nodes > 0]
    viscous = np.zeros(bins.n)
    eddy = np.zeros(bins.n)
    good = nok > 0
    viscous[good] = frac[good] * visc_b[good] / nok[good]
    eddy[good] = frac[good] * eddy_b[good] / nok[good]
    reynolds = np.zeros(bins.n)
    reynolds[nodes > 0] = -fluid_density * rey[nodes > 0] / nodes[nodes > 0]
    return FluidProfiles(velocity=mean, fluid_fraction=frac, viscous=viscous, eddy=eddy,
                         reynolds=reynolds, fluid_nodes=fnodes, velocity_sum=vsum)


def fluid_velocity(field: FluidField, bins: Bins, *, frame: Frame = Frame()) -> np.ndarray:
    """Mean fluid velocity over the fluid nodes of each bin (nb, 3), flow frame."""
    return fluid_profiles(field, bins, viscosity=1.0, fluid_density=1.0, frame=frame).velocity


def fluid_shear_stress(field: FluidField, bins: Bins, *, viscosity: float, fluid_density: float,
                       frame: Frame = Frame()) -> np.ndarray:
    """``tau_f`` per bin [Pa]: viscous + eddy-viscous + Reynolds (module docstring)."""
    return fluid_profiles(field, bins, viscosity=viscosity, fluid_density=fluid_density,
                          frame=frame).tau_f
