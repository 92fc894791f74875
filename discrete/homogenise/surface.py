"""Bed surface of a ``phi`` profile (the same definition as the continuum's).

``bed_surface`` is the elevation where ``phi`` falls to ``phi_m / 2``: going up from the bin
of largest ``phi``, the first bin centre with ``phi < phi_m / 2`` and the one below it are
interpolated linearly in ``phi``.  Starting from the maximum (not from the base, as the
continuum can) skips the sparse layer that a flat floor leaves at the bottom of a discrete
bed.  ``phi_m`` is a given packing or, by default, the profile's maximum (the bulk packing
of the bed as binned).
"""
from __future__ import annotations

import numpy as np

from continuum.validate import in_range

from .bins import as_array


def bed_surface(z, phi, phi_m: float | None = None) -> float:
    """Elevation [m] where ``phi`` first falls below ``phi_m / 2`` above its maximum.

    Raises ``ValueError`` if the profile never reaches ``phi_m / 2`` or never falls below it.
    """
    z = as_array("z", z, ndim=1)
    phi = as_array("phi", phi, (z.size,))
    if z.size < 2 or np.any(np.diff(z) <= 0):
        raise ValueError("z: must hold at least 2 strictly increasing elevations")
    if np.any(phi < 0):
        raise ValueError(f"phi: min {float(phi.min())!r}, must be >= 0")
    if phi_m is None:
        phi_m = float(phi.max())
        if phi_m <= 0:
            raise ValueError("phi: all zero, the profile has no bed")
    in_range("phi_m", phi_m, 0.0, 1.0, lo_open=True, hi_open=True)
    half = 0.5 * phi_m
    top = int(np.argmax(phi))
    if phi[top] < half:
        raise ValueError(f"phi: max {float(phi[top])!r} is below phi_m / 2 = {half!r}; no bed")
    below = np.flatnonzero(phi[top:] < half)
    if below.size == 0:
        raise ValueError(f"phi: never falls below phi_m / 2 = {half!r} above its maximum "
                         f"(z = {float(z[top])!r}); extend the bins above the bed")
    i = top + int(below[0])
    z0, z1, p0, p1 = z[i - 1], z[i], phi[i - 1], phi[i]
    return float(z0 + (p0 - half) / (p0 - p1) * (z1 - z0))
