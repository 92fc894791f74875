"""Lubrication correction for a sphere approaching a plane wall closer than the lattice
resolves (an option of the coupler, off by default).

Below a gap of about one lattice spacing no fluid node, or a single node layer, is left
between a sphere and a wall, and the resolved momentum exchange no longer carries the
squeeze-film force.  The correction adds the part the lattice misses, the leading-order
normal lubrication force of a sphere of radius ``a`` at gap ``h`` from a plane moving
towards it at normal speed ``u_n`` (Brenner 1961; Cox & Brenner 1967, leading term
``6 pi eta a^2 u_n / h``), minus its value at the cut-off gap ``h_c`` so the force starts
at zero there:

    F = -6 pi eta a^2 (1/max(h, h_min) - 1/h_c) u_n n        for 0 < h < h_c

with ``n`` the wall's unit normal into the fluid and ``u_n = v . n`` (negative while the
sphere approaches: the force pushes it away; positive while it recedes: the force holds it
back).  Below ``h_min`` (a roughness) the gap is taken as ``h_min``; while the surfaces
overlap (``h <= 0``, the contact law acting) there is no correction, as in waLBerla's
kernel ("for negative gap sizes ... no lubrication corrections are applied").  Clamped
through the contact instead, the force would act as a dashpot of ``6 pi eta a^2 / h_min``
in parallel with the contact spring, and the loss would grow with the contact's (numerical)
duration: with a contact of 60 fluid steps it lowered the tiny bouncing case's
``e_wet/e_dry`` from 0.92 to 0.45 (docs/coupling.md).  The cut-off ``h_c = 2/3 dx`` is
waLBerla's (``lubricationCutOffDistanceNormal``; ``LubricationCorrectionKernel`` in
``lssfau/walberla``); its wet-collision benchmarks take the roughness ``h_min`` between
0.0005 a (``SphereWallCollision``) and 0.002 a (``ObliqueWetCollision``, Joseph et al.'s
steel sphere in glycerol), and the default 0.0016 a lies in that range.

Pairs of spheres (``pairs=True``, the default): the same force between two spheres of radii
``a_1``, ``a_2`` at surface gap ``h``, with the reduced radius ``a* = a_1 a_2 / (a_1 + a_2)``
in place of ``a`` (the leading term for two spheres, ``6 pi eta a*^2 u_n / h``; ``a/2`` for
equal spheres), ``n`` from the first centre to the second, ``u_n`` the normal relative
velocity, ``h_min`` taken as ``min_gap a*``, equal and opposite on the two.  Tangential and
rotational parts are not included.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from discrete.dem.periodic_pairs import minimum_image, near_pairs


@dataclass(frozen=True, kw_only=True)
class Lubrication:
    """``cutoff``: ``h_c`` in lattice spacings, in (0, 2]; ``min_gap``: ``h_min`` as a
    fraction of the sphere's radius (of the reduced radius for a pair), in (0, 0.1] (the
    force has no other bound); ``pairs``: also between spheres, not only with walls."""

    cutoff: float = 2.0 / 3.0
    min_gap: float = 0.0016
    pairs: bool = True

    def __post_init__(self):
        if not isinstance(self.pairs, bool):
            raise ValueError(f"pairs = {self.pairs!r}: must be True or False")
        c, m = self.cutoff, self.min_gap
        if isinstance(c, bool) or not isinstance(c, (int, float)) or not (0.0 < c <= 2.0):
            raise ValueError(f"cutoff = {c!r}: must be in (0, 2] (lattice spacings)")
        if isinstance(m, bool) or not isinstance(m, (int, float)) or not (0.0 < m <= 0.1):
            raise ValueError(f"min_gap = {m!r}: must be in (0, 0.1] (fraction of the radius)")


def wall_lubrication(x, v, radius, points, normals, eta, h_cut, min_gap, velocities=None):
    """Normal lubrication force of every sphere on every plane wall, summed per sphere.

    ``x``, ``v``: (n, 3) centres and velocities; ``radius``: (n,); ``points``, ``normals``:
    (m, 3) a point of each wall and its unit normal into the fluid; ``eta`` dynamic
    viscosity; ``h_cut`` the cut-off gap; ``min_gap`` the smallest gap over the radius;
    ``velocities``: (m, 3) the walls' velocities (default at rest).  Returns (n, 3) forces
    in SI.
    """
    x = np.asarray(x, float)
    v = np.asarray(v, float)
    a = np.asarray(radius, float)
    points = np.asarray(points, float)
    vw = np.zeros_like(points) if velocities is None else np.asarray(velocities, float)
    out = np.zeros_like(x)
    for p, nrm, u_wall in zip(points, np.asarray(normals, float), vw):
        h = (x - p) @ nrm - a
        near = (h < h_cut) & (h > 0.0)       # none while the surfaces overlap
        if not near.any():
            continue
        un = (v[near] - u_wall) @ nrm
        mag = _squeeze(eta, a[near], h[near], h_cut, min_gap, un)
        out[near] += mag[:, None] * nrm[None, :]
    return out


def _squeeze(eta, a, h, h_cut, min_gap, un):
    """``-6 pi eta a^2 (1/max(h, min_gap a) - 1/h_cut) u_n`` (the force along ``n``)."""
    hh = np.maximum(h, min_gap * a)
    return -6.0 * math.pi * eta * a ** 2 * (1.0 / hh - 1.0 / h_cut) * un


def pair_lubrication(x, v, radius, eta, h_cut, min_gap, box_lo, box_hi, periodic,
                     active=None):
    """Normal lubrication force between every two spheres at surface gap ``0 < h < h_cut``
    (module docstring), summed per sphere: (n, 3) forces in SI.  ``active`` (n,) bool:
    the spheres that take part (default all; a pair needs both)."""
    x = np.asarray(x, float)
    v = np.asarray(v, float)
    a = np.asarray(radius, float)
    out = np.zeros_like(x)
    idx = np.arange(len(x)) if active is None else np.flatnonzero(np.asarray(active, bool))
    if idx.size < 2:
        return out
    reach = 2.0 * float(a[idx].max()) + h_cut
    pr = near_pairs(x[idx], reach, box_lo, box_hi, periodic)
    if not len(pr):
        return out
    i, j = idx[pr[:, 0]], idx[pr[:, 1]]
    d = minimum_image(x[j] - x[i], box_lo, box_hi, periodic)
    dist = np.sqrt((d * d).sum(axis=1))
    h = dist - a[i] - a[j]
    near = (h > 0.0) & (h < h_cut)                  # none while the surfaces overlap
    if not near.any():
        return out
    i, j, d, dist, h = i[near], j[near], d[near], dist[near], h[near]
    n = d / dist[:, None]
    a_star = a[i] * a[j] / (a[i] + a[j])
    un = ((v[j] - v[i]) * n).sum(axis=1)
    f = _squeeze(eta, a_star, h, h_cut, min_gap, un)[:, None] * n     # on j
    np.add.at(out, j, f)
    np.add.at(out, i, -f)
    return out

