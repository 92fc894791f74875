"""Statistics of a sampled time series over a run's averaging window (the ``q*`` series of a
transport run, say): the window's samples, the standard error of their mean by batch means,
and a steadiness indicator.  Pure functions of arrays and of the window attributes that
:meth:`~discrete.homogenise.ProfileAccumulator.dataset` writes."""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

#: batch means for the standard error of a window mean
BLOCKS = 4


def window_values(ds: xr.Dataset, name: str = "q_star") -> np.ndarray:
    """The samples of ``ds[name]`` (against ``time``) inside the averaging window
    ``[averaging_window_start, averaging_window_end]``."""
    t = ds["time"].values
    ok = (t >= float(ds.attrs["averaging_window_start"])) & \
         (t <= float(ds.attrs["averaging_window_end"]))
    return ds[name].values[ok]


def batch_means_error(q, blocks: int = BLOCKS) -> float:
    """Standard error of the mean of the (correlated) series ``q`` by batch means: the
    series is cut into ``blocks`` consecutive blocks of equal length (the first samples
    that do not fill one are dropped) and the error is ``std(block means) / sqrt(blocks)``
    (``ddof = 1``).  Successive samples of a run are correlated over many samples, so
    ``std(q) / sqrt(n)`` would understate it."""
    q = np.asarray(q, float)
    if int(blocks) != blocks or blocks < 2:
        raise ValueError(f"blocks = {blocks!r}: must be an integer >= 2")
    n = q.size // blocks
    if n < 1:
        raise ValueError(f"{q.size} samples: need at least blocks = {blocks}")
    means = q[q.size - n * blocks:].reshape(blocks, n).mean(axis=1)
    return float(np.std(means, ddof=1) / math.sqrt(blocks))


def half_difference(q) -> float:
    """(mean of the second half of ``q`` - mean of its first half) / the mean (NaN for
    fewer than two samples or a zero mean)."""
    q = np.asarray(q, float)
    h = q.size // 2
    if h < 1 or q.mean() == 0:
        return float("nan")
    return float((q[q.size - h:].mean() - q[:h].mean()) / abs(q.mean()))
