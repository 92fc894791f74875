"""D3Q19 lattice Boltzmann fluid engine (docs/lbm.md).

``LBMParameters`` + ``LBMModel`` (driven by :class:`discrete.simulation.Simulation`), plane
walls (:class:`Wall`), moving spheres (``LBMModel.set_spheres``), SI <-> lattice units
(:class:`LatticeUnits`) and the guards' exceptions.
"""
from discrete.lbm.boundaries import Wall
from discrete.lbm.model import LBMModel, LBMParameters
from discrete.lbm.output import fluid_dataset, write_fluid
from discrete.lbm.units import LatticeUnits, LBMError, MachTooHigh, ParticleTooFast, TauTooSmall

__all__ = ["Wall", "LBMModel", "LBMParameters", "fluid_dataset", "write_fluid", "LatticeUnits",
           "LBMError", "MachTooHigh", "ParticleTooFast", "TauTooSmall"]
