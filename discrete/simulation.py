"""One clock for every time-stepping engine (DEM, LBM, DEM-LBM, wheels).

A *model* holds the physics and advances itself by one step; a :class:`Simulation` owns the
clock, the stop limits, the callbacks (progress bar, NaN checks, diagnostics), the output
writers and the checkpoints (after Oceananigans' Model/Simulation split).

The model protocol (duck-typed)::

    model.time        -> float, simulated seconds
    model.iteration   -> int, steps taken
    model.dt          -> float, seconds per step
    model.step()      -> advance one step
    model.advance(n)  -> optional: take up to n steps (at least one), return how many; the
                         loop then hands the model the steps up to its next event (callback,
                         stop, checkpoint; at most ADVANCE_MAX), with results bit-identical
                         to stepping one at a time
    model.get_state() -> dict[str, numpy array or scalar]: everything needed to resume
                         bit-identically (RNG states included)
    model.set_state(state)

Checkpoints are ``.npz`` files written atomically; resuming from one gives results
bit-identical to an uninterrupted run.  A simulation given an ``identity`` (the case, preset
and every parameter of the run) records it in its checkpoints and refuses to resume from a
checkpoint of another run (:class:`CheckpointMismatch`, naming what differs); a file that is
not a checkpoint raises :class:`CheckpointError`.
"""
from __future__ import annotations

import json
import os
import signal
import time as _time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from continuum.dataset import atomic_write

#: most steps a model that can take several at once (``model.advance``) takes per call
ADVANCE_MAX = 64


class SimulationError(RuntimeError):
    """Base class of numerical failures of a discrete run; carries ``diagnostics``."""

    def __init__(self, message: str, **diagnostics: Any):
        super().__init__(message)
        self.diagnostics = diagnostics


class NaNDetected(SimulationError):
    """A field became non-finite."""


@dataclass
class Callback:
    """Call ``func(simulation)`` every ``every`` iterations (and once at the end if ``final``)."""

    func: Callable[["Simulation"], Any]
    every: int = 1
    name: str = ""
    final: bool = False


class CheckpointError(ValueError):
    """A checkpoint that is missing, unreadable, not a grainflow checkpoint, or that does not
    fit the model it is resumed into."""


class CheckpointMismatch(CheckpointError):
    """A checkpoint written by another run (another case, preset or parameter)."""


#: the key of the run identity (a JSON text) in a checkpoint
IDENTITY_KEY = "_run_identity"


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def canonical_identity(identity: Mapping[str, Any]) -> dict[str, Any]:
    """``identity`` as JSON would give it back (tuples become lists, paths strings), so that
    a recorded identity and a new one compare equal when they describe the same run."""
    return json.loads(json.dumps(dict(identity), sort_keys=True, default=_jsonable))


def identity_differences(recorded: Mapping[str, Any], current: Mapping[str, Any]) -> list[str]:
    """``KEY: A in the checkpoint, B now`` for every key whose value differs."""
    a, b = canonical_identity(recorded), canonical_identity(current)
    missing = object()
    out = []
    for key in sorted(set(a) | set(b)):
        va, vb = a.get(key, missing), b.get(key, missing)
        if va != vb:
            out.append(f"{key} = {'(absent)' if va is missing else repr(va)} in the "
                       f"checkpoint, {'(absent)' if vb is missing else repr(vb)} now")
    return out


def save_checkpoint(path: str | os.PathLike, state: dict[str, Any],
                    identity: Mapping[str, Any] | None = None) -> Path:
    """Write ``state`` (arrays and scalars) to ``path`` atomically as an uncompressed ``.npz``
    (with ``identity``, the run's case and parameters, under :data:`IDENTITY_KEY`)."""
    arrays = {k: np.asarray(v) for k, v in state.items()}
    if identity is not None:
        arrays[IDENTITY_KEY] = np.asarray(json.dumps(canonical_identity(identity),
                                                     sort_keys=True))

    def write(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)

    return atomic_write(path, write, overwrite=True, kind="checkpoint")


