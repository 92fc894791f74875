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


def integrated_autocorrelation_time(q, dt: float, c: float = 5.0) -> float:
    """Integrated autocorrelation time ``dt (1/2 + sum_k rho_k)`` of the series ``q``
    sampled every ``dt`` (s), with Sokal's automatic window: the sum runs to the first lag
    ``M >= c tau(M)`` (Sokal 1997, "Monte Carlo methods in statistical mechanics", eq. 3.19).
    The variance of a window mean of length ``T >> tau`` is ``2 tau var(q) / T``.  A series
    shorter than a few ``tau`` underestimates it (its slow excursions are not sampled)."""
    q = np.asarray(q, float)
    if not dt > 0 or not math.isfinite(dt):
        raise ValueError(f"dt = {dt!r}: must be a positive number of seconds")
    if not c >= 1:
        raise ValueError(f"c = {c!r}: the window factor must be >= 1 (Sokal: 4-10)")
    if q.size < 8 or not np.all(np.isfinite(q)):
        raise ValueError(f"q: {q.size} samples, all finite needed, at least 8")
    x = q - q.mean()
    if not np.any(x):
        raise ValueError("q is constant: no autocorrelation time")
    f = np.fft.rfft(x, 2 * x.size)
    acf = np.fft.irfft(f * np.conj(f))[:x.size]
    rho = acf / acf[0]
    tau = 0.5 + np.cumsum(rho[1:])           # tau(M) for M = 1, 2, ...
    m = np.arange(1, x.size)
    stop = np.flatnonzero(m >= c * tau)
    return float(dt * tau[stop[0] if stop.size else -1])


def window_for_error(q, dt: float, relative_error: float) -> float:
    """Window length (s) whose mean of ``q`` has the standard error ``relative_error``
    times the mean: ``2 tau var(q) / (relative_error mean)^2`` with ``tau`` from
    :func:`integrated_autocorrelation_time` (the series' own statistics, so it is only as
    good as the series is long)."""
    if not 0 < relative_error < 1:
        raise ValueError(f"relative_error = {relative_error!r}: must lie in (0, 1)")
    q = np.asarray(q, float)
    tau = integrated_autocorrelation_time(q, dt)
    mean = q.mean()
    if mean == 0:
        raise ValueError("q has zero mean: a relative error is undefined")
    return float(2.0 * tau * q.var() / (relative_error * mean) ** 2)
