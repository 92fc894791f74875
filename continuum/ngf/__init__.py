"""Nonlocal granular fluidity (NGF) creep below the bed (Kamrin & Koval 2012,
Henann & Kamrin 2013; docs/ngf.md).

:mod:`continuum.ngf.solver` solves the fluidity equation on a bed-normal column with FiPy
(steady and transient); :mod:`continuum.ngf.creep` is the standalone creep mode (stresses
from a forcing profile, fluidity, creep velocity, fitted decay length).  The constants and
closed forms are in :mod:`continuum.closures.fluidity`.
"""
from continuum.closures.fluidity import NGFParameters, decay_length, local_fluidity
from continuum.ngf.solver import Dirichlet, FluidityColumn, FluiditySolution, Neumann

__all__ = ["NGFParameters", "decay_length", "local_fluidity", "Dirichlet", "Neumann",
           "FluidityColumn", "FluiditySolution"]
