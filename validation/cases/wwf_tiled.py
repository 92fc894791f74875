"""A wide wall-free run started from a tiled copy of a smaller run's state (the override
``initial_state = CHECKPOINT`` of :mod:`validation.cases.wwf_bedload`).

A larger box started from the log law, or from a developed mean profile alone, spends seconds
in a transient: the first overstresses its bed, the second, with no turbulence, under-stresses
it (docs/wwf_bedload.md).  Tiling a run that is already in momentum balance
``kx`` times along the flow and ``ky`` times across it gives the larger box the developed
mean profile *and* developed turbulence at once: the grains (positions, velocities, spins,
contact and hydrodynamic loads) and the fluid populations are copied into every tile; the
tangential contact histories (grain pairs and grain-wall) are carried over pair by pair
(:func:`tiled_history`), and so is the grains' last mapping on the lattice (which nodes
they covered, the coupler's impulses), so the first step takes the cover/uncover impulse
as the source's next one would.  A 1 x 1 tiling is the source continued, to round-off.  The copies are identical at first; the perturbation override,
when non-zero, adds its random velocity field to the tiled fluid (equilibrium difference at
each node, mass unchanged) so that they decorrelate from the start instead of from round-off.

The source must be a checkpoint of a WWF run of the same case, group and ``tau*`` on the same
lattice spacing and time step (checked: same column height, an integer number of tiles in
each direction, the same bed surface, the same DEM step).  The tiled *poured* bed of the
source is the new run's bed, so the column height and the lattice follow from it as they did
for the source.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from discrete.lbm.lattice import C, equilibrium
from discrete.simulation import load_checkpoint

from .wwf_initial import check_source_file


def check_state_source(value) -> None:
    """``initial_state`` must be None or the path of an existing checkpoint (``.npz``)."""
    check_source_file("initial_state", value, "WWF checkpoint (.npz)")


def _box_tiles(st, lx, ly, n_grains):
    """The tile counts ``(kx, ky)`` that fit the source into a box ``lx x ly`` [m] of
    ``n_grains`` free grains: an integer ratio of the grain counts, and the source's poured
    bed inside one tile."""
    n_src = len(np.asarray(st["run_setup_x"]))
    if n_src == 0 or n_grains % n_src:
        raise ValueError(f"initial_state: n_grains = {n_grains} is not a whole multiple of the "
                         f"source's {n_src} grains")
    k = n_grains // n_src
    x = np.asarray(st["run_setup_x"], float)
    fits = [(kx, k // kx) for kx in range(1, k + 1) if k % kx == 0
            and x[:, 0].max() < lx / kx and x[:, 1].max() < ly / (k // kx)
            and x[:, :2].min() >= 0.0]
    if len(fits) != 1:
        raise ValueError(f"initial_state: the source bed tiles the {lx:.4g} m x {ly:.4g} m box "
                         f"in {len(fits)} ways {fits} (need exactly one)")
    return fits[0]


def tiled_bed(path, lx, ly, n_grains) -> tuple[dict, tuple[int, int], dict]:
    """The source's poured bed copied into ``kx x ky`` tiles (tile-major order, then the floor
    grains likewise), in the form :func:`wwf_bedload.build` takes as ``bed``; the tile counts;
    the source's checkpoint state (for :func:`apply_state`)."""
    st = load_checkpoint(path)
    kx, ky = _box_tiles(st, lx, ly, n_grains)
    lt = np.array([lx / kx, ly / ky, 0.0])

    def tile(a):
        a = np.asarray(a, float).reshape(-1, 3)
        return np.concatenate([a + lt * (i, j, 0) for i in range(kx) for j in range(ky)])

    bed = {"x": tile(st["run_setup_x"]),
           "radius": np.tile(np.asarray(st["run_setup_radius"], float), kx * ky),
           "floor_x": tile(st.get("run_setup_floor_x", np.zeros((0, 3)))),
           "pour_time": float(st["run_setup_pour_time"]),
           "pour_wall_time": float(st["run_setup_pour_wall_time"]),
           "pour_stop": f"tiled {kx} x {ky} from {Path(path).resolve()}"}
    return bed, (kx, ky), st


def _tile_spheres(a, n_free, tiles, offset=None):
    """Per-sphere rows of the source (free grains, then fixed floor grains) copied into every
    tile in the order :func:`tiled_bed` gives; ``offset(k)`` is added to tile ``k``'s rows."""
    a = np.asarray(a, float)
    k = range(tiles)
    add = offset or (lambda i: 0.0)
    return np.concatenate([a[:n_free] + add(i) for i in k] + [a[n_free:] + add(i) for i in k])


