"""Packing-based mixing-length turbulence and turbulent drift of the two-phase model
(docs/model.md).

* Mixing length set by packing, no wall distance: ``l_m = prefactor d (phi_m - phi)^3``,
  bounded below by ``floor d`` (defaults 3 and 0.2), so ``l_m`` lies in
  ``[0.2 d, 3 d phi_m^3]``.
* Eddy viscosity ``eta_t = (1 - phi) rho_f l_m^2 |dU_f/dz|``; fluid stress
  ``tau_f = (eta + eta_t) dU_f/dz``.
* Drift (sign convention).  The published model writes
  ``u_d = -(eta_t/(rho_f Sigma_s phi)) grad phi`` with ``Delta U = U_s - U_f + u_d``; taken
  literally the drag on the grains then points down the concentration gradient's opposite
  and pushes grains *down*.  grainflow implements the physical (Fickian) reading: the drift
  velocity of the grains is ``u_d = -(eta_t / (rho_f Sigma_s phi)) dphi/dz``, positive
  (upward) where ``phi`` falls upward, and the drag it causes *on the grains* points along
  ``u_d``: it holds them up.
  Per unit mixture volume the vertical support is ``K u_d / (1 - phi)``, which with
  ``K = 18 phi (1 - phi) eta F / d^2`` is ``-D dphi/dz`` with the drift pressure coefficient
  ``D = 18 eta F eta_t / (d^2 rho_f Sigma_s)`` (no division by ``phi`` anywhere).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from continuum.validate import in_range, positive


@dataclass(frozen=True, kw_only=True)
class Turbulence:
    """Mixing-length and drift constants: ``l_m = prefactor d (phi_m - phi)^3 >= floor d``
    (defaults 3 and 0.2), turbulent Schmidt number ``Sigma_s`` (default 0.3)."""

    mixing_length_prefactor: float = 3.0
    mixing_length_floor: float = 0.2
    schmidt: float = 0.3

    def __post_init__(self):
        positive("mixing_length_prefactor", self.mixing_length_prefactor)
        in_range("mixing_length_floor", self.mixing_length_floor, 0.0, 10.0)
        positive("schmidt", self.schmidt)


def mixing_length(phi, *, diameter, phi_m, turbulence: Turbulence = Turbulence()):
    """``l_m = max(prefactor d (phi_m - phi)^3, floor d)``; ``phi >= phi_m`` gives the floor."""
    deficit = np.clip(phi_m - np.asarray(phi, float), 0.0, None)
    return np.maximum(turbulence.mixing_length_prefactor * diameter * deficit**3,
                      turbulence.mixing_length_floor * diameter)


def eddy_viscosity(phi, fluid_shear_rate, mixing_length_value, *, fluid_density):
    """``eta_t = (1 - phi) rho_f l_m^2 |dU_f/dz|``."""
    return ((1.0 - np.asarray(phi, float)) * fluid_density * np.asarray(mixing_length_value) ** 2
            * np.abs(fluid_shear_rate))


def fluid_shear_rate_from_stress(tau_f, phi, mixing_length_value, *, fluid_density, viscosity):
    """Invert ``tau_f = (eta + (1-phi) rho_f l_m^2 |s|) s`` for the fluid shear rate ``s``
    (the positive root for ``tau_f > 0``, odd in ``tau_f``), written without cancellation."""
    tau_f = np.asarray(tau_f, float)
    c = (1.0 - np.asarray(phi, float)) * fluid_density * np.asarray(mixing_length_value) ** 2
    a = np.abs(tau_f)
    return np.sign(tau_f) * 2.0 * a / (viscosity + np.sqrt(viscosity**2 + 4.0 * c * a))


def drift_velocity(phi, dphi_dz, eta_t, *, fluid_density, turbulence: Turbulence = Turbulence()):
    """Turbulent drift of the grains ``u_d = -(eta_t/(rho_f Sigma_s phi)) dphi/dz`` (upward
    positive where ``phi`` falls upward; 0 where ``phi = 0``)."""
    phi = np.asarray(phi, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = -np.asarray(eta_t) * np.asarray(dphi_dz) / (fluid_density * turbulence.schmidt * phi)
    return np.where(phi > 0, u, 0.0)


def drift_pressure_coefficient(drag_coefficient_value, eta_t, *, diameter, fluid_density,
                               viscosity, turbulence: Turbulence = Turbulence()):
    """``D = 18 eta F eta_t / (d^2 rho_f Sigma_s)`` [Pa]: the drift support per unit mixture
    volume is ``-D dphi/dz``."""
    return (18.0 * viscosity * np.asarray(drag_coefficient_value) * np.asarray(eta_t)
            / (diameter**2 * fluid_density * turbulence.schmidt))