def load_checkpoint(path: str | os.PathLike,
                    identity: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Read a checkpoint written by :func:`save_checkpoint`; 0-d arrays become scalars.

    With ``identity``, the checkpoint must record the same one (:class:`CheckpointMismatch`
    names the differing keys); a missing or unreadable file raises :class:`CheckpointError`.
    The identity is not part of the returned state.
    """
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {str(path)!r}: no such file")
    try:
        with np.load(path, allow_pickle=False) as data:
            state = {k: (data[k][()] if data[k].ndim == 0 else data[k].copy())
                     for k in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, AttributeError) as exc:
        raise CheckpointError(f"checkpoint {str(path)!r}: not a grainflow checkpoint "
                              f"({type(exc).__name__}: {exc})") from None
    recorded = state.pop(IDENTITY_KEY, None)
    if identity is not None:
        if recorded is None:
            raise CheckpointMismatch(f"checkpoint {str(path)!r} records no run (case, preset, "
                                     "parameters); it cannot be checked against this run")
        try:
            recorded = json.loads(str(recorded))
        except json.JSONDecodeError:
            raise CheckpointError(f"checkpoint {str(path)!r}: its run record is corrupt") \
                from None
        diffs = identity_differences(recorded, identity)
        if diffs:
            raise CheckpointMismatch(f"checkpoint {str(path)!r} is of another run: "
                                     f"{'; '.join(diffs)}")
    return state


@dataclass
class Simulation:
    """Drive ``model`` until a stop limit, calling callbacks and writing checkpoints.

    Parameters
    ----------
    stop_time, stop_iteration, wall_time_limit
        Stop when simulated time, step count or wall seconds reach the limit (any that is set).
    checkpoint_path
        Where checkpoints go; written every ``checkpoint_every_wall`` seconds of wall time
        and/or every ``checkpoint_every`` iterations, at the end, and on SIGINT/SIGTERM.
    identity
        The run's case and parameters (JSON-able values): recorded in every checkpoint and
        required to match on :meth:`resume`.
    progress
        Show a tqdm progress bar with ETA (on ``stop_time`` or ``stop_iteration``).
    """

    model: Any
    stop_time: float | None = None
    stop_iteration: int | None = None
    wall_time_limit: float | None = None
    checkpoint_path: str | os.PathLike | None = None
    checkpoint_every: int | None = None
    checkpoint_every_wall: float | None = None
    progress: bool = False
    callbacks: list[Callback] = field(default_factory=list)
    identity: Mapping[str, Any] | None = None
    wall_time: float = 0.0
    stop_reason: str = ""
    _stop_request: str = field(default="", repr=False)

    def __post_init__(self):
        if self.stop_time is None and self.stop_iteration is None and self.wall_time_limit is None:
            raise ValueError("Simulation needs at least one of stop_time, stop_iteration, "
                             "wall_time_limit")
        for name in ("stop_time", "wall_time_limit", "checkpoint_every_wall"):
            v = getattr(self, name)
            if v is not None and not v > 0:
                raise ValueError(f"{name} = {v!r}: must be > 0")
        for name in ("stop_iteration", "checkpoint_every"):
            v = getattr(self, name)
            if v is not None and (int(v) != v or v < 0):
                raise ValueError(f"{name} = {v!r}: must be a non-negative integer")

    def add_callback(self, func: Callable[["Simulation"], Any], every: int = 1, name: str = "",
                     final: bool = False) -> None:
        if int(every) < 1:
            raise ValueError(f"every = {every!r}: must be >= 1")
        self.callbacks.append(Callback(func, int(every), name or getattr(func, "__name__", ""),
                                       final))

    def request_stop(self, reason: str = "callback") -> None:
        """Ask the loop to stop after the current step (e.g. from a callback: settled)."""
        self._stop_request = reason or "callback"

    # -- checkpoints -------------------------------------------------------------------
    def checkpoint(self, path: str | os.PathLike | None = None) -> Path:
        path = path or self.checkpoint_path
        if path is None:
            raise ValueError("checkpoint_path is not set")
        state = dict(self.model.get_state())
        state["_simulation_wall_time"] = self.wall_time
        return save_checkpoint(path, state, identity=self.identity)

    def resume(self, path: str | os.PathLike) -> None:
        """Restore the model (and the wall-time counter) from a checkpoint of this run."""
        state = load_checkpoint(path, identity=self.identity)
        self.wall_time = float(state.pop("_simulation_wall_time", 0.0))
        try:
            self.model.set_state(state)
        except (KeyError, ValueError, IndexError) as exc:
            raise CheckpointError(f"checkpoint {str(path)!r} does not fit this model "
                                  f"({type(exc).__name__}: {exc})") from None

    # -- the loop ----------------------------------------------------------------------
    def _done(self, wall_start: float) -> str:
        m = self.model
        if self._stop_request:
            reason, self._stop_request = self._stop_request, ""
            return reason
        if self.stop_iteration is not None and m.iteration >= self.stop_iteration:
            return "stop_iteration"
        # half a step of slack so round-off in t += dt does not add an extra step
        if self.stop_time is not None and m.time >= self.stop_time - 0.5 * m.dt:
            return "stop_time"
        if self.wall_time_limit is not None and self.wall_time + (
                _time.perf_counter() - wall_start) >= self.wall_time_limit:
            return "wall_time_limit"
        return ""

    def _chunk(self) -> int:
        """Steps the model may take before the loop must look again: up to the next callback
        iteration, ``stop_iteration``, ``checkpoint_every`` iteration or (conservatively)
        ``stop_time``, and at most :data:`ADVANCE_MAX` (the wall-clock limits, the progress
        bar and signals are looked at between chunks)."""
        m = self.model
        it = m.iteration
        n = ADVANCE_MAX
        for every in [cb.every for cb in self.callbacks] + [self.checkpoint_every or 0]:
            if every:
                n = min(n, every - it % every)
        if self.stop_iteration is not None:
            n = min(n, self.stop_iteration - it)
        if self.stop_time is not None:
            # every step j < n of the chunk starts before stop_time - dt/2, where the
            # one-at-a-time loop would still take it
            n = min(n, int((self.stop_time - 0.5 * m.dt - m.time) / m.dt))
        return max(n, 1)

    def _progress_bar(self):
        if not self.progress:
            return None
        from tqdm import tqdm
        m = self.model
        if self.stop_iteration is not None:
            return tqdm(total=self.stop_iteration, initial=m.iteration, unit="step")
        if self.stop_time is not None:
            total = max(int(round((self.stop_time - m.time) / m.dt)), 0)
            return tqdm(total=m.iteration + total, initial=m.iteration, unit="step")
        return tqdm(unit="step")

    def run(self, resume: str | os.PathLike | None = None) -> "Simulation":
        if resume is not None:
            self.resume(resume)
        bar = self._progress_bar()
        interrupted: list[int] = []

        def _on_signal(signum, frame):
            interrupted.append(signum)

        old = {}
        if self.checkpoint_path is not None:
            for sig in (signal.SIGINT, signal.SIGTERM):
                try:
                    old[sig] = signal.signal(sig, _on_signal)
                except ValueError:  # not in the main thread
                    pass
        advance = getattr(self.model, "advance", None)
        wall_start = _time.perf_counter()
        last_ckpt = wall_start
        try:
            while not (reason := self._done(wall_start)):
                it0 = self.model.iteration
                if advance is None:
                    self.model.step()
                else:
                    advance(self._chunk())
                it = self.model.iteration
                for cb in self.callbacks:
                    if it % cb.every == 0:
                        cb.func(self)
                if bar is not None:
                    bar.update(it - it0)
                if self.checkpoint_path is not None:
                    now = _time.perf_counter()
                    if (self.checkpoint_every and it % self.checkpoint_every == 0) or (
                            self.checkpoint_every_wall and now - last_ckpt >= self.checkpoint_every_wall):
                        self._accumulate(wall_start)
                        wall_start = last_ckpt = _time.perf_counter()
                        self.checkpoint()
                if interrupted:
                    reason = "signal"
                    break
            self.stop_reason = reason
            for cb in self.callbacks:
                if cb.final:
                    cb.func(self)
        finally:
            self._accumulate(wall_start)
            if self.checkpoint_path is not None:
                self.checkpoint()
            for sig, handler in old.items():
                signal.signal(sig, handler)
            if bar is not None:
                bar.close()
        if interrupted:
            raise KeyboardInterrupt(f"run interrupted by signal {interrupted[0]}; "
                                    f"checkpoint written to {self.checkpoint_path}")
        return self

    def _accumulate(self, wall_start: float) -> None:
        self.wall_time += _time.perf_counter() - wall_start


def nan_check(*names: str) -> Callable[[Simulation], None]:
    """A callback raising :class:`NaNDetected` when any named model array is non-finite."""

    def check(sim: Simulation) -> None:
        for name in names:
            arr = getattr(sim.model, name)
            if not np.all(np.isfinite(arr)):
                bad = np.argwhere(~np.isfinite(arr))
                raise NaNDetected(f"non-finite values in {name!r} at iteration "
                                  f"{sim.model.iteration}", field=name,
                                  iteration=sim.model.iteration, first_index=tuple(bad[0]),
                                  count=len(bad))

    check.__name__ = "nan_check"
    return check
