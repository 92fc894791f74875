"""Rotating sphere at a fixed centre: LBM torque against Stokes' ``8 pi eta Omega R^3``.

Conditions: ``rho_f = 1000``, ``eta = 0.833 Pa s``, ``d = 5.2 mm``
(``rho_s = 2550`` does not enter: the centre is held and the spin prescribed), ``Omega`` over
three decades.  The sphere spins about ``z`` in a periodic cube of ``box`` diameters; the
steady torque (changes below 1e-4 over 100 steps) is compared with the unbounded Stokes
value (the periodic images change it by ``O((R/L)^3)``, under 0.3 % here).  The largest
``Omega`` gives ``Re = Omega R^2 / nu = 0.8``.

``run(preset) -> Dataset`` with the torque ratio per ``Omega``; ``compare(ds)`` the named
errors (limit 11 %, the issue's tolerance).
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from continuum.dataset import finish_dataset
from discrete.lbm import LBMModel, LBMParameters

RHO, ETA, D = 1000.0, 0.833, 5.2e-3
PRESETS = {
    # diameter in nodes, box in diameters, angular velocities [rad/s], relaxation time
    "tiny": dict(d_nodes=8, box=3, omega=(0.1, 100.0), tau=0.8),
    "compact": dict(d_nodes=10, box=5, omega=(0.1, 1.0, 10.0, 100.0), tau=0.8),
    "full": dict(d_nodes=16, box=6, omega=(0.1, 1.0, 10.0, 100.0), tau=0.8),
}
TOLERANCES = {"max_torque_error": 0.11}


def stokes_torque(omega, eta=ETA, radius=D / 2):
    """Torque [N m] resisting a sphere spinning at ``omega`` in unbounded Stokes flow."""
    return 8 * np.pi * eta * omega * radius ** 3


def spin(omega, d_nodes=8, box=4, tau=0.8, collision="bgk"):
    """The spinning sphere's steady (torque [N m] about z, net force [N], model)."""
    nu = ETA / RHO
    dx = D / d_nodes
    L = box * d_nodes
    dt = (tau - 0.5) * dx * dx / (3 * nu)
    m = LBMModel(LBMParameters(shape=(L, L, L), dx=dx, dt=dt, rho=RHO, nu=nu,
                               check_every=1000, collision=collision))
    m.set_spheres([[L * dx / 2] * 3], [D / 2], angular_velocities=[[0, 0, omega]])
    last = None
    for _ in range(200):
        for _ in range(100):
            m.step()
        T = m.sphere_torque[0, 2]
        if last is not None and abs(T - last) < 1e-4 * abs(T):
            break
        last = T
    else:
        raise RuntimeError(f"torque not steady after {m.iteration} steps at omega = {omega}")
    return T, m.sphere_force[0].copy(), m


def run(preset: str = "compact") -> xr.Dataset:
    if preset not in PRESETS:
        raise ValueError(f"preset = {preset!r}: must be one of {', '.join(PRESETS)}")
    p = PRESETS[preset]
    om = np.asarray(p["omega"], float)
    T = np.zeros_like(om)
    F = np.zeros_like(om)
    for k, w in enumerate(om):
        t, f, _ = spin(w, p["d_nodes"], p["box"], p["tau"])
        T[k], F[k] = -t, np.abs(f).max()
    ds = xr.Dataset(
        {"torque": ("omega", T, {"units": "N m", "long_name": "torque resisting the spin"}),
         "torque_stokes": ("omega", stokes_torque(om), {"units": "N m",
                                                       "long_name": "8 pi eta Omega R^3"}),
         "net_force": ("omega", F, {"units": "N", "long_name": "largest net force component"}),
         "reynolds": ("omega", om * (D / 2) ** 2 * RHO / ETA,
                      {"units": "1", "long_name": "Omega R^2 / nu"})},
        coords={"omega": ("omega", om, {"units": "rad s-1", "long_name": "angular velocity"})})
    return finish_dataset(ds, title="LBM rotating sphere vs Stokes torque",
                          model="grainflow D3Q19 LBM", attrs={
                              "preset": preset, "rho_f": RHO, "eta": ETA, "diameter": D,
                              "d_over_dx": p["d_nodes"], "box_diameters": p["box"],
                              "tau": p["tau"]})


def compare(ds: xr.Dataset) -> dict[str, float]:
    ratio = ds["torque"].values / ds["torque_stokes"].values
    errs = {f"torque_error_omega{w:g}": float(r - 1) for w, r in zip(ds["omega"].values, ratio)}
    errs["max_torque_error"] = float(np.max(np.abs(ratio - 1)))
    return errs


if __name__ == "__main__":  # pragma: no cover
    import sys
    out = run(sys.argv[1] if len(sys.argv) > 1 else "compact")
    for k, v in compare(out).items():
        print(f"{k:28s} {v:+.4f}")
