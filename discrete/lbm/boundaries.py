"""Plane walls: half-way bounce-back (no-slip, moving), specular (free-slip) and the
Navier-slip wall function for under-resolved walls (docs/lbm.md).

A walled axis gets one solid layer of nodes on each side; the wall plane lies half-way
between that layer and the first fluid node.  Before each stream-collide step the wall writes
every population that a fluid node next to it will pull from the solid layer into that solid
node's slot (a "ghost slot"), so the fused kernel streams the reflected value without knowing
about walls.  One link list serves every kind of wall: the unknown population ``f_j`` at the
wall node ``x_w`` (``c_j`` pointing away from the wall) becomes

    f_j(x_w, t+1) = r f_jbar^c(x_w) + (1 - r) f_j*^c(x_w - c_j,tangential) + 6 w_j rho (c_j . u_w)

with ``jbar`` the opposite and ``j*`` the mirror image of ``j``: ``r = 1`` is half-way
bounce-back (moving with ``u_w``), ``r = 0`` specular reflection, and the Navier-slip wall sets
``r = r_1 = 1 / (1 + u_sl rho / (3 tau_w))`` per wall node every step from the local shear.
Corners between two walled axes are treated by each wall separately (no special corner rule).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from discrete.lbm.kernels import JIT, node_density, node_moments, physical_index
from discrete.lbm.lattice import C, OPPOSITE, Q, W, mirror

KINDS = ("no_slip", "moving", "free_slip", "navier_slip")
SIDES = ("low", "high")


@dataclass(frozen=True, kw_only=True)
class Wall:
    """A plane wall closing ``axis`` (0, 1, 2 for x, y, z) on ``side`` (``low``/``high``).

    ``kind``: ``no_slip`` (half-way bounce-back), ``moving`` (bounce-back with the tangential
    wall ``velocity`` [m s-1]), ``free_slip`` (specular reflection) or ``navier_slip`` (a slip
    wall function matched to the law of the wall, for LES whose first node lies above the
    viscous sublayer).
    """

    axis: int
    side: str
    kind: str = "no_slip"
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        if self.axis not in (0, 1, 2):
            raise ValueError(f"axis = {self.axis!r}: must be 0, 1 or 2")
        if self.side not in SIDES:
            raise ValueError(f"side = {self.side!r}: must be one of {SIDES}")
        if self.kind not in KINDS:
            raise ValueError(f"kind = {self.kind!r}: must be one of {KINDS}")
        v = tuple(float(c) for c in self.velocity)
        if len(v) != 3 or not all(math.isfinite(c) for c in v):
            raise ValueError(f"velocity = {self.velocity!r}: must be three finite numbers")
        if v[self.axis] != 0.0:
            raise ValueError(f"velocity = {self.velocity!r}: the component normal to the wall "
                             f"(axis {self.axis}) must be 0")
        if any(v) and self.kind != "moving":
            raise ValueError(f"velocity = {self.velocity!r}: only a 'moving' wall moves "
                             f"(kind = {self.kind!r})")
        object.__setattr__(self, "velocity", v)


def check_walls(walls: tuple[Wall, ...]) -> tuple[bool, bool, bool]:
    """Validate a wall set; return which axes are periodic (no walls)."""
    seen = {}
    for w in walls:
        key = (w.axis, w.side)
        if key in seen:
            raise ValueError(f"walls: two walls on axis {w.axis} side {w.side!r}")
        seen[key] = w
    periodic = []
    for a in range(3):
        n = sum((a, s) in seen for s in SIDES)
        if n == 1:
            raise ValueError(f"walls: axis {a} has a wall on one side only; close it on both "
                             "sides or leave it periodic")
        periodic.append(n == 0)
    return tuple(periodic)


@dataclass
class WallLinks:
    """Flat arrays of the wall links (see the module docstring), in lattice units."""

    target: np.ndarray       # flat index of the ghost slot (direction j, solid node)
    src_bounce: np.ndarray   # flat index of f_jbar at x_w
    src_specular: np.ndarray  # flat index of f_j* at x_w - c_j,tangential
    node: np.ndarray         # flat node index of x_w
    momentum: np.ndarray     # 6 w_j (c_j . u_w) (lattice units)
    r: np.ndarray            # bounce-back fraction per link (updated for Navier-slip)
    slip_link: np.ndarray    # links of Navier-slip walls, index into ``slip_*`` arrays
    slip_node1: np.ndarray   # first and second fluid node off a Navier-slip wall
    slip_node2: np.ndarray
    slip_axis: np.ndarray    # wall-normal axis of each Navier-slip wall node

    def physical(self, layout: int, shape) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``target``, ``src_bounce``, ``src_specular`` as stored indices in ``layout``
        (:func:`discrete.lbm.kernels.slot`), computed once per layout."""
        cache = self.__dict__.setdefault("_physical", {})
        if layout not in cache:
            cache[layout] = tuple(physical_index(v, layout, shape)
                                  for v in (self.target, self.src_bounce, self.src_specular))
        return cache[layout]


