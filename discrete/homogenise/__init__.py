"""Homogenisation: discrete state (spheres, contacts, fluid lattice) -> profile datasets.

Formulas and conventions in ``docs/homogenisation.md``; the dataset's variables are those of
``docs/user-guide.md`` (Datasets), shared with the continuum solvers.  Inputs are plain arrays
(SI), so the DEM, the LBM and their coupler can all feed it.  Stresses are tension positive;
the dataset gives ``tau_s = sigma_xz`` and ``p_p = -sigma_zz`` as the continuum does.
"""
from .accumulator import ProfileAccumulator
from .bins import Bins, Overlaps, cap_volume, segment_overlaps, sphere_slab_overlaps
from .drag import layer_drag
from .flux import einstein_number, sediment_flux
from .fluid import FluidField, FluidProfiles, fluid_profiles, fluid_shear_stress, fluid_velocity
from .grains import (GrainSums, grain_sums, granular_temperature, kinetic_stress, solid_fraction,
                     solid_velocity)
from .parameters import Frame, HomogenisationParameters
from .stress import (contact_stress, fluid_traction_stress, rotation_stress_from_torque, skew,
                     traction_stress)
from .surface import bed_surface

__all__ = [
    "ProfileAccumulator",
    "Bins", "Overlaps", "cap_volume", "segment_overlaps", "sphere_slab_overlaps", "layer_drag",
    "einstein_number", "sediment_flux", "FluidField", "FluidProfiles", "fluid_profiles",
    "fluid_shear_stress", "fluid_velocity", "GrainSums", "grain_sums", "granular_temperature",
    "kinetic_stress", "solid_fraction", "solid_velocity", "Frame", "HomogenisationParameters",
    "contact_stress", "fluid_traction_stress", "rotation_stress_from_torque", "skew",
    "traction_stress", "bed_surface",
]
