"""Bed tools: rain grains into a box, settle them to rest, save/load a bed, bed diagnostics."""
from __future__ import annotations

import numpy as np
import xarray as xr

from discrete.simulation import Simulation

from .output import write_snapshot
from .state import Particles


def rain_positions(radii, box_lo, box_hi, z_start, *, rng, gap=0.1) -> np.ndarray:
    """Loose non-overlapping start positions for pouring: a square lattice of spacing
    ``(1 + gap) d_max`` filled layer by layer upwards from ``z_start`` (the lowest centre),
    with random jitter inside the gaps and the grains in random order."""
    r = np.asarray(radii, float)
    n = len(r)
    s = 2.0 * r.max() * (1.0 + gap)
    lo, hi = np.asarray(box_lo, float), np.asarray(box_hi, float)
    nx = int((hi[0] - lo[0]) // s)
    ny = int((hi[1] - lo[1]) // s)
    if nx < 1 or ny < 1:
        raise ValueError(f"box {lo}..{hi} is narrower than one lattice spacing {s!r} m")
    k = np.arange(n)
    layer, rest = np.divmod(k, nx * ny)
    iy, ix = np.divmod(rest, nx)
    pos = np.stack([lo[0] + (ix + 0.5) * (hi[0] - lo[0]) / nx, lo[1] + (iy + 0.5) * (hi[1] - lo[1]) / ny,
                    z_start + layer * s], 1)
    jitter = np.empty((n, 3))
    jitter[:, :2] = rng.uniform(-1, 1, (n, 2))
    jitter[:, 2] = rng.uniform(-1, 1, n)
    site = rng.permutation(n)  # grain i takes site[i]; its jitter is sized by its own radius
    room = np.maximum(0.5 * s - r, 0.0)[:, None]
    pos = pos[site] + jitter[site] * room * 0.9
    if pos[:, 2].max() + r.max() > hi[2]:
        raise ValueError(f"{n} grains need a box up to z = {pos[:, 2].max() + r.max():.4g} m; box_hi z = {hi[2]}")
    return pos


def floor_layer(rng, lx, ly, d, tries=20000) -> np.ndarray:
    """Centres (``z = 0``) of a rough floor: grains of diameter ``d`` placed by random
    sequential addition on the periodic ``lx x ly`` floor, no two closer than ``d`` (jams
    near an area fraction of 0.55); add them as fixed spheres."""
    if not (lx > 0 and ly > 0 and d > 0):
        raise ValueError(f"floor_layer: lx = {lx!r}, ly = {ly!r}, d = {d!r}: must be > 0")
    pts = np.empty((0, 2))
    box = np.array([lx, ly], float)
    for q in rng.uniform((0, 0), box, size=(int(tries), 2)):
        dx = (pts - q + box / 2) % box - box / 2
        if not len(pts) or np.min((dx ** 2).sum(1)) >= d * d:
            pts = np.vstack([pts, q])
    return np.column_stack([pts, np.zeros(len(pts))])


def settle(model, *, tolerance=1e-7, check_every=200, min_time=0.0, max_time=10.0, progress=False,
           exclude_rattlers=False) -> Simulation:
    """Run until ``KE / (N m g d) < tolerance`` (N mobile grains, m and d their means, g = |g|),
    after ``min_time``; stops at ``max_time`` (then ``sim.stop_reason == 'stop_time'``).

    ``exclude_rattlers``: leave out of ``KE`` the free spheres with fewer than two sphere
    contacts (rattlers: they carry no load; on a flat floor such a grain can roll for seconds,
    since this contact law has no rolling resistance), as long as none of
    them lies higher along ``-g`` than the highest load-bearing sphere (a grain still falling
    onto the bed is not a rattler)."""
    mobile = ~model.immobile
    scale = mobile.sum() * model.mass[mobile].mean() * np.linalg.norm(model.gravity) * 2 * model.radius[mobile].mean()
    sim = Simulation(model, stop_time=model.time + max_time, progress=progress)
    t0 = model.time

    def check(s):
        if s.model.time - t0 >= min_time and settled_energy(s.model, exclude_rattlers) < tolerance * scale:
            s.request_stop("settled")

    sim.add_callback(check, every=check_every, name="settled")
    return sim.run()


def settled_energy(model, exclude_rattlers=False) -> float:
    """The kinetic energy [J] :func:`settle` tests: all bodies', or without the rattlers
    (free spheres with fewer than two sphere contacts, none above the load-bearing ones;
    ``inf`` when a rattler is higher along ``-g`` than every load-bearing sphere)."""
    ke = model.kinetic_energy_per_body()
    if not exclude_rattlers:
        return float(ke.sum())
    loose = model.kind == 0
    rattler = (model.contacts()[0][loose] < 2) & ~model.immobile[loose]
    if not rattler.any():
        return float(ke.sum())
    up = -np.asarray(model.gravity, float) / np.linalg.norm(model.gravity)
    height = model.x[loose] @ up
    bearing = ~rattler
    if not bearing.any() or height[rattler].max() > height[bearing].max():
        return float("inf")
    n_loose = int(loose.sum())
    return float(ke[:n_loose][bearing].sum() + ke[n_loose:].sum())


def save_bed(model, path, *, overwrite=False):
    """Write the bed (a snapshot) to netCDF; reload with :func:`load_bed`."""
    return write_snapshot(model, path, overwrite=overwrite, title="DEM bed")


def load_bed(path, material_names=None, *, keep_velocities=True) -> Particles:
    """Rebuild the spheres of a saved bed (free and fixed spheres; clumps are not restored)."""
    with xr.open_dataset(path) as ds:
        ds = ds.load()
    if (ds["kind"].values == 2).any():
        raise NotImplementedError("load_bed restores sphere beds; this file holds clump members")
    names = material_names or [m.strip() for m in ds.attrs["materials"].split(",")]
    mats = [names[i] for i in ds["material"].values]
    p = Particles()
    fixed = ds["kind"].values == 1
    v = ds["velocity"].values if keep_velocities else None
    w = ds["angular_velocity"].values if keep_velocities else None
    p.add_spheres(ds["position"].values, ds["radius"].values, mats, mass=ds["mass"].values, velocities=v,
                  angular_velocities=w, fixed=fixed)
    return p


def packing_fraction_profile(positions, radii, area, z_edges) -> np.ndarray:
    """Solid fraction per horizontal slab from exact sphere-slab intersection volumes."""
    zc = np.asarray(positions, float)[:, 2][:, None]
    r = np.asarray(radii, float)[:, None]
    e = np.asarray(z_edges, float)[None, :]
    u = np.clip(e - zc, -r, r)

    def prim(u):
        return np.pi * (r * r * u - u ** 3 / 3.0)

    vol = np.diff(prim(u), axis=1).sum(0)
    return vol / (area * np.diff(z_edges))


def bed_surface(z_edges, phi, phi_bulk) -> float:
    """Elevation above the bulk where ``phi`` falls through ``phi_bulk / 2`` (linear interp.)."""
    zc = 0.5 * (np.asarray(z_edges[1:]) + np.asarray(z_edges[:-1]))
    half = 0.5 * phi_bulk
    k = int(np.argmax(phi))
    for i in range(k, len(phi) - 1):
        if phi[i] >= half > phi[i + 1]:
            return float(zc[i] + (half - phi[i]) * (zc[i + 1] - zc[i]) / (phi[i + 1] - phi[i]))
    raise ValueError("phi never falls below phi_bulk / 2 above its maximum")


def coordination_number(model, select=None) -> float:
    """Mean number of sphere-sphere contacts of the selected (default: mobile) spheres."""
    z = model.contacts()[0]
    sel = ~model.immobile if select is None else select
    return float(z[sel].mean())
