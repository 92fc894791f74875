"""DEM-LBM coupling: :class:`CoupledModel` steps a
:class:`~discrete.dem.DEMModel` and an :class:`~discrete.lbm.LBMModel` together, driven by
:class:`discrete.simulation.Simulation` like either engine (docs/coupling.md)."""
from .errors import CouplingError, GeometryMismatch, GrainTooFast, TimeStepMismatch
from .model import CoupledModel
from .parameters import CouplingParameters

__all__ = ["CoupledModel", "CouplingParameters", "CouplingError", "GeometryMismatch",
           "GrainTooFast", "TimeStepMismatch"]
