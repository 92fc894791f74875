"""Layer-wise drag coefficient measured from the fluid force on the grains.

The continuum closure (``continuum/closures/drag.py``) writes the drag per unit mixture
volume as ``f_d = 18 phi (1 - phi) eta F dU / d^2``, i.e. per grain of diameter ``d``
``F_grain = 3 pi eta d (1 - phi) F dU``, with ``Re_d = (1 - phi) rho_f |dU| d / eta``.
Inverting it layer by layer, with ``dU_b = u_f,b - u_s,b`` (downstream fluid minus grain
velocity, so a positive ``F`` means the fluid drags the grains downstream):

    ``F_b = sum_i w_ib F_x,i / (3 pi eta (1 - phi_b) dU_b sum_i w_ib d_i)``,
    ``Re_d,b = (1 - phi_b) rho_f |dU_b| d_b / eta``, ``d_b = sum_i w_ib d_i / sum_i w_ib``

(``w_ib`` the slab fraction of grain ``i`` in bin ``b``; for equal grains
``F_b = <F_x>_b / (3 pi eta d (1 - phi_b) dU_b)`` with ``<F_x>_b`` the mean force per grain).
``F_x,i`` is the *net* downstream fluid force on grain ``i`` (it holds any force from the
mean fluid stress gradient, as the measured force does in the references compared with).
``F_b`` is NaN where it is undefined: no grain in the bin (``phi_b == 0``), no fluid node
(``u_f`` NaN) or zero slip.
"""
from __future__ import annotations

import numpy as np

from continuum.validate import positive

from .bins import as_array


def layer_drag(force_sum, count, diameter_sum, phi, slip, *, viscosity: float,
               fluid_density: float) -> tuple[np.ndarray, np.ndarray]:
    """``(F_b, Re_d,b)`` from the bin sums ``sum w F_x`` [N], ``sum w`` and ``sum w d`` [m],
    the bin ``phi`` and the slip ``u_f - u_s`` [m s-1] (see the module docstring)."""
    positive("viscosity", viscosity)
    positive("fluid_density", fluid_density)
    phi = as_array("phi", phi, ndim=1)
    n = phi.size
    fs = as_array("force_sum", force_sum, (n,))
    cnt = as_array("count", count, (n,))
    dsum = as_array("diameter_sum", diameter_sum, (n,))
    slip = np.asarray(slip, float)
    if slip.shape != (n,):
        raise ValueError(f"slip: shape {slip.shape}, must be ({n},)")
    if np.any(phi < 0) or np.any(phi[cnt > 0] >= 1):
        k = int(np.flatnonzero((phi < 0) | ((phi >= 1) & (cnt > 0)))[0])
        raise ValueError(f"phi: phi[{k}] = {float(phi[k])!r}, must be in [0, 1) (overlapping grains?)")
    ok = (cnt > 0) & np.isfinite(slip) & (slip != 0)
    F = np.full(n, np.nan)
    re = np.full(n, np.nan)
    d_b = dsum[ok] / cnt[ok]
    one = 1.0 - phi[ok]
    F[ok] = fs[ok] / (3.0 * np.pi * viscosity * one * slip[ok] * dsum[ok])
    re[ok] = one * fluid_density * np.abs(slip[ok]) * d_b / viscosity
    return F, re
