"""Sediment flux of a snapshot.

``q_s = sum_i V_i u_x,i / (L W)`` [m2 s-1] over the whole domain (``V_i`` the sphere volume,
``u_x,i`` the downstream centre velocity, ``L W`` the horizontal area), and the Einstein
number ``q* = q_s / sqrt((rho_s / rho_f - 1) g d^3)``.
"""
from __future__ import annotations

import numpy as np

from .bins import as_array
from .grains import check_grains, sphere_volume
from .parameters import Frame, HomogenisationParameters


def sediment_flux(v, radius, *, length: float, width: float, frame: Frame = Frame()) -> float:
    """``q_s = sum_i V_i u_x,i / (L W)`` [m2 s-1]."""
    r = as_array("radius", radius, ndim=1)
    _, r, v, _ = check_grains(np.zeros((r.size, 3)), r, v=v)
    for name, value in (("length", length), ("width", width)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r}: must be finite and > 0")
    return float(np.sum(sphere_volume(r) * v[:, frame.flow_axis]) / (length * width))


def einstein_number(q_s: float, params: HomogenisationParameters) -> float:
    """``q* = q_s / sqrt((rho_s/rho_f - 1) g d^3)``."""
    return float(q_s) / params.flux_scale
