"""Turbulent channel with Navier-slip side walls vs the law of the wall (docs/lbm.md).

A pure-fluid LES (D3Q19 BGK + Smagorinsky) of a plane channel, periodic along x
(streamwise) and z (spanwise), walls at y = 0 and y = 2h, driven by the body force
``g = u_tau^2 / h`` so that the mean wall stress is ``rho u_tau^2`` whatever the wall model.
The first node lies at ``y+ = Re_tau / (2 h/dx)``, above the viscous sublayer, where a
no-slip LES is under-resolved.  The case runs the Navier-slip walls and, at the same
resolution, no-slip walls, and compares the time- and plane-averaged velocity with
``u+ = y+`` (``y+ < 10.8``), ``u+ = ln(y+)/0.41 + 5`` above.

``run(preset) -> xarray.Dataset`` with profiles ``u_slip(y)``, ``u_noslip(y)`` and the law;
``compare(ds) -> dict`` of errors: max |U - U_law| over the half channel divided by the
law's centreline velocity, for each wall model.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from continuum.dataset import finish_dataset
from discrete.lbm import LBMModel, LBMParameters, Wall
from discrete.simulation import Simulation

PRESETS = {
    # h: half height in nodes; lx, lz: box in h; re_tau; u_tau: lattice friction velocity;
    # steps to spin up, to average, and between samples.  compact and full put the second
    # node off the wall at y+ = 10.8 (dx+ = 7.2, Re_tau = 7.2 h), where section 4 sets the
    # wall function's constants; tiny is a coarser, far under-resolved wall (y+_1 = 25).
    "tiny": dict(h=6, lx=4.0, lz=2.0, re_tau=300.0, u_tau=0.004, spin=300, average=200,
                 every=20),
    "compact": dict(h=24, lx=3.0, lz=1.5, re_tau=7.2 * 24, u_tau=0.006, spin=30000,
                    average=15000, every=100),
    "full": dict(h=48, lx=2 * np.pi, lz=np.pi, re_tau=7.2 * 48, u_tau=0.006, spin=150000,
                 average=100000, every=200),
}
KAPPA, B, Y_SUB = 0.41, 5.0, 10.8
#: Smagorinsky constant of the channel LES: 0.10, the usual value for wall-bounded shear flow
#: (Deardorff 1970); Lilly's isotropic-turbulence 0.17 over-dissipates in the shear layer.
#: On the compact preset: log-region error of the Navier-slip walls
#: 4.4 % of u_c+ at 0.10, 5.2 % at 0.17 (no-slip walls 14.8 % and 12.9 %).  The flume's 0.27
#: is a calibration for grain-laden flow at dx = 0.5 mm, not a channel value.
C_S = 0.10
#: the law of the wall is compared where it holds: the piecewise law (u+ = y+, then the log
#: law from y+ = 10.8) is not a description of the buffer layer 5 < y+ < 30, where resolved
#: channels (DNS) lie 1-2 u+ below both branches
LOG_REGION_Y_PLUS = 30.0


def law_of_the_wall(y_plus):
    y_plus = np.asarray(y_plus, float)
    return np.where(y_plus < Y_SUB, y_plus, np.log(np.maximum(y_plus, 1e-300)) / KAPPA + B)


class PlaneAverage:
    """The LBM model plus the running plane average of ``u_x(y)`` sampled every ``every``
    steps from iteration ``start`` on; the sums are part of the checkpointed state, so a
    resumed run averages exactly as an uninterrupted one."""

    def __init__(self, model, start: int, every: int):
        self.model, self.start, self.every = model, int(start), int(every)
        self.acc = np.zeros(model.params.shape[1])
        self.count = 0

    time = property(lambda self: self.model.time)
    iteration = property(lambda self: self.model.iteration)
    dt = property(lambda self: self.model.dt)

    def step(self):
        self.model.step()
        it = self.model.iteration
        if it > self.start and (it - self.start) % self.every == 0:
            _, u = self.model.fields()
            self.acc += np.nanmean(u[0], axis=(0, 2))
            self.count += 1

    def get_state(self):
        state = dict(self.model.get_state())
        state.update(_plane_acc=self.acc.copy(), _plane_count=self.count)
        return state

    def set_state(self, state):
        state = dict(state)
        self.acc = np.asarray(state.pop("_plane_acc"), float).copy()
        self.count = int(state.pop("_plane_count"))
        self.model.set_state(state)


#: wall seconds between checkpoints of a resumable run
CHECKPOINT_EVERY_WALL = 300.0


def _run_one(p, kind, seed=0, checkpoint=None, resume=None, progress=False, preset=None):
    h = p["h"]
    ny = 2 * h
    nx, nz = int(round(p["lx"] * h)), int(round(p["lz"] * h))
    u_tau = p["u_tau"]
    nu = u_tau * h / p["re_tau"]
    walls = (Wall(axis=1, side="low", kind=kind), Wall(axis=1, side="high", kind=kind))
    m = LBMModel(LBMParameters(shape=(nx, ny, nz), dx=1.0, dt=1.0, rho=1.0, nu=nu,
                               smagorinsky=C_S, gravity=(u_tau ** 2 / h, 0, 0), walls=walls,
                               check_every=500))
    y = np.arange(ny) + 0.5
    yw = np.minimum(y, ny - y)
    u0 = u_tau * law_of_the_wall(yw * u_tau / nu)
    rng = np.random.default_rng(seed)
    vel = np.zeros((3, nx, ny, nz))
    vel[0] = u0[None, :, None]
    x = np.arange(nx)[:, None, None]
    z = np.arange(nz)[None, None, :]
    bump = np.sin(np.pi * y / ny)[None, :, None]
    # streamwise streaks and random noise to trigger the transition
    vel[0] += 0.3 * u0.max() * bump * np.cos(2 * np.pi * 2 * z / nz) * np.sin(2 * np.pi * x / nx)
    vel[2] += 0.2 * u0.max() * bump * np.sin(2 * np.pi * x / nx) * np.ones_like(z)
    vel += 0.05 * u0.max() * rng.standard_normal(vel.shape) * bump
    m.initialize(velocity=vel)
    avg = PlaneAverage(m, start=p["spin"], every=p["every"])
    identity = {"case": "turbulent_channel", "preset": preset, "walls": kind, "seed": seed, **p}
    sim = Simulation(avg, stop_iteration=p["spin"] + p["average"], checkpoint_path=checkpoint,
                     identity=identity,
                     checkpoint_every_wall=CHECKPOINT_EVERY_WALL if checkpoint else None,
                     progress=progress)
    sim.run(resume=resume)
    acc, count = avg.acc, avg.count
    prof = acc / count
    return y, 0.5 * (prof + prof[::-1]), nu, m


def _paths(base, kind):
    if base is None:
        return None
    base = Path(base)
    return base.with_name(f"{base.stem}_{kind}{base.suffix or '.ckpt'}")


def checkpoint_files(base) -> list[Path]:
    """The checkpoint files of the base path ``base``: one per wall kind."""
    return [_paths(base, kind) for kind in ("navier_slip", "no_slip")]


def run(preset: str = "compact", checkpoint=None, resume=None) -> xr.Dataset:
    """Both LES runs of ``preset``; with ``checkpoint`` (a path) each run writes
    ``<stem>_<wall kind><suffix>`` every few minutes of wall time, at its end and on
    SIGINT/SIGTERM, and ``resume`` (the same base path) continues from those files (a run
    whose file is missing starts afresh)."""
    if preset not in PRESETS:
        raise ValueError(f"preset = {preset!r}: must be one of {', '.join(PRESETS)}")
    p = PRESETS[preset]
    out = {}
    for kind in ("navier_slip", "no_slip"):
        r = _paths(resume, kind)
        out[kind] = _run_one(p, kind, checkpoint=_paths(checkpoint, kind),
                             resume=r if r is not None and r.exists() else None,
                             progress=checkpoint is not None, preset=preset)
    y, slip, nu, m = out["navier_slip"]
    noslip = out["no_slip"][1]
    h = p["h"]
    half = slice(0, h)
    u_tau = p["u_tau"]
    yp = y[half] * u_tau / nu
    ds = xr.Dataset(
        {"u_slip": (("y_plus",), slip[half] / u_tau,
                    {"units": "1", "long_name": "mean velocity u+ with Navier-slip walls"}),
         "u_noslip": (("y_plus",), noslip[half] / u_tau,
                      {"units": "1", "long_name": "mean velocity u+ with no-slip walls"}),
         "u_law": (("y_plus",), law_of_the_wall(yp),
                   {"units": "1", "long_name": "law of the wall u+"})},
        coords={"y_plus": ("y_plus", yp, {"units": "1", "long_name": "wall distance y+"})})
    return finish_dataset(ds, title="LBM turbulent channel vs law of the wall",
                          model="grainflow D3Q19 LBM LES",
                          attrs={"preset": preset, "re_tau": p["re_tau"], "h_nodes": h,
                                 "first_node_y_plus": float(yp[0]), "smagorinsky": C_S,
                                 "lattice_u_tau": u_tau, "steps": p["spin"] + p["average"],
                                 "resolution_dx_over_h": 1.0 / h})


#: the acceptance limit: the Navier-slip LES within 5 % of the law's centreline velocity over
#: the log region
TOLERANCES = {"slip_log_region_max_error": 0.05}


def compare(ds: xr.Dataset) -> dict:
    """Errors as fractions of the law's centreline velocity ``u+(h)``.  The acceptance
    measure is ``slip_log_region_max_error`` (max over ``y+ > 30`` up to the centreline,
    below 5 %), beside the same measure of the no-slip LES; the errors over the whole half
    channel (first nodes included) are reported too."""
    uc = float(ds["u_law"].values[-1])
    law = ds["u_law"].values
    outer = ds["y_plus"].values > LOG_REGION_Y_PLUS      # the log region and above

    def worst(name, where=slice(None)):
        d = np.abs(ds[name].values - law)[where]
        return float(d.max() / uc) if d.size else float("nan")

    return {"slip_max_error": worst("u_slip"),
            "slip_log_region_max_error": worst("u_slip", outer),
            "noslip_log_region_max_error": worst("u_noslip", outer),
            "noslip_max_error": worst("u_noslip"),
            "slip_centreline_error": float((ds["u_slip"].values[-1] - uc) / uc),
            "noslip_centreline_error": float((ds["u_noslip"].values[-1] - uc) / uc)}


if __name__ == "__main__":  # pragma: no cover
    import sys
    out = run(sys.argv[1] if len(sys.argv) > 1 else "compact")
    print(out[["u_slip", "u_noslip", "u_law"]].to_dataframe().to_string())
    for k, v in compare(out).items():
        print(f"{k}: {v:.4f}")
