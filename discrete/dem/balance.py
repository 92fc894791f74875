"""Splitting the fused step's ranks between threads: by modelled work, and by measured speed
(LAMMPS's ``balance ... weight time`` idea, for threads).

:func:`balanced_bounds` gives each thread the same modelled work (:func:`rank_work`: its own
list entries, the cross entries it evaluates again, :mod:`discrete.dem.mirror`, and its
closing pass).  On a shared machine the threads do not run at the same speed: on two cores
shared with other work, in a fused run of the 2884-grain bed, one thread's share took
8-17 % longer than the other's for whole runs of several seconds, now the one thread and
now the other, and for a few hundred steps at a time up to 60 % longer (per-thread cycle
counts); every step then waits for the slower thread.  :class:`ThreadBalance` keeps a
smoothed speed per thread (modelled work per measured cycle, from
:func:`discrete.dem.fused.fused_step`'s ``cycles``) and moves the split when the speeds
predict an imbalance above ``tolerance``.  The split changes only which thread computes
what: a fused step sums every force in the serial order, so the results are the same bit for
bit whatever the split (``tests/discrete/dem/test_fused.py``).  The model's split and
buffers are kept by :class:`discrete.dem.threads.ThreadSplit`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .mirror import mirror_lists


def rank_work(start, nbr, bounds, sphere_weight: float = 1.0) -> np.ndarray:
    """Each rank's work in a fused step split at ``bounds``: its own list entries, the cross
    entries it receives (evaluated again by its thread) and ``sphere_weight`` entries for
    its closing pass (on the 2884-grain bed the pair pass took 17 ns per list entry and the
    closing pass 15 ns per sphere on one thread: about one entry each)."""
    n = start.shape[0] - 1
    mstart, mk, mrow = mirror_lists(start, nbr, bounds)
    return np.diff(start).astype(float) + sphere_weight + np.bincount(nbr[mk], minlength=n)


def thread_work(start, nbr, bounds, sphere_weight: float = 1.0) -> np.ndarray:
    """Each thread's :func:`rank_work` summed over its ranks."""
    c = np.concatenate([[0.0], np.cumsum(rank_work(start, nbr, bounds, sphere_weight))])
    return np.diff(c[bounds])


def balanced_bounds(start, nbr, nchunks: int, sphere_weight: float = 1.0, sweeps: int = 3,
                    shares=None) -> np.ndarray:
    """Contiguous rank ranges whose :func:`rank_work` is in proportion to ``shares`` (equal
    by default; :class:`ThreadBalance` gives a faster thread more).  The received
    count depends on the split, so the split is refined ``sweeps`` times."""
    n = start.shape[0] - 1
    f = np.full(nchunks, 1.0 / nchunks) if shares is None else np.asarray(shares, float) / np.sum(shares)
    bounds = (np.concatenate([[0.0], np.cumsum(f)]) * n).round().astype(np.int64)
    bounds[-1] = n
    for _ in range(sweeps):
        c = np.concatenate([[0.0], np.cumsum(rank_work(start, nbr, bounds, sphere_weight))])
        inner = np.searchsorted(c, np.cumsum(f)[:-1] * c[-1], side="left")
        new = np.concatenate([[0], np.clip(inner, 0, n), [n]]).astype(np.int64)
        if np.array_equal(new, bounds):
            break
        bounds = new
    return bounds


@dataclass(kw_only=True)
class ThreadBalance:
    """Per-thread speeds and the split they ask for.

    ``window``: steps between two looks at the speeds (the compiled loop returns to Python
    this often); ``smoothing``: the weight of the newest window in the speeds (0-1];
    ``tolerance``: the predicted relative excess of the slowest thread over the mean that
    moves the split."""

    threads: int
    window: int = 200
    smoothing: float = 0.5
    tolerance: float = 0.03
    speeds: np.ndarray = field(init=False)
    moves: int = field(init=False, default=0)
    _steps: int = field(init=False, default=0)

    def __post_init__(self):
        if self.threads < 1:
            raise ValueError(f"threads = {self.threads}: must be at least 1")
        if self.window < 1:
            raise ValueError(f"window = {self.window}: must be at least 1 step")
        if not 0.0 < self.smoothing <= 1.0:
            raise ValueError(f"smoothing = {self.smoothing}: must lie in (0, 1]")
        if self.tolerance < 0.0:
            raise ValueError(f"tolerance = {self.tolerance}: must be >= 0")
        self.speeds = np.ones(self.threads)

    def bounds(self, start, nbr) -> np.ndarray:
        """The split of the current list for the current speeds."""
        return balanced_bounds(start, nbr, self.threads, shares=self.speeds)

    def restart_window(self) -> None:
        """A new split: the steps counted so far were timed on the old one."""
        self._steps = 0

    def record(self, steps: int, start, nbr, bounds, work, cycles) -> np.ndarray | None:
        """``steps`` more steps whose cycles ``cycles`` has summed: once a ``window`` is full,
        :meth:`observe` it and clear ``cycles``; returns a new split or None."""
        self._steps += steps
        if self._steps < self.window:
            return None
        self._steps = 0
        new = self.observe(start, nbr, bounds, work, cycles)
        cycles[:] = 0.0
        return new

    def observe(self, start, nbr, bounds, work, cycles) -> np.ndarray | None:
        """Take one window's per-thread ``cycles`` for the split ``bounds`` with the modelled
        ``work`` per thread (:func:`thread_work`); returns a new split
        when the speeds call for one, else None."""
        if np.any(cycles <= 0):
            return None
        speed = work / cycles
        self.speeds = (1.0 - self.smoothing) * self.speeds + self.smoothing * speed / speed.mean()
        self.speeds /= self.speeds.mean()
        predicted = work / self.speeds
        if predicted.max() <= (1.0 + self.tolerance) * predicted.mean():
            return None
        new = self.bounds(start, nbr)
        if np.array_equal(new, bounds):
            return None
        self.moves += 1
        return new
