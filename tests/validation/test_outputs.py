"""Output files: permissions follow the umask, and every variable the command line writes
carries ``units`` and ``long_name``."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import xarray as xr  # noqa: E402

from continuum.dataset import atomic_savefig, write_dataset  # noqa: E402
from discrete.simulation import save_checkpoint  # noqa: E402
from validation.cli import main  # noqa: E402


@pytest.fixture
def umask():
    old = os.umask(0o022)
    yield lambda mask: os.umask(mask)
    os.umask(old)


@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_outputs_honour_the_umask(mask, mode, umask, tmp_path):
    umask(mask)
    ds = xr.Dataset({"phi": ("z", np.zeros(3))})
    fig, ax = plt.subplots()
    paths = [write_dataset(ds, tmp_path / "a.nc"),
             atomic_savefig(fig, tmp_path / "a.png"),
             save_checkpoint(tmp_path / "a.ckpt", {"x": np.zeros(2)})]
    plt.close(fig)
    for p in paths:
        assert os.stat(p).st_mode & 0o777 == mode, p
    assert sorted(q.name for q in tmp_path.iterdir()) == ["a.ckpt", "a.nc", "a.png"]


def _undescribed(path):
    with xr.open_dataset(path) as ds:
        return [v for v in ds.variables
                if not ds[v].attrs.get("units") or not ds[v].attrs.get("long_name")]


def test_every_written_variable_has_units_and_long_name(tmp_path, capsys):
    p = tmp_path
    runs = [["transport", "--tau-star", "0.085,0.5", "--bed", "2", "--resolution", "5",
             "--processes", "1", "-o", str(p / "t.nc")],
            ["profile", "--tau-star", "0.085", "--resolution", "5", "-o", str(p / "p.nc")],
            ["profile", "--tau-star", "0.085", "--resolution", "5", "--rheology", "ngf",
             "-o", str(p / "pn.nc")],
            ["creep", "--forcing", str(p / "p.nc"), "-o", str(p / "c.nc")],
            ["validate", "turbulent_channel", "--preset", "tiny", "-o", str(p / "v.nc")],
            ["validate", "wwf_bedload", "--preset", "tiny", "-o", str(p / "w.nc")]]
    for args in runs:
        assert main(args) in (0, 1), args          # 1: a compared quantity over its limit
    written = sorted(p.glob("*.nc"))
    assert len(written) == len(runs)
    for path in written:
        assert _undescribed(path) == [], path.name
