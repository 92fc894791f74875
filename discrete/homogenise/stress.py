"""Contact (Love-Weber) and fluid-traction stresses per bin (``docs/homogenisation.md``).

Sign convention: **tension positive** (Cauchy), as the continuum's ``tau_s`` (the shear
stress ``sigma_xz`` transmitted downward, ``d tau_s/dz = -phi rho_s g_x + f_d``) and
``p_p = -sigma_zz`` (compression positive).  Index order ``sigma_ij``: ``i`` is the force
component, ``j`` the lever (branch or surface normal) component, so the x-momentum balance
of a layered flow reads ``d sigma_xz / dz + ... = 0``.

Contact part (Love-Weber):
    ``sigma^c_b = (1/V_bin) sum_c a_cb f_c (x) l_c`` with ``l_c = x_end - x_start`` the
    branch vector and ``f_c`` the force **on the grain at the start** (exerted by the end
    grain or wall), ``a_cb`` the fraction of the branch's bed-normal extent inside bin ``b``
    (:func:`~discrete.homogenise.bins.segment_overlaps`).  A repulsive contact has
    ``f_c = -|f| l_c/|l_c|`` and a negative (compressive) ``f (x) l``.  For a wall contact
    start at the grain centre and end at the contact point.  The integral of ``sigma^c``
    over the column is ``sum_c f_c (x) l_c / (L W)`` (branches inside the bins).
Fluid-traction part:
    per grain ``sigma^f_i = (3 / (4 pi r_i^3)) M_i`` with
    ``M_i,jk = oint (sigma_f . n)_j r n_k dA`` (the first moment of the surface traction;
    the LBM coupler gives it from the boundary-link momentum exchange); per bin
    ``sigma^f_b = (1/V_bin) sum_i w_ib V_i sigma^f_i = (1/V_bin) sum_i w_ib M_i``.
    Its skew part ``sigma^f_xz - sigma^f_zx = (M_xz - M_zx) / V_i = 3 T_y / (4 pi r^3)``
    (``T = oint r n x (sigma_f . n) dA`` the torque; in a left-handed flow frame
    ``(flow, span, normal)`` the span component of the torque changes sign).
"""
from __future__ import annotations

import numpy as np

from .bins import Bins, Overlaps, as_array, segment_overlaps
from .grains import bin_volumes, check_grains, grain_overlaps, sphere_volume
from .parameters import Frame


def check_contacts(start, branch, force):
    start = as_array("contact start", start, (-1, 3))
    n = start.shape[0]
    return start, as_array("contact branch", branch, (n, 3)), as_array("contact force", force, (n, 3))


def contact_sums(start, branch, force, bins: Bins, frame: Frame = Frame()) -> np.ndarray:
    """``sum_c a_cb f_c (x) l_c`` per bin [N m] (nb, 3, 3), flow frame."""
    start, branch, force = check_contacts(start, branch, force)
    zn = frame.normal_axis
    ov: Overlaps = segment_overlaps(start[:, zn], branch[:, zn], bins)
    fl = frame.vectors(force)[:, :, None] * frame.vectors(branch)[:, None, :]
    return bins.sum(ov, ov.amount[:, None, None] * fl[ov.item])


def contact_stress(start, branch, force, bins: Bins, *, area: float,
                   frame: Frame = Frame()) -> np.ndarray:
    """Love-Weber contact stress per bin [Pa] (nb, 3, 3), tension positive, flow frame."""
    return contact_sums(start, branch, force, bins, frame) / bin_volumes(bins, area)[:, None, None]


def check_moments(moment, n: int) -> np.ndarray:
    return as_array("traction moment", moment, (n, 3, 3))


def traction_stress(moment, radius) -> np.ndarray:
    """Per-grain fluid-traction stress ``sigma^f_i = 3 M_i / (4 pi r_i^3)`` [Pa] (n, 3, 3),
    in the axes of ``moment``."""
    r = as_array("radius", radius, ndim=1)
    if np.any(r <= 0):
        k = int(np.flatnonzero(r <= 0)[0])
        raise ValueError(f"radius: radius[{k}] = {float(r[k])!r}, must be > 0")
    m = check_moments(moment, r.size)
    return m / sphere_volume(r)[:, None, None]


def skew(stress, frame: Frame = Frame()) -> np.ndarray:
    """``sigma_flow,normal - sigma_normal,flow`` of tensors (..., 3, 3) in the flow frame."""
    s = np.asarray(stress, float)
    return s[..., 0, 2] - s[..., 2, 0]


def rotation_stress_from_torque(torque, radius, frame: Frame = Frame()) -> np.ndarray:
    """``3 T_span / (4 pi r^3)`` per grain (times the frame's parity), torque in input axes."""
    t = as_array("torque", torque, (-1, 3))
    r = as_array("radius", radius, (t.shape[0],))
    return frame.parity * 3.0 * t[:, frame.span_axis] / (4.0 * np.pi * r ** 3)


def traction_sums(x, radius, moment, bins: Bins, frame: Frame = Frame(),
                  overlaps: Overlaps | None = None) -> np.ndarray:
    """``sum_i w_ib M_i`` per bin [N m] (nb, 3, 3), flow frame."""
    x, r, _, _ = check_grains(x, radius)
    m = frame.tensors(check_moments(moment, x.shape[0]))
    ov = grain_overlaps(x, r, bins, frame) if overlaps is None else overlaps
    w = ov.amount / sphere_volume(r)[ov.item]
    return bins.sum(ov, w[:, None, None] * m[ov.item])


def fluid_traction_stress(x, radius, moment, bins: Bins, *, area: float,
                          frame: Frame = Frame()) -> np.ndarray:
    """Bin average of the per-grain fluid-traction stress [Pa] (nb, 3, 3), flow frame:
    ``sum_i (V_ib / V_bin) sigma^f_i``."""
    return traction_sums(x, radius, moment, bins, frame) / bin_volumes(bins, area)[:, None, None]
