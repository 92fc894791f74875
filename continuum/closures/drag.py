"""Drag closures of the two-phase model (docs/model.md), selectable by name.

``f_d = K Delta U`` with ``K = 18 phi (1 - phi) eta F(phi, Re_d) / d^2`` and
``Re_d = (1 - phi) rho_f |Delta U| d / eta``.  Every law has ``F(0, 0) = 1`` (Stokes) and is
finite as ``Re -> 0`` and ``phi -> 0``.

Registered laws (:data:`DRAG_LAWS`):

``single_particle`` (``F_1``)
    ``F_0(Re) (1 - phi)^(-1 - h)`` with ``h = 2`` and ``F_0 = 1 + 0.15 Re^0.687`` for
    ``Re <= 1000``, ``0.44 Re / 24`` above (Schiller-Naumann with hindrance).
``beetstra`` (``F_2``)
    Beetstra, van der Hoef & Kuipers (2007), fixed random arrays:
    ``10 phi/(1-phi)^2 + (1-phi)^2 (1 + 1.5 sqrt(phi))
    + [0.413 Re / (24 (1-phi)^2)] [(1-phi)^-1 + 3 phi (1-phi) + 8.4 Re^-0.343]
    / [1 + 10^(3 phi) Re^(-(1 + 4 phi)/2)]`` (``10`` raised to the power ``3 phi``,
    not a factor ``3 phi``).
``beetstra_mobile`` (``F``, the default)
    ``F_2 (1 - phi)^-1``: corrected for mobile grains.

Each law is a scalar numba kernel (used inside the solvers' kernels through
:func:`drag_coefficient_kernel` and its integer ``law_id``) and a validated numpy ufunc (the
public function).  A new law is one kernel, one line in the dispatch, one registry entry.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numba
import numpy as np


@numba.njit(cache=True)
def _single_particle(phi, re):
    f0 = 1.0 + 0.15 * re**0.687 if re <= 1000.0 else 0.44 * re / 24.0
    return f0 * (1.0 - phi) ** -3.0


@numba.njit(cache=True)
def _beetstra(phi, re):
    n = 1.0 - phi
    stokes = 10.0 * phi / (n * n) + n * n * (1.0 + 1.5 * np.sqrt(phi))
    if re <= 0.0:
        return stokes
    # Re * [b + 8.4 Re^-0.343] / [1 + 10^(3 phi) Re^-e] written as
    # Re^e (b Re + 8.4 Re^0.657) / (Re^e + 10^(3 phi)), e = (1 + 4 phi)/2: finite at Re -> 0
    e = 0.5 * (1.0 + 4.0 * phi)
    re_e = re**e
    bracket = 1.0 / n + 3.0 * phi * n
    return stokes + (0.413 / (24.0 * n * n)) * re_e * (bracket * re + 8.4 * re**0.657) / (
        re_e + 10.0 ** (3.0 * phi))


@numba.njit(cache=True)
def _beetstra_mobile(phi, re):
    return _beetstra(phi, re) / (1.0 - phi)


@numba.njit(cache=True)
def drag_coefficient_kernel(law_id, phi, re):
    """``F(phi, Re)`` of the law with integer id ``law_id`` (see :data:`DRAG_LAWS`)."""
    if law_id == 0:
        return _single_particle(phi, re)
    if law_id == 1:
        return _beetstra(phi, re)
    return _beetstra_mobile(phi, re)


def _ufunc(kernel):
    return numba.vectorize(["float64(float64, float64)"], cache=True)(kernel.py_func)


@dataclass(frozen=True)
class DragLaw:
    name: str
    symbol: str
    law_id: int
    ufunc: Callable

    def __call__(self, phi, re):
        phi = np.asarray(phi, float)
        re = np.asarray(re, float)
        if np.any((phi < 0) | (phi >= 1)) or not np.all(np.isfinite(phi)):
            raise ValueError(f"phi: must be in [0, 1) (got min {phi.min()!r}, max {phi.max()!r})")
        if np.any(re < 0) or not np.all(np.isfinite(re)):
            raise ValueError(f"Re: must be finite and >= 0 (got min {re.min()!r})")
        out = self.ufunc(phi, re)
        return out[()] if out.ndim == 0 else out


single_particle = DragLaw("single_particle", "F_1", 0, _ufunc(_single_particle))
beetstra = DragLaw("beetstra", "F_2", 1, _ufunc(_beetstra))
beetstra_mobile = DragLaw("beetstra_mobile", "F", 2, _ufunc(_beetstra_mobile))

#: name -> law
DRAG_LAWS: dict[str, DragLaw] = {law.name: law for law in (single_particle, beetstra,
                                                            beetstra_mobile)}
#: aliases accepted by :func:`get_drag_law` (the laws' symbols ``F_1``, ``F_2``, ``F``)
ALIASES = {"F_1": "single_particle", "F1": "single_particle", "F_2": "beetstra",
           "F2": "beetstra", "F": "beetstra_mobile", "corrected": "beetstra_mobile"}
DEFAULT_DRAG = "beetstra_mobile"


def get_drag_law(name: str) -> DragLaw:
    """Look a law up by name (or alias); ``ValueError`` lists the choices."""
    key = ALIASES.get(name, name)
    if key not in DRAG_LAWS:
        raise ValueError(f"drag = {name!r}: unknown drag law; choose one of "
                         f"{', '.join(sorted(DRAG_LAWS))} (aliases {', '.join(sorted(ALIASES))})")
    return DRAG_LAWS[key]


def drag_reynolds(phi, slip, *, diameter, fluid_density, viscosity):
    """``Re_d = (1 - phi) rho_f |Delta U| d / eta`` (with the grain
    diameter ``d``, which some statements of this closure omit)."""
    return (1.0 - np.asarray(phi, float)) * fluid_density * np.abs(slip) * diameter / viscosity


def momentum_exchange_coefficient(phi, slip, *, diameter, fluid_density, viscosity,
                                  law: str = DEFAULT_DRAG):
    """``K = 18 phi (1 - phi) eta F / d^2`` so that the force density on the fluid is ``K dU``."""
    phi = np.asarray(phi, float)
    re = drag_reynolds(phi, slip, diameter=diameter, fluid_density=fluid_density,
                       viscosity=viscosity)
    return 18.0 * phi * (1.0 - phi) * viscosity * get_drag_law(law)(phi, re) / diameter**2
