"""The in-place AA streaming and the two-array pull scheme are the same dynamics: every
boundary (walls of each kind, moving and rotating spheres with refill) gives the same
post-collision populations to round-off, and the three stored layouts map consistently."""
import numpy as np
import pytest

from discrete.lbm import LBMModel, LBMParameters, Wall
from discrete.lbm import kernels as K
from discrete.lbm.lattice import equilibrium

NU = 1e-6
DX = 1e-4


def _pair_of_models(collision, walls, shape=(14, 12, 10)):
    dt = 0.12 * DX * DX / (3 * NU)
    out = []
    for streaming in ("aa", "pull"):
        p = LBMParameters(shape=shape, dx=DX, dt=dt, nu=NU, smagorinsky=0.17,
                          gravity=(3e-2, 0.0, 1e-3), walls=walls, collision=collision,
                          streaming=streaming, check_every=1)
        m = LBMModel(p)
        rng = np.random.default_rng(7)
        m.initialize(velocity=2e-3 * rng.standard_normal((3,) + shape))
        out.append(m)
    return out


WALLS = {
    "periodic": (),
    "no_slip+moving": (Wall(axis=1, side="low"),
                       Wall(axis=1, side="high", kind="moving", velocity=(2e-3, 0, 0))),
    "navier_slip+free_slip": (Wall(axis=1, side="low", kind="navier_slip"),
                              Wall(axis=1, side="high", kind="navier_slip"),
                              Wall(axis=2, side="low", kind="free_slip"),
                              Wall(axis=2, side="high", kind="free_slip")),
}


@pytest.mark.parametrize("collision", ["bgk", "trt"])
@pytest.mark.parametrize("walls", list(WALLS))
def test_aa_equals_pull_with_walls_and_moving_spheres(collision, walls):
    aa, pull = _pair_of_models(collision, WALLS[walls])
    c0 = np.array([[5.2e-4, 6.1e-4, 5.0e-4], [9.7e-4, 5.4e-4, 4.6e-4]])
    v = np.array([[8e-4, 2e-4, -1e-4], [-5e-4, 3e-4, 2e-4]])     # ~0.01 dx per step
    om = np.array([[0.0, 0.0, 2.0], [1.0, -1.5, 0.0]])
    for step in range(13):      # odd count: the AA run ends in its shifted layout
        c = c0 + v * step * aa.dt
        for m in (aa, pull):
            m.set_spheres(c, [2.6e-4, 2.2e-4], v, om)
            m.step()
    assert aa.layout == K.SHIFTED and pull.layout == K.IDENTITY
    fa, fp = aa.f, pull.f
    fluid = (aa.owner == -1).reshape(fa.shape[1:])
    assert np.allclose(fa[:, fluid], fp[:, fluid], rtol=0, atol=1e-12)
    assert np.allclose(aa.sphere_force, pull.sphere_force, rtol=1e-9,
                       atol=1e-9 * np.abs(pull.sphere_force).max())
    ra, ua = aa.fields()
    rp, up = pull.fields()
    assert np.allclose(ua[:, aa.fluid], up[:, pull.fluid], rtol=0, atol=1e-14)


@pytest.mark.parametrize("layout", [K.SWAPPED, K.SHIFTED, K.IDENTITY])
def test_layouts_are_consistent(layout):
    shape = (5, 4, 3)
    rng = np.random.default_rng(2)
    flog = rng.random((19,) + shape)
    phys = K.physical(flog, layout)
    assert np.array_equal(K.logical(phys, layout), flog)
    idx = np.arange(19 * flog[0].size)
    assert np.array_equal(phys.ravel()[K.physical_index(idx, layout, shape)], flog.ravel())


def test_aa_step_pair_is_a_pull_step_pair():
    """Two raw kernel steps, in place and pulled, from random populations."""
    nx, ny, nz = 9, 7, 12
    rng = np.random.default_rng(1)
    rho = 1 + 0.01 * rng.standard_normal((nx, ny, nz))
    u = 0.02 * rng.standard_normal((3, nx, ny, nz))
    f0 = equilibrium(rho, u) * (1 + 0.01 * rng.standard_normal((19, nx, ny, nz)))
    a, b = f0.ravel().copy(), np.empty(f0.size)
    aa = K.physical(f0, K.SWAPPED).ravel()
    lay = K.SWAPPED
    for _ in range(2):
        K.stream_collide(a, b, nx, ny, nz, 0.62, 0.01, 1e-5, 2e-6, 0.0)
        a, b = b, a
        K.stream_collide_aa(aa, lay, nx, ny, nz, 0.62, 0.01, 1e-5, 2e-6, 0.0)
        lay = K.SHIFTED if lay == K.SWAPPED else K.SWAPPED
        got = K.logical(aa.reshape(19, nx, ny, nz), lay).ravel()
        assert np.abs(got - a).max() < 1e-14


@pytest.mark.parametrize("lam", [None, 3.0 / 16.0])
def test_solid_mask_is_the_reset_after_the_step(lam):
    """With ``owner``, solid nodes (walls -2, particles >= 0) store the rest equilibrium in
    the sweep: the plain step followed by ``reset_solid``, on both AA parities, to the last
    bit or two (fastmath may reassociate the blend on fluid nodes), and exactly ``w_i`` on
    the solid ones."""
    nx, ny, nz = 6, 5, 11
    rng = np.random.default_rng(4)
    rho = 1 + 0.01 * rng.standard_normal((nx, ny, nz))
    u = 0.02 * rng.standard_normal((3, nx, ny, nz))
    f0 = equilibrium(rho, u) * (1 + 0.01 * rng.standard_normal((19, nx, ny, nz)))
    owner = np.where(rng.random(nx * ny * nz) < 0.3, 2, -1).astype(np.int32)
    owner[:ny * nz] = -2                        # a wall plane
    solid = np.flatnonzero(owner != -1)
    plain = K.physical(f0, K.SWAPPED).ravel()
    masked = plain.copy()
    lay = K.SWAPPED
    for _ in range(3):
        K.stream_collide_aa(plain, lay, nx, ny, nz, 0.5003, 0.03, 1e-5, 2e-6, 0.0, lam)
        K.stream_collide_aa(masked, lay, nx, ny, nz, 0.5003, 0.03, 1e-5, 2e-6, 0.0, lam,
                            owner=owner)
        lay = K.SHIFTED if lay == K.SWAPPED else K.SWAPPED
        K.reset_solid(plain, solid, lay, nx, ny, nz)
        assert np.abs(masked - plain).max() <= 4e-16
        plain[:] = masked                       # compare single steps
    rest = K.logical(masked.reshape(19, nx, ny, nz), lay).reshape(19, -1)[:, solid]
    assert np.array_equal(rest, np.repeat(K._W[:, None], solid.size, axis=1))
    with pytest.raises(ValueError, match="owner"):
        K.stream_collide_aa(masked, lay, nx, ny, nz, 0.5003, 0.03, 0, 0, 0, lam,
                            owner=owner.astype(np.int64))


def test_generated_node_update_is_the_kernel():
    """kernels._node is the body that generate_kernel prints (the generator stays the
    source of the unrolled update)."""
    from discrete.lbm.generate_kernel import main
    import inspect
    assert main() in inspect.getsource(K)
