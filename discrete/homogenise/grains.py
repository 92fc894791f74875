"""Grain profiles of one snapshot: ``phi``, momentum-weighted velocity, granular temperature
and kinetic stress (``docs/homogenisation.md``).

Every grain ``i`` contributes to bin ``b`` with its *slab fraction*
``w_ib = V_ib / V_i`` (``V_ib`` the exact sphere-slab intersection volume,
:func:`~discrete.homogenise.bins.sphere_slab_overlaps`), i.e. with mass ``w_ib m_i``:

- ``phi_b = sum_i V_ib / V_bin``, ``V_bin = L W h_b`` (horizontally periodic box);
- ``u_b = sum_i w_ib m_i v_i / sum_i w_ib m_i`` (all three components);
- ``T_b = (1/3) sum_i w_ib m_i |v_i - u_b|^2 / sum_i w_ib m_i`` [m2 s-2]: one third of the
  trace of the per-unit-mass fluctuation tensor, fluctuations about the bin's own mean;
- ``sigma^k_b = -(1/V_bin) sum_i w_ib m_i (v_i - u_b) (x) (v_i - u_b)`` [Pa] (tension
  positive, so the kinetic pressure ``-sigma_zz`` is positive).

``v_i`` is the centre velocity: the rigid-rotation velocity ``w x r'`` of the part of a
sphere inside a slab is not included (it cancels over the whole sphere).  Bins without grain
mass have ``u_b`` and ``T_b`` undefined: they are NaN exactly where ``phi_b == 0``.
Vectors and tensors are in the flow frame ``(flow, span, normal)`` (:class:`Frame`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bins import Bins, Overlaps, as_array, sphere_slab_overlaps
from .parameters import Frame


def check_grains(x, radius, *, v=None, mass=None):
    """Validated ``(x, radius, v, mass)``: ``x``, ``v`` of shape (n, 3), ``radius``, ``mass`` (n,)
    positive."""
    x = as_array("x", x, (-1, 3))
    n = x.shape[0]
    r = as_array("radius", radius, (n,))
    if np.any(r <= 0):
        k = int(np.flatnonzero(r <= 0)[0])
        raise ValueError(f"radius: radius[{k}] = {float(r[k])!r}, must be > 0")
    if v is not None:
        v = as_array("v", v, (n, 3))
    if mass is not None:
        mass = as_array("mass", mass, (n,))
        if np.any(mass <= 0):
            k = int(np.flatnonzero(mass <= 0)[0])
            raise ValueError(f"mass: mass[{k}] = {float(mass[k])!r}, must be > 0")
    return x, r, v, mass


def grain_overlaps(x, radius, bins: Bins, frame: Frame = Frame()) -> Overlaps:
    """Sphere-slab volumes of the grains at ``x`` (n, 3) in input axes."""
    x, r, _, _ = check_grains(x, radius)
    return sphere_slab_overlaps(x[:, frame.normal_axis], r, bins)


def sphere_volume(radius) -> np.ndarray:
    return 4.0 / 3.0 * np.pi * np.asarray(radius, float) ** 3


@dataclass(frozen=True)
class GrainSums:
    """Per-bin sums of one snapshot (flow frame): ``volume = sum V_ib`` [m3],
    ``mass = sum w m`` [kg], ``momentum = sum w m v`` [kg m s-1] (nb, 3),
    ``fluctuation = sum w m v' (x) v'`` [kg m2 s-2] (nb, 3, 3), ``count = sum w`` (grains),
    ``diameter = sum w d_i`` [m]."""

    volume: np.ndarray
    mass: np.ndarray
    momentum: np.ndarray
    fluctuation: np.ndarray
    count: np.ndarray
    diameter: np.ndarray


def grain_sums(x, v, radius, mass, bins: Bins, frame: Frame = Frame(),
               overlaps: Overlaps | None = None) -> GrainSums:
    """The sums of :class:`GrainSums` (two passes: the mean first, then the fluctuations)."""
    x, r, v, mass = check_grains(x, radius, v=v, mass=mass)
    ov = grain_overlaps(x, r, bins, frame) if overlaps is None else overlaps
    vf = frame.vectors(v)
    w = ov.amount / sphere_volume(r)[ov.item]
    wm = w * mass[ov.item]
    msum = bins.sum(ov, wm)
    momentum = bins.sum(ov, wm[:, None] * vf[ov.item])
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(msum[:, None] > 0, momentum / np.where(msum > 0, msum, 1.0)[:, None], 0.0)
    dv = vf[ov.item] - mean[ov.bin]
    fluct = bins.sum(ov, wm[:, None, None] * dv[:, :, None] * dv[:, None, :])
    return GrainSums(volume=bins.sum(ov, ov.amount), mass=msum, momentum=momentum,
                     fluctuation=fluct, count=bins.sum(ov, w),
                     diameter=bins.sum(ov, w * 2.0 * r[ov.item]))


def bin_volumes(bins: Bins, area: float) -> np.ndarray:
    """``V_bin = L W h_b`` [m3]."""
    if not (np.isfinite(area) and area > 0):
        raise ValueError(f"area = {area!r}: must be finite and > 0")
    return area * bins.widths


def solid_fraction(x, radius, bins: Bins, *, area: float, frame: Frame = Frame()) -> np.ndarray:
    """``phi_b = sum_i V_ib / (L W h_b)`` from exact sphere-slab volumes."""
    ov = grain_overlaps(x, radius, bins, frame)
    return bins.sum(ov, ov.amount) / bin_volumes(bins, area)


def mean_velocity(sums: GrainSums) -> np.ndarray:
    """``u_b = sum w m v / sum w m`` (nb, 3); NaN where the bin holds no grain."""
    out = np.full_like(sums.momentum, np.nan)
    has = sums.mass > 0
    out[has] = sums.momentum[has] / sums.mass[has, None]
    return out


def temperature(sums: GrainSums) -> np.ndarray:
    """``T_b = tr(sum w m v' v') / (3 sum w m)`` [m2 s-2]; NaN where the bin holds no grain."""
    out = np.full(sums.mass.shape, np.nan)
    has = sums.mass > 0
    out[has] = np.trace(sums.fluctuation[has], axis1=1, axis2=2) / (3.0 * sums.mass[has])
    return out


def solid_velocity(x, v, radius, mass, bins: Bins, *, frame: Frame = Frame()) -> np.ndarray:
    """Momentum-weighted grain velocity per bin, (nb, 3) in the flow frame (component 0 is
    the downstream ``u_s``); NaN where ``phi == 0``."""
    return mean_velocity(grain_sums(x, v, radius, mass, bins, frame))


def granular_temperature(x, v, radius, mass, bins: Bins, *, frame: Frame = Frame()) -> np.ndarray:
    """Granular temperature per bin [m2 s-2] (see the module docstring); NaN where ``phi == 0``."""
    return temperature(grain_sums(x, v, radius, mass, bins, frame))


def kinetic_stress(x, v, radius, mass, bins: Bins, *, area: float,
                   frame: Frame = Frame()) -> np.ndarray:
    """``sigma^k_b = -(1/V_bin) sum_i w_ib m_i v'_i (x) v'_i`` [Pa], (nb, 3, 3), tension
    positive, flow frame; zero where the bin holds no grain."""
    s = grain_sums(x, v, radius, mass, bins, frame)
    return -s.fluctuation / bin_volumes(bins, area)[:, None, None]
