"""The tiled start of a WWF run (``initial_state``, validation/cases/wwf_tiled.py): a smaller
run's grains and populations copied into every tile, the flow carried on unchanged, the
perturbation adding no mass, and clear errors for sources that do not tile the box."""
import numpy as np
import pytest

from discrete.simulation import load_checkpoint
from validation.cases import wwf_bedload as W

N_SRC = 183          # grains of the tiny preset (8 d x 4 d)
STEPS = 12


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    ck = tmp_path_factory.mktemp("tiled") / "src.npz"
    W.run("tiny", checkpoint=str(ck), stop_iteration=40)
    return str(ck)


@pytest.fixture(scope="module")
def tiled(source):
    return W.build("tiny", initial_state=source, lx=16, n_grains=2 * N_SRC)


def _plane_mean_u(lbm):
    _, u = lbm.fields()
    return np.nanmean(u[0], axis=(0, 1))


def test_grains_and_populations_copied_into_each_tile(source, tiled):
    st = load_checkpoint(source)
    assert tiled.case["initial_state_source"]["tiles"] == (2, 1)
    lbm, dem = tiled.coupled.lbm, tiled.coupled.dem
    nx = lbm.array_shape[0] // 2
    f_src = np.asarray(st["lbm_f"]).reshape((19, nx) + tuple(lbm.array_shape[1:]))
    f = lbm.f
    np.testing.assert_array_equal(f[:, :nx], f_src)
    np.testing.assert_array_equal(f[:, nx:], f_src)
    lx_src = 8 * W.GROUPS["base"]["diameter"]
    x_src = np.asarray(st["dem_x"])[:N_SRC].copy()
    x_src[:, 0] %= lx_src
    x = dem.x
    np.testing.assert_allclose(x[:N_SRC], x_src, rtol=0, atol=1e-15)
    np.testing.assert_allclose(x[N_SRC:2 * N_SRC], x_src + (lx_src, 0, 0), rtol=0, atol=1e-15)
    for k in ("v", "w"):
        a = np.asarray(st[f"dem_{k}"])[:N_SRC]
        np.testing.assert_array_equal(getattr(dem, k)[:N_SRC], a)
        np.testing.assert_array_equal(getattr(dem, k)[N_SRC:2 * N_SRC], a)


def test_tiled_flow_carries_on_as_the_source(source):
    """Stepped on, the two tiles stay copies of each other and of the source restarted the
    same way (a 1 x 1 tiling) to round-off; and that restart *is* the source continued over
    the same steps, to round-off: the contact histories are carried over pair by pair and so
    is the grains' last mapping on the lattice (the first step's cover/uncover impulse; it
    made 0.2-0.7 % of the flow's change here).  (With the histories zeroed, the bed's velocity
    drifts from the continued source's by 3-8 % of the flow's own change over these steps,
    depending on the bed.)"""
    st = load_checkpoint(source)
    src = W.build("tiny", bed={"x": st["run_setup_x"], "radius": st["run_setup_radius"],
                               "floor_x": st["run_setup_floor_x"],
                               "pour_time": 0.0, "pour_wall_time": 0.0})
    src.set_state(st)
    tiled = W.build("tiny", initial_state=source, lx=16, n_grains=2 * N_SRC)
    one = W.build("tiny", initial_state=source)
    u0 = _plane_mean_u(src.coupled.lbm)
    for _ in range(STEPS):
        src.step()
        tiled.step()
        one.step()
    _, u = tiled.coupled.lbm.fields()
    nx = u.shape[1] // 2
    scale = np.nanmax(np.abs(u))
    assert np.nanmax(np.abs(u[:, :nx] - u[:, nx:])) < 1e-9 * scale
    assert np.nanmax(np.abs(u[:, :nx] - one.coupled.lbm.fields()[1])) < 1e-9 * scale
    np.testing.assert_allclose(tiled.coupled.dem.x[:N_SRC], one.coupled.dem.x[:N_SRC], rtol=0,
                               atol=1e-12)
    u_src, u_one = _plane_mean_u(src.coupled.lbm), _plane_mean_u(one.coupled.lbm)
    assert np.nanmax(np.abs(u_src - u0)) > 1e-3 * scale      # the flow did change
    assert np.nanmax(np.abs(u_one - u_src)) < 1e-9 * scale
    np.testing.assert_allclose(one.coupled.dem.x, src.coupled.dem.x, rtol=0, atol=1e-12)


