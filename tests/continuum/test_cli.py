"""The grainflow command line: help, TOML config, outputs, overwrite protection."""
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from continuum.cli import parse_tau_stars
from validation.cli import main


def test_every_subcommand_has_help(capsys):
    for cmd in ([], ["transport"], ["profile"], ["creep"], ["validate"]):
        assert main(cmd + ["--help"]) == 0
        assert "--config" in capsys.readouterr().out or not cmd


def test_tau_star_parsing():
    assert parse_tau_stars("0.04:0.15:12") == pytest.approx(list(np.linspace(0.04, 0.15, 12)))
    assert parse_tau_stars("0.05,0.1") == [0.05, 0.1]
    with pytest.raises(Exception, match="START:STOP:N"):
        parse_tau_stars("0.1:0.2")


def test_transport_from_toml_writes_dataset_and_plot(tmp_path, capsys):
    cfg = tmp_path / "case.toml"
    cfg.write_text('[transport]\ntau-star = "0.085,0.1"\nprocesses = 1\n')
    out = tmp_path / "t.nc"
    assert main(["transport", "--config", str(cfg), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "MPM" in text and len([ln for ln in text.splitlines() if ln.startswith("  0.")]) == 2
    ds = xr.open_dataset(out)
    assert ds.sizes["case"] == 2 and np.all(np.diff(ds["q_star"].values) > 0)
    assert "q_star_meyer_peter_mueller" in ds and ds.attrs["Conventions"] == "CF-1.10"
    ds.close()
    assert (tmp_path / "t.png").stat().st_size > 1000
    capsys.readouterr()
    assert main(["transport", "--config", str(cfg), "-o", str(out)]) == 2
    assert "--overwrite" in capsys.readouterr().err


def test_config_supplies_a_required_option(tmp_path, capsys):
    cfg = tmp_path / "p.toml"
    cfg.write_text('[profile]\ntau-star = 0.085\nresolution = 5\n')
    out = tmp_path / "p.nc"
    assert main(["profile", "--config", str(cfg), "-o", str(out)]) == 0
    with xr.open_dataset(out) as ds:
        assert ds.attrs["tau_star"] == pytest.approx(0.085, rel=1e-3)


def test_unknown_config_key_is_named(tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text("slop = 0.02\n")
    assert main(["profile", "--config", str(cfg), "--tau-star", "0.1"]) == 2
    assert "unknown key 'slop'" in capsys.readouterr().err


def test_entry_point_installed():
    out = subprocess.run([sys.executable, "-m", "validation.cli", "--version"],
                         capture_output=True, text=True)
    assert out.returncode == 0 and "grainflow" in out.stdout