def build_wall_links(walls, shape, layer, velocity_scale: float) -> WallLinks:
    """Links for ``walls`` on an array of ``shape`` nodes; ``layer[a]`` is 1 where axis ``a``
    has solid layers.  ``velocity_scale`` converts wall velocities to lattice units."""
    nx, ny, nz = shape
    n = nx * ny * nz
    tgt, sb, ss, nodes, mom, r0, sl = [], [], [], [], [], [], []
    s_n1, s_n2, s_ax = [], [], []
    slip_index = {}

    def flat(p):
        return ((p[0] % nx) * ny + (p[1] % ny)) * nz + (p[2] % nz)

    for w in walls:
        a = w.axis
        inward = 1 if w.side == "low" else -1
        first = 1 if w.side == "low" else shape[a] - 2
        mir = mirror(a)
        uw = np.asarray(w.velocity) / velocity_scale
        # fluid nodes of the wall plane (skip other axes' solid layers)
        ranges = [range(layer[b], shape[b] - layer[b]) if b != a else range(first, first + 1)
                  for b in range(3)]
        for px in ranges[0]:
            for py in ranges[1]:
                for pz in ranges[2]:
                    p = np.array([px, py, pz])
                    k = flat(p)
                    if w.kind == "navier_slip":
                        slip_index[k] = len(s_n1)
                        s_n1.append(k)
                        s_n2.append(flat(p + inward * np.eye(3, dtype=np.int64)[a]))
                        s_ax.append(a)
                    for j in range(1, Q):
                        if C[j, a] * inward <= 0:
                            continue
                        ghost = p - C[j]
                        tang = C[j].copy()
                        tang[a] = 0
                        tgt.append(j * n + flat(ghost))
                        sb.append(OPPOSITE[j] * n + k)
                        ss.append(mir[j] * n + flat(p - tang))
                        nodes.append(k)
                        mom.append(6.0 * W[j] * float(C[j] @ uw))
                        r0.append(0.0 if w.kind == "free_slip" else 1.0)
                        sl.append(slip_index.get(k, -1) if w.kind == "navier_slip" else -1)
    # a corner ghost slot can be claimed by two walls: the first wall listed keeps it
    _, keep = np.unique(np.asarray(tgt, dtype=np.int64), return_index=True)
    keep.sort()

    def pick(v, dtype=np.int64):
        return np.asarray(v, dtype=dtype)[keep] if len(v) else np.zeros(0, dtype)

    return WallLinks(pick(tgt), pick(sb), pick(ss), pick(nodes), pick(mom, float),
                     pick(r0, float), pick(sl), np.asarray(s_n1, np.int64),
                     np.asarray(s_n2, np.int64), np.asarray(s_ax, np.int64))


@nb.njit(parallel=True, **JIT)
def apply_wall_links(f, layout, nx, ny, nz, target, src_bounce, src_specular, node, momentum,
                     r):
    """Write the ghost slots of every wall link into ``f`` (post-collision populations in
    ``layout``; ``target`` and the sources are stored indices, :meth:`WallLinks.physical`)."""
    for m in nb.prange(target.size):
        rho = 1.0
        if momentum[m] != 0.0:
            rho = node_density(f, node[m], layout, nx, ny, nz)
        f[target[m]] = (r[m] * f[src_bounce[m]] + (1.0 - r[m]) * f[src_specular[m]]
                        + momentum[m] * rho)


@nb.njit(**JIT)
def _tangential_velocity(f, k, layout, nx, ny, nz, axis, gx, gy, gz, out):
    rho, jx, jy, jz = node_moments(f, k, layout, nx, ny, nz)
    out[0] = jx / rho - 0.5 * gx
    out[1] = jy / rho - 0.5 * gy
    out[2] = jz / rho - 0.5 * gz
    out[axis] = 0.0
    return rho


@nb.njit(parallel=True, **JIT)
def navier_slip_update(f, layout, nx, ny, nz, node1, node2, axis, slip_link, r, nu, csmag2, gx,
                       gy, gz, r_out):
    """Set the bounce-back fraction ``r_1`` of every Navier-slip link.

    ``gamma_w = |u_t(node2) - u_t(node1)| / dx`` (the shear between the first two fluid nodes),
    ``tau_w = rho ((C_s dx)^2 gamma_w + nu) gamma_w``, ``u_tau = sqrt(tau_w / rho)``,
    ``u_sl = 2.35 u_tau`` and ``r_1 = 1 / (1 + u_sl rho / (3 tau_w))``; lattice units.
    ``r_out[k]`` receives ``r_1`` per wall node (diagnostics).
    """
    for m in nb.prange(node1.size):
        u1 = np.empty(3)
        u2 = np.empty(3)
        rho = _tangential_velocity(f, node1[m], layout, nx, ny, nz, axis[m], gx, gy, gz, u1)
        _tangential_velocity(f, node2[m], layout, nx, ny, nz, axis[m], gx, gy, gz, u2)
        gam = np.sqrt((u2[0] - u1[0]) ** 2 + (u2[1] - u1[1]) ** 2 + (u2[2] - u1[2]) ** 2)
        tau_w = rho * (csmag2 * gam + nu) * gam
        if tau_w > 0.0:
            u_tau = np.sqrt(tau_w / rho)
            r_out[m] = 1.0 / (1.0 + 2.35 * u_tau * rho / (3.0 * tau_w))
        else:
            r_out[m] = 0.0
    for m in nb.prange(r.size):
        s = slip_link[m]
        if s >= 0:
            r[m] = r_out[s]

