"""Transport curves: ``q*(tau*)`` of the WWF solver over a sweep of Shields numbers (and
optionally slopes and grain diameters), run on local processes or on a Dask cluster.

Every case is marched from rest (the steady state connected to rest) and refined;
cases are independent, and contiguous chunks of them are the units of parallel work.
"""
from __future__ import annotations

import itertools
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from typing import Any, Iterable, Sequence

import numpy as np
import xarray as xr

from continuum.closures.drag import DEFAULT_DRAG
from continuum.dataset import finish_dataset, parameter_attrs
from continuum.dimensionless import galileo_number
from continuum.empirical import BEDLOAD_RELATIONS
from continuum.errors import ConvergenceError
from continuum.mixture.output import profile_dataset
from continuum.mixture.solve import DEFAULT_RESOLUTION, make_problem
from continuum.mixture.steady import solve_column
from continuum.parameters import Channel, Fluid, Grains

SCALARS = ("tau_star", "q_star", "water_depth", "bed_surface", "residual_solid_momentum",
           "residual_fluid_momentum", "inventory_error", "newton_iterations", "march_steps",
           "wall_time", "creep_decay_length", "sub_yield_bed_thickness", "valid")


def _solve_chunk(task: dict[str, Any]) -> list[dict[str, Any]]:
    """Worker: the cases of one chunk, each marched from rest (picklable)."""
    problem = make_problem(**task["problem"])
    out = []
    for ts in task["tau_star"]:
        try:
            disc, x, diag = solve_column(problem, tau_star=ts)
        except ConvergenceError as exc:
            out.append({"requested_tau_star": ts, "error": str(exc)})
            continue
        ds = profile_dataset(disc, x, diag, history="")
        row = {k: float(ds.attrs[k]) for k in SCALARS}
        row["requested_tau_star"] = ts
        row["validity_reason"] = str(ds.attrs["validity_reason"])
        out.append(row)
    return out


def _chunks(values: Sequence[float], n: int) -> list[list[float]]:
    values = sorted(values)
    n = max(1, min(n, len(values)))
    bounds = np.linspace(0, len(values), n + 1).round().astype(int)
    return [values[a:b] for a, b in zip(bounds[:-1], bounds[1:]) if b > a]


def transport_curve(tau_star: Iterable[float], *, grains: Grains | None = None,
                    fluid: Fluid | None = None, channel: Channel | None = None,
                    slopes: Iterable[float] | None = None,
                    diameters: Iterable[float] | None = None, drag: str = DEFAULT_DRAG,
                    resolution: float = DEFAULT_RESOLUTION, flow_rule: str = "local",
                    client=None,
                    processes: int | None = None, relations: bool = True,
                    progress=None, history: str | None = None) -> xr.Dataset:
    """``q*`` for every combination of ``tau_star`` x ``slopes`` x ``diameters``.

    ``client``: a ``distributed.Client``; the chunks are submitted to it instead of local
    processes.  ``processes``: local worker processes (default: the CPU count, at most the
    number of chunks; 1 runs in this process).  ``progress``: a callable ``progress(n_done)``
    called as cases finish.  Returns a dataset on the ``case`` dimension with
    ``q_star_<relation>`` for the five empirical relations when ``relations``.  A case whose
    solve does not converge is kept with NaN values and its error message in ``error``; a
    case outside the model's range has ``valid = 0`` and the reason in ``validity_reason``
    (:func:`continuum.mixture.output.validity`).
    """
    grains, fluid, channel = grains or Grains(), fluid or Fluid(), channel or Channel()
    taus = [float(t) for t in tau_star]
    if not taus:
        raise ValueError("tau_star: give at least one value")
    for t in taus:
        if not (np.isfinite(t) and t > 0):
            raise ValueError(f"tau_star = {t!r}: must be a finite number > 0")
    slope_list = [channel.slope] if slopes is None else [float(s) for s in slopes]
    diam_list = [grains.diameter] if diameters is None else [float(d) for d in diameters]
    workers = processes or os.cpu_count() or 1
    tasks = []
    for s, d in itertools.product(slope_list, diam_list):
        ch, gr = replace(channel, slope=s), replace(grains, diameter=d)
        prob = dict(grains=gr, fluid=fluid, channel=ch, drag=drag, resolution=resolution,
                    flow_rule=flow_rule)
        problem = make_problem(**prob)  # validate before any work is sent out
        for t in taus:
            problem.check_shields(t)
        per_group = max(1, workers // (len(slope_list) * len(diam_list)))
        for chunk in _chunks(taus, per_group):
            tasks.append({"problem": prob, "tau_star": chunk, "slope": s, "diameter": d})
    results = _run(tasks, client, workers, progress)
    rows = []
    for task, res in zip(tasks, results):
        for r in res:
            rows.append({**r, "slope": task["slope"], "diameter": task["diameter"]})
    ds = _curve_dataset(rows, grains, fluid, channel, drag, resolution, relations, history)
    ds.attrs["flow_rule"] = flow_rule
    return ds


def _run(tasks, client, workers, progress):
    if client is not None:
        futures = client.map(_solve_chunk, tasks, pure=False)
        results = client.gather(futures)
        if progress:
            progress(sum(len(t["tau_star"]) for t in tasks))
        return results
    if workers <= 1 or len(tasks) == 1:
        results = []
        for t in tasks:
            results.append(_solve_chunk(t))
            if progress:
                progress(len(t["tau_star"]))
        return results
    results = [None] * len(tasks)
    with ProcessPoolExecutor(max_workers=min(workers, len(tasks))) as pool:
        futures = {pool.submit(_solve_chunk, t): i for i, t in enumerate(tasks)}
        from concurrent.futures import as_completed
        for fut in as_completed(futures):
            i = futures[fut]
            results[i] = fut.result()
            if progress:
                progress(len(tasks[i]["tau_star"]))
    return results


def _curve_dataset(rows, grains, fluid, channel, drag, resolution, relations, history):
    n = len(rows)
    def col(key, default=np.nan):
        return np.array([r.get(key, default) for r in rows], float)
    tau = col("tau_star")
    ds = xr.Dataset(coords={"case": np.arange(n)})
    ds["requested_tau_star"] = ("case", col("requested_tau_star"))
    for key in SCALARS:
        ds[key] = ("case", col(key))
    ds["slope"] = ("case", col("slope"))
    ds["diameter"] = ("case", col("diameter"))
    ds["galileo"] = ("case", np.array([galileo_number(d=d, rho_f=fluid.density,
                                                      eta=fluid.viscosity, g=channel.gravity)
                                       for d in col("diameter")]))
    ds["error"] = ("case", np.array([r.get("error", "") for r in rows], dtype=object))
    ds["validity_reason"] = ("case", np.array([r.get("validity_reason", "") for r in rows],
                                              dtype=object))
    if relations:
        for name, rel in BEDLOAD_RELATIONS.items():
            ds[f"q_star_{name}"] = ("case", rel(np.nan_to_num(tau, nan=0.0)))
    attrs = {"drag": drag, "cells_per_diameter": resolution,
             "failed_cases": int(sum(1 for r in rows if r.get("error"))),
             "invalid_cases": int(sum(1 for r in rows if r.get("valid", 1) == 0))}
    for prefix, obj in (("grains", grains), ("fluid", fluid), ("channel", channel)):
        attrs.update(parameter_attrs(prefix, obj))
    return finish_dataset(ds, title="Bedload transport curve of the two-phase WWF model",
                          model="grainflow.continuum.mixture (two-phase mu(I_m) mixture, WWF)",
                          history=history, attrs=attrs)
