"""The two-phase mixture model on the wide wall-free (WWF) column (docs/model.md)."""
from continuum.mixture.problem import WideWallFree
from continuum.mixture.solve import steady_state

__all__ = ["WideWallFree", "steady_state"]
