"""Builders shared by the coupling tests: small SI boxes with a sphere or a clump."""
import numpy as np

from discrete.coupling import CoupledModel, CouplingParameters
from discrete.dem import (ClumpTemplate, ContactPair, DEMModel, DEMParameters, Interactions,
                          Material, Particles, union_mass_properties)
from discrete.lbm import LBMModel, LBMParameters

DX = 1e-3            # m
RHO_F = 1000.0       # kg m-3
NU = 1e-5            # m2 s-1
TAU = 0.8
DT_F = (TAU - 0.5) * DX ** 2 / (3 * NU)      # 1e-2 s


def interactions(rho_s):
    cp = ContactPair(kn=1.0, restitution=0.5, friction=0.3)
    return Interactions(materials=(Material(name="grain", density=rho_s),
                                   Material(name="wall", density=rho_s)),
                        pairs={("grain", "grain"): cp, ("grain", "wall"): cp})


def coupled(particles, *, n=20, rho_s=2000.0, gravity=(0.0, 0.0, 0.0),
            fluid_gravity=(0.0, 0.0, 0.0), walls=(), periodic=(True, True, True),
            n_sub=10, dt_f=DT_F, check_every=100, pressure_reference="surrounding", **cpl):
    """Cubic box of ``n`` nodes a side (``n DX`` metres), fluid at rest."""
    L = n * DX
    dem = DEMModel(particles, interactions(rho_s),
                   DEMParameters(dt=dt_f / n_sub, box_lo=(0.0,) * 3, box_hi=(L,) * 3,
                                 periodic=periodic, gravity=gravity, skin=0.5 * DX))
    lbm = LBMModel(LBMParameters(shape=(n, n, n), dx=DX, dt=dt_f, rho=RHO_F, nu=NU,
                                 gravity=fluid_gravity, walls=walls, check_every=check_every,
                                 pressure_reference=pressure_reference))
    return CoupledModel(dem, lbm, CouplingParameters(n_sub=n_sub, **cpl))


def one_sphere(centre, radius, rho_s=2000.0, velocity=(0.0, 0.0, 0.0)):
    p = Particles()
    p.add_spheres([centre], radius, "grain", density=rho_s, velocities=[velocity])
    return p


def dumbbell_template(radius, rho_s=2000.0):
    """Two overlapping spheres 1.2 radii apart along x."""
    centres = np.array([[-0.6 * radius, 0, 0], [0.6 * radius, 0, 0]])
    radii = np.array([radius, radius])
    mass, com, inertia = union_mass_properties(centres, radii, rho_s, voxels_per_radius=12)
    return ClumpTemplate(centres=centres, radii=radii, mass=mass, centre_of_mass=tuple(com),
                         inertia=inertia, materials="grain")
