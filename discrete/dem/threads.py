"""The threads' share of a DEM step: which ranks each thread takes, and the per-thread
buffers the threaded kernels write.

Thread ``t`` takes the contiguous ranks ``bounds[t]:bounds[t+1]`` in every phase of a step
(pair pass, closing pass, first half kick), so it writes only rows it owns.  One thread
(serial runs, small systems: :func:`discrete.dem._jit.use_threads`) takes every rank.  On
threads the split balances the fused step's modelled work
(:func:`discrete.dem.balance.balanced_bounds`) against the threads' measured speeds
(:class:`discrete.dem.balance.ThreadBalance`); the results do not depend on it
(:mod:`discrete.dem.mirror`).  The buffers and the split are made again after every
neighbour rebuild and when the thread count changes.
"""
from __future__ import annotations

import numba
import numpy as np

from ._jit import use_threads
from .balance import ThreadBalance, thread_work
from .mirror import mirror_lists
from .neighbours import chunk_blocks, chunk_bounds


class ThreadSplit:
    """The split of a model's ranks between threads and the threads' buffers.

    Made by :meth:`prepare` (index the arrays with the thread):

    ``threads``
        the thread count they are for (-1: none yet, or out of date);
    ``balance``
        the :class:`~discrete.dem.balance.ThreadBalance` of the threaded runs (None before
        the first; one set by hand is kept while its thread count is used);
    ``bounds``, ``blocks``
        thread ``t``'s ranks ``bounds[t]:bounds[t+1]`` and the blocks of rows its pair pass
        writes (:func:`discrete.dem.neighbours.chunk_blocks`);
    ``fbuf``, ``tbuf``
        the pair forces and torques each thread sums, ``(threads, n, 3)`` by rank (each
        thread clears the blocks it writes in the pair pass);
    ``worst``, ``wmaxs``, ``moved``
        per thread the largest pair overlap ``(ratio, s, p)``, wall overlap and squared
        displacement since the neighbour build;
    ``Pw``
        the packed records the fused step writes (:mod:`discrete.dem.fused`);
    ``mstart``, ``mk``, ``mrow``, ``hm``
        the cross entries each thread mirrors (:func:`discrete.dem.mirror.mirror_lists`)
        and their tangential histories;
    ``cycles``, ``work``
        each thread's measured cycles since the balance last looked, and its modelled work
        (:func:`discrete.dem.balance.thread_work`; None on one thread).
    """

    def __init__(self):
        self.threads = -1
        self.balance: ThreadBalance | None = None

    def invalidate(self) -> None:
        """The neighbour list changed: split and allocate again before the next threaded pass."""
        self.threads = -1

    def prepare(self, P: np.ndarray, start: np.ndarray, nbr: np.ndarray, threads: int | None = None) -> bool:
        """The buffers and the split for the packed records ``P`` and the list ``start, nbr``
        on ``threads`` threads (numba's count by default), made again only when out of date;
        returns whether the threaded kernels run."""
        threads = numba.get_num_threads() if threads is None else threads
        par = use_threads(P.shape[0], threads)
        nt = threads if par else 1
        if nt != self.threads:
            self.threads = nt
            n = P.shape[0]
            if nt > 1 and (self.balance is None or self.balance.threads != nt):
                self.balance = ThreadBalance(threads=nt)
            self.moved = np.zeros(nt)
            self.fbuf = np.zeros((nt, n, 3))
            self.tbuf = np.zeros((nt, n, 3))
            self.worst = np.zeros((nt, 3))
            self.wmaxs = np.zeros(nt)
            self.Pw = np.empty_like(P)
            self.use(start, nbr, self.balance.bounds(start, nbr) if nt > 1 else chunk_bounds(start, nt))
        return par

    def use(self, start: np.ndarray, nbr: np.ndarray, bounds: np.ndarray) -> None:
        """Give the threads the rank ranges ``bounds`` of the list ``start, nbr``."""
        self.bounds = bounds
        self.blocks = chunk_blocks(start, nbr, bounds)
        self.mstart, self.mk, self.mrow = mirror_lists(start, nbr, bounds)
        self.hm = np.zeros((len(self.mk), 3))
        self.cycles = np.zeros(len(bounds) - 1)
        self.work = None
        if len(bounds) > 2:
            self.work = thread_work(start, nbr, bounds)
            self.balance.restart_window()

    def rebalance(self, steps: int, start: np.ndarray, nbr: np.ndarray) -> None:
        """After ``steps`` timed fused steps: move the split when the threads' speeds ask."""
        new = self.balance.record(steps, start, nbr, self.bounds, self.work, self.cycles)
        if new is not None:
            self.use(start, nbr, new)