def test_contact_histories_carried_into_every_tile(source, tiled):
    """Every source contact's tangential history appears once per tile, on the copy of the
    same pair (sign by the pair's orientation), and no other entry has one."""
    from validation.cases.wwf_tiled import source_ids
    st = load_checkpoint(source)
    dem = tiled.coupled.dem

    def pairs(start, nbr, order, hist):
        rows = np.repeat(np.arange(len(start) - 1), np.diff(start))
        i, j = order[rows], order[np.asarray(nbr)]
        h = np.asarray(hist).reshape(-1, 3)
        flip = i > j
        h = np.where(flip[:, None], -h, h)
        a, b = np.minimum(i, j), np.maximum(i, j)
        on = np.any(h != 0.0, axis=1)
        return a[on], b[on], h[on]

    a0, b0, h0 = pairs(np.asarray(st["dem_start"]), st["dem_nbr"], np.asarray(st["dem_order"]),
                       st["dem_hist"])
    assert len(a0) > 50                                 # a bed with frictional contacts
    a, b, h = pairs(dem.start, dem.nbr, dem.order, dem.hist)
    n_tot = len(np.asarray(st["dem_x"]))
    assert len(a) == 2 * len(a0)
    sa, sb = source_ids(a, N_SRC, n_tot, 2), source_ids(b, N_SRC, n_tot, 2)
    flip = sa > sb
    key = np.where(flip, sb * n_tot + sa, sa * n_tot + sb)
    h = np.where(flip[:, None], -h, h)
    src = dict(zip((a0 * n_tot + b0).tolist(), h0))
    for k, hk in zip(key.tolist(), h):
        np.testing.assert_array_equal(hk, src[k])


def test_perturbation_adds_momentum_not_mass(source, tiled):
    pert = W.build("tiny", initial_state=source, lx=16, n_grains=2 * N_SRC, perturbation=0.2)
    plain = W.build("tiny", initial_state=source, lx=16, n_grains=2 * N_SRC)
    a, b = pert.coupled.lbm, plain.coupled.lbm
    inner = (slice(None),) + b._interior
    fa, fb = a.f[inner], b.f[inner]
    np.testing.assert_allclose(fa.sum(), fb.sum(), rtol=1e-13)
    np.testing.assert_allclose(fa.sum(axis=0), fb.sum(axis=0), rtol=1e-12)   # per node
    ua, ub = a.fields()[1], b.fields()[1]
    nx = ua.shape[1] // 2
    diff = np.nanmax(np.abs(ua[:, :nx] - ua[:, nx:]))
    u_star = pert.case["u_star"]
    assert diff > 0.1 * u_star                       # the tiles are no longer copies
    assert np.nanmax(np.abs(ub[:, :nx] - ub[:, nx:])) == 0.0


def test_sources_that_do_not_tile_are_refused(source, tmp_path):
    with pytest.raises(ValueError, match="not a whole multiple"):
        W.build("tiny", initial_state=source, lx=16, n_grains=2 * N_SRC + 1)
    with pytest.raises(ValueError, match="tiles the .* box in 0 ways"):
        W.build("tiny", initial_state=source, lx=12, n_grains=2 * N_SRC)
    with pytest.raises(ValueError, match="does not tile|DEM step|bed surface"):
        W.build("tiny", tau_star=0.15, initial_state=source, lx=16, n_grains=2 * N_SRC)
    with pytest.raises(ValueError, match="initial_state"):
        W.parameters("tiny", initial_state=str(tmp_path / "missing.npz"))
    prof = tmp_path / "p.nc"
    prof.write_text("")
    with pytest.raises(ValueError, match="give at most one"):
        W.parameters("tiny", initial_state=source, initial_profile=str(prof))
