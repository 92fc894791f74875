"""Bed-normal bins and the exact overlaps of spheres, segments and lattice cells with them.

Horizontal directions are periodic, so a bin is the slab ``edges[k] <= z < edges[k+1]``
spanning the whole box and only bed-normal coordinates matter.  Overlaps are returned in a
sparse triplet form (:class:`Overlaps`: item, bin, amount) so that a sphere touches only the
few bins it crosses; profile sums are ``np.bincount(bin, weights)``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from continuum.validate import positive


def as_array(name: str, value, shape: tuple | None = None, *, ndim: int | None = None) -> np.ndarray:
    """``value`` as a finite float array, checking its shape (``-1`` entries are free)."""
    a = np.asarray(value, dtype=float)
    if ndim is not None and a.ndim != ndim:
        raise ValueError(f"{name}: shape {a.shape}, must have {ndim} dimension(s)")
    if shape is not None:
        if a.ndim != len(shape) or any(s != -1 and s != n for s, n in zip(shape, a.shape)):
            want = "(" + ", ".join("any" if s == -1 else str(s) for s in shape) + ")"
            raise ValueError(f"{name}: shape {a.shape}, must be {want}")
    if not np.all(np.isfinite(a)):
        bad = np.flatnonzero(~np.isfinite(a.ravel()))[0]
        raise ValueError(f"{name}: entry {bad} is {float(a.ravel()[bad])!r}, must be finite")
    return a


@dataclass(frozen=True)
class Bins:
    """Bin edges along the bed normal [m], strictly increasing, at least one bin."""

    edges: np.ndarray

    def __post_init__(self):
        e = as_array("edges", self.edges, ndim=1).copy()
        if e.size < 2:
            raise ValueError(f"edges: {e.size} value(s), need at least 2 (one bin)")
        steps = np.diff(e)
        if not np.all(steps > 0):
            k = int(np.flatnonzero(steps <= 0)[0])
            raise ValueError(f"edges: must be strictly increasing (edges[{k}] = {float(e[k])!r}, "
                             f"edges[{k + 1}] = {float(e[k + 1])!r})")
        e.setflags(write=False)
        object.__setattr__(self, "edges", e)

    @classmethod
    def uniform(cls, z_min: float, z_max: float, width: float) -> "Bins":
        """Bins of ``width`` from ``z_min`` up to the first multiple of ``width`` at or above
        ``z_max`` (a relative excess below 1e-9 of a width is taken as an exact multiple)."""
        positive("width", width)
        if not (math.isfinite(z_min) and math.isfinite(z_max)) or not z_max > z_min:
            raise ValueError(f"z_max = {z_max!r}: must be finite and > z_min = {z_min!r}")
        n = max(1, math.ceil((z_max - z_min) / width - 1e-9))
        return cls(z_min + width * np.arange(n + 1))

    @property
    def n(self) -> int:
        return self.edges.size - 1

    @property
    def centres(self) -> np.ndarray:
        return 0.5 * (self.edges[1:] + self.edges[:-1])

    @property
    def widths(self) -> np.ndarray:
        return np.diff(self.edges)

    def sum(self, ov: "Overlaps", weights: np.ndarray) -> np.ndarray:
        """Per-bin sum of ``weights`` given per overlap entry (trailing dims allowed)."""
        w = np.asarray(weights, float)
        if w.ndim == 1:
            return np.bincount(ov.bin, weights=w, minlength=self.n)
        flat = w.reshape(w.shape[0], int(np.prod(w.shape[1:])))   # also with no entries
        out = np.stack([np.bincount(ov.bin, weights=flat[:, k], minlength=self.n)
                        for k in range(flat.shape[1])], axis=-1)
        return out.reshape((self.n,) + w.shape[1:])


@dataclass(frozen=True)
class Overlaps:
    """Sparse overlaps: entry ``k`` says item ``item[k]`` has ``amount[k]`` in bin ``bin[k]``."""

    item: np.ndarray
    bin: np.ndarray
    amount: np.ndarray


def _candidates(lo: np.ndarray, hi: np.ndarray, edges: np.ndarray):
    """Pairs (item, bin) of every bin that the closed interval ``[lo, hi]`` may touch."""
    m = edges.size - 1
    first = np.clip(np.searchsorted(edges, lo, side="right") - 1, 0, m - 1)
    last = np.clip(np.searchsorted(edges, hi, side="left") - 1, 0, m - 1)
    count = np.where((hi < edges[0]) | (lo > edges[-1]), 0, last - first + 1)
    if count.size == 0 or count.max() <= 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    count = np.maximum(count, 0)
    item = np.repeat(np.arange(lo.size), count)
    offset = np.arange(item.size) - np.repeat(np.cumsum(count) - count, count)
    return item, first[item] + offset


def cap_volume(radius, height):
    """Volume of a spherical cap of ``height`` ``h`` in ``[0, 2r]``: ``pi h^2 (3 r - h) / 3``."""
    r = np.asarray(radius, float)
    h = np.asarray(height, float)
    return np.pi * h * h * (3.0 * r - h) / 3.0


def sphere_slab_overlaps(centre: np.ndarray, radius: np.ndarray, bins: Bins) -> Overlaps:
    """Exact volumes of the spheres (bed-normal centre, radius) inside each bin [m3].

    The part of a sphere below a plane ``z`` is the cap of height
    ``h = clip(z - (z_c - r), 0, 2 r)``, ``V_cap = pi h^2 (3 r - h) / 3``; the part in
    ``[z_lo, z_hi)`` is ``V_cap(h(z_hi)) - V_cap(h(z_lo))``, evaluated in the equivalent
    factored form ``pi (s_1 - s_0) (r^2 - (s_0^2 + s_0 s_1 + s_1^2) / 3)`` with
    ``s = clip(z - z_c, -r, r)`` (no cancellation between two nearly equal caps).  Parts outside ``[edges[0], edges[-1]]`` are not
    binned.  Overlaps below ``1e-20 V_i`` (the round-off sliver of a sphere tangent to an
    edge) are dropped, so a bin that a sphere only touches holds none of it.
    """
    zc = as_array("centre", centre, ndim=1)
    r = as_array("radius", radius, (zc.size,))
    if np.any(r <= 0):
        k = int(np.flatnonzero(r <= 0)[0])
        raise ValueError(f"radius: radius[{k}] = {float(r[k])!r}, must be > 0")
    item, b = _candidates(zc - r, zc + r, bins.edges)
    e = bins.edges
    rr = r[item]
    s0 = np.clip(e[b] - zc[item], -rr, rr)
    s1 = np.clip(e[b + 1] - zc[item], -rr, rr)
    # V_cap(r + s1) - V_cap(r + s0) = pi [r^2 s - s^3/3]_s0^s1, factored so that a thin
    # slice keeps its relative precision and a slice beyond the sphere is exactly zero
    vol = np.pi * (s1 - s0) * (rr * rr - (s0 * s0 + s0 * s1 + s1 * s1) / 3.0)
    # round-off slivers of a sphere tangent to an edge (below 1e-20 of its volume) are none
    keep = vol > 1e-20 * (4.0 / 3.0 * np.pi * rr ** 3)
    return Overlaps(item[keep], b[keep], vol[keep])


def segment_overlaps(start: np.ndarray, extent: np.ndarray, bins: Bins) -> Overlaps:
    """Fraction of each bed-normal segment ``[start, start + extent]`` inside each bin.

    A segment of zero bed-normal extent is given whole to the bin ``edges[k] <= z <
    edges[k+1]`` holding it (nothing if it lies outside the bins).
    """
    z0 = as_array("start", start, ndim=1)
    dz = as_array("extent", extent, (z0.size,))
    lo, hi = np.minimum(z0, z0 + dz), np.maximum(z0, z0 + dz)
    flat = hi == lo
    item, b = _candidates(lo, hi, bins.edges)
    e = bins.edges
    length = np.minimum(hi[item], e[b + 1]) - np.maximum(lo[item], e[b])
    frac = np.where(flat[item], 0.0, length / np.where(flat[item], 1.0, hi[item] - lo[item]))
    keep = (frac > 0) & ~flat[item]
    # flat segments: the half-open bin holding the point
    fi = np.flatnonzero(flat)
    fb = np.searchsorted(e, lo[fi], side="right") - 1
    inside = (fb >= 0) & (fb < bins.n)
    return Overlaps(np.concatenate([item[keep], fi[inside]]),
                    np.concatenate([b[keep], fb[inside]]),
                    np.concatenate([frac[keep], np.ones(int(inside.sum()))]))
