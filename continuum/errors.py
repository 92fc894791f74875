"""Exceptions of the continuum solvers: numerical failure carries its diagnostics."""
from __future__ import annotations

from typing import Any, Sequence


class ConvergenceError(RuntimeError):
    """A nonlinear solve did not converge.

    Attributes
    ----------
    residual_history : list of float
        The scaled residual norm after each iteration.
    diagnostics : dict
        Anything else the solver knows (iteration count, step, parameter values).
    """

    def __init__(self, message: str, residual_history: Sequence[float] = (), **diagnostics: Any):
        hist = list(residual_history)
        tail = ", ".join(f"{r:.3e}" for r in hist[-6:])
        super().__init__(f"{message} (residual history, last {min(len(hist), 6)}: [{tail}])")
        self.residual_history = hist
        self.diagnostics = diagnostics


class InputError(ValueError):
    """Bad input from the user (a parameter, a config file, an input file).

    The message is one line naming the parameter, its value and what is allowed; the command
    line prints it as ``grainflow: error: MESSAGE`` and exits with status 2.
    """


class OutputError(RuntimeError):
    """Writing an output failed after the work was done; the message says which outputs were
    written and which were not."""