def apply_state(run_, st, path, tiles, perturbation=None) -> dict:
    """Put the tiled state ``st`` (checkpoint ``path``, as :func:`tiled_bed` returns it) into
    the freshly built :class:`~discrete.coupling.sampled_run.SampledRun` ``run_`` (tile counts
    ``tiles``); ``perturbation``: an SI velocity field ``(3,) + shape`` added to the fluid, or
    None.  Returns provenance (the source's time and iteration)."""
    kx, ky = tiles
    cpl = run_.coupled
    dem, lbm = cpl.dem, cpl.lbm
    n_src = len(np.asarray(st["run_setup_x"]))
    n_tot = len(np.asarray(st["dem_x"]))
    shape = tuple(int(v) for v in lbm.array_shape)
    src_shape = (19, shape[0] // kx, shape[1] // ky, shape[2])
    f = np.asarray(st["lbm_f"], float)
    if shape[0] % kx or shape[1] % ky or f.size != math.prod(src_shape):
        raise ValueError(f"initial_state = {path!r}: its lattice ({f.size // 19} nodes) does "
                         f"not tile the new one {shape} by {kx} x {ky} (a different tau*, "
                         "depth or d/dx?)")
    dt_src = float(st["dem_time"]) / max(int(st["dem_iteration"]), 1)
    if int(st["dem_iteration"]) and not math.isclose(dt_src, dem.params.dt, rel_tol=1e-9):
        raise ValueError(f"initial_state = {path!r}: DEM step {dt_src:.6g} s != the new run's "
                         f"{dem.params.dt:.6g} s (a different tau*, u_ref or travel?)")
    zb_src = float(st["run_setup_bed_surface_settled"])
    if not math.isclose(zb_src, run_.setup["bed_surface_settled"], rel_tol=1e-9, abs_tol=1e-12):
        raise ValueError(f"initial_state = {path!r}: settled bed surface {zb_src!r} m != the "
                         f"tiled bed's {run_.setup['bed_surface_settled']!r} m")
    # -- grains ------------------------------------------------------------------------
    lo, length = np.asarray(dem.params.box_lo), np.asarray(dem.params.box_length)
    lt = np.array([length[0] / kx, length[1] / ky, 0.0])
    x = np.asarray(st["dem_x"], float).copy()
    x[:, :2] = lo[:2] + np.mod(x[:, :2] - lo[:2], lt[:2])       # into the source's box
    ij = [(i, j) for i in range(kx) for j in range(ky)]
    state = dem.get_state()
    state["x"] = _tile_spheres(x, n_src, kx * ky, lambda k: lt * (*ij[k], 0))
    for key in ("v", "w", "f", "tq", "external_force", "external_torque"):
        state[key] = _tile_spheres(st[f"dem_{key}"], n_src, kx * ky)
    state["x_build"] = state["x"].copy()
    state["hist"] = np.zeros_like(np.asarray(state["hist"], float))
    state["wall_hist"] = _tile_spheres(st["dem_wall_hist"], n_src, kx * ky)
    if n_tot * kx * ky != len(state["x"]) or len(state["x"]) != len(dem.x):
        raise ValueError(f"initial_state = {path!r}: {n_tot} source spheres do not tile the "
                         f"new run's {len(dem.x)}")
    dem.set_state(state)
    dem._rebuild()
    dem.hist = tiled_history(st, dem.start, dem.nbr, dem.order, n_src, kx * ky)
    for key in ("hydro_force", "hydro_torque", "prev_force", "prev_torque"):
        setattr(cpl, key, _tile_spheres(st[f"cpl_{key}"], n_src, kx * ky))
    # -- fluid -------------------------------------------------------------------------
    f_src = f.reshape(src_shape)    # (checkpoints hold the logical f_i^c, LBMModel.get_state)
    f_new = np.tile(f_src, (1, kx, ky, 1))
    if perturbation is not None and np.any(perturbation):
        f_new = _perturbed(f_new, lbm, perturbation)
    lbm.f = f_new
    _carry_mapping(cpl, st, src_shape[1:], tiles, n_src, n_tot)
    return {"source_time": float(st["dem_time"]), "source_iteration": int(st["iteration"]),
            "tiles": (kx, ky)}


def _carry_mapping(cpl, st, src_shape, tiles, n_free, n_total) -> None:
    """The source's last mapping of the grains on the lattice, tiled: which node each sphere
    covered (owner ids moved to each tile's copies) and the coupler's per-sphere impulse and
    reference, so the first step takes the cover/uncover impulse of the grains' motion as
    the source's next step would (without it the tiny bed's 1 x 1 restart differed from the
    continued source by 0.2-0.7 % of the flow's change over 12 steps)."""
    kx, ky = tiles
    lbm = cpl.lbm
    n_fixed = n_total - n_free
    o_src = np.asarray(st["lbm_owner"]).reshape(src_shape)
    owner = np.empty(tuple(lbm.array_shape), dtype=lbm.owner.dtype)
    nx, ny = src_shape[0], src_shape[1]
    for k, (i, j) in enumerate((i, j) for i in range(kx) for j in range(ky)):
        o = o_src.astype(np.int64)
        o = np.where(o >= n_free, n_free * kx * ky + (o - n_free) + k * n_fixed, o + k * n_free)
        owner[i * nx:(i + 1) * nx, j * ny:(j + 1) * ny] = np.where(o_src >= 0, o, o_src)
    lbm.owner[:] = owner.reshape(lbm.owner.shape)
    lbm._solid = np.flatnonzero(lbm.owner != -1)
    for key in ("impulse", "reference"):
        setattr(cpl, key, _tile_spheres(st[f"cpl_{key}"], n_free, kx * ky))
    cpl.density_target = float(st["cpl_density_target"])
    cpl.density_added = float(st["cpl_density_added"])
    cpl.mapped = bool(st["cpl_mapped"])


def source_ids(ids, n_free, n_total, tiles):
    """The source sphere of each tiled sphere id (the order of :func:`_tile_spheres`: the
    free grains tile by tile, then the fixed floor grains tile by tile)."""
    ids = np.asarray(ids, np.int64)
    n_fixed = n_total - n_free
    free = ids < n_free * tiles
    out = np.empty_like(ids)
    out[free] = ids[free] % n_free
    out[~free] = n_free + (ids[~free] - n_free * tiles) % max(n_fixed, 1)
    return out


def tiled_history(st, start, nbr, order, n_free, tiles) -> np.ndarray:
    """The tangential contact history of every entry of the tiled run's neighbour list
    (``start``, ``nbr``, ``order``: rank-ordered half list) from the source checkpoint ``st``:
    the entry of sphere pair ``(I, J)`` takes the history of the source pair of their source
    spheres, negated where the two swapped roles (a history is stored for its row's sphere
    first); pairs the source did not list start at zero.  A tile is at least a few grains
    wide, so a source pair has one image near each tiled copy and the mapping is unique; an
    entry that maps to a source contact across a periodic face is the same physical contact
    in the tiled box."""
    s_start = np.asarray(st["dem_start"], np.int64)
    s_nbr = np.asarray(st["dem_nbr"], np.int64)
    s_order = np.asarray(st["dem_order"], np.int64)
    s_hist = np.asarray(st["dem_hist"], float).reshape(-1, 3)
    n_total = len(s_order)
    rows = np.repeat(np.arange(len(s_start) - 1), np.diff(s_start))
    s_key = s_order[rows] * n_total + s_order[s_nbr]
    sort = np.argsort(s_key)
    s_key, s_hist = s_key[sort], s_hist[sort]
    rows = np.repeat(np.arange(len(start) - 1), np.diff(start))
    i = source_ids(order[rows], n_free, n_total, tiles)
    j = source_ids(order[np.asarray(nbr, np.int64)], n_free, n_total, tiles)
    hist = np.zeros((len(nbr), 3))
    for a, b, sign in ((i, j, 1.0), (j, i, -1.0)):
        key = a * n_total + b
        at = np.minimum(np.searchsorted(s_key, key), max(len(s_key) - 1, 0))
        hit = (s_key[at] == key) if len(s_key) else np.zeros(len(key), bool)
        hist[hit] = sign * s_hist[at[hit]]
    return hist


def _perturbed(f, lbm, du_si):
    """Populations ``f`` with the velocity ``du_si`` (SI, ``(3,) + shape``) added at every
    interior node: ``f + f_eq(rho, u + du) - f_eq(rho, u)`` (density unchanged, momentum
    raised by ``rho du``)."""
    inner = (slice(None),) + lbm._interior
    fi = f[inner]
    rho = fi.sum(axis=0)
    u = np.tensordot(C.T.astype(float), fi, axes=(1, 0)) / rho
    du = np.asarray(du_si, float) / lbm.units.velocity
    out = f.copy()
    out[inner] = fi + equilibrium(rho, u + du) - equilibrium(rho, u)
    return out


def describe(path, source: dict) -> str:
    """The ``initial_fluid`` provenance attribute of a tiled start."""
    kx, ky = source["tiles"]
    return (f"state of {Path(path).resolve()} at t = {source['source_time']:.6g} s (fluid step "
            f"{source['source_iteration']}) tiled {kx} x {ky}: grains, loads and populations "
            "copied, contact histories carried over, perturbation added to the fluid")
