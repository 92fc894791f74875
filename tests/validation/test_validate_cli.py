"""``grainflow validate``: the case registry, the run/compare protocol of every case, the table."""
import importlib
import inspect

import pytest
import xarray as xr

from validation import commands
from validation.cases import CASES
from validation.cli import main


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_registered_case_follows_the_protocol(name):
    mod = importlib.import_module(CASES[name])
    assert set(mod.PRESETS) == {"tiny", "compact", "full"}
    assert "preset" in inspect.signature(mod.run).parameters
    assert callable(mod.compare)


def test_list_names_every_case(capsys):
    assert main(["validate", "--list"]) == 0
    out = capsys.readouterr().out
    for name in CASES:
        assert name in out


def test_unknown_case_and_preset_are_refused():
    with pytest.raises(SystemExit, match="must be one of"):
        main(["validate", "no_such_case"])


def test_tiny_run_writes_dataset_and_prints_errors(tmp_path, capsys):
    out = tmp_path / "tc.nc"
    main(["validate", "turbulent_channel", "--preset", "tiny", "-o", str(out)])
    text = capsys.readouterr().out
    assert "slip_max_error" in text and str(out) in text
    ds = xr.open_dataset(out)
    assert "error_slip_max_error" in ds.attrs and "grainflow validate" in ds.attrs["history"]
    ds.close()
    with pytest.raises(SystemExit, match="exists"):
        main(["validate", "turbulent_channel", "--preset", "tiny", "-o", str(out)])


def test_error_table_marks_limits():
    t = commands.error_table({"a": 0.01, "b": 0.5}, {"a": 0.02, "b": 0.1})
    lines = t.splitlines()
    assert lines[1].endswith("ok") and lines[2].endswith("FAIL")


def test_settings_are_read_as_toml_values_else_strings():
    from validation.cases import wwf_bedload
    got = commands.parse_settings("wwf_bedload", wwf_bedload,
                                  ["tau_star=0.085", "lx=16", "window=[1.0, 4.0]",
                                   "initial_state=runs/a.npz", "group=\"S010\"",
                                   "progress=true"])
    assert got == {"tau_star": 0.085, "lx": 16, "window": [1.0, 4.0],
                   "initial_state": "runs/a.npz", "group": "S010", "progress": True}


def test_bad_settings_are_refused_with_names():
    with pytest.raises(SystemExit, match="takes no settings"):
        main(["validate", "turbulent_channel", "--preset", "tiny", "--set", "lx=2"])
    with pytest.raises(SystemExit, match="must be KEY=VALUE"):
        main(["validate", "wwf_bedload", "--preset", "tiny", "--set", "lx"])
    with pytest.raises(SystemExit, match="use the option --resume"):
        main(["validate", "wwf_bedload", "--preset", "tiny", "--set", "resume=a.npz"])


def test_a_bad_setting_value_names_the_parameter(tmp_path):
    with pytest.raises(SystemExit, match=r"lx = -1: must be in \[2, 1000\]"):
        main(["validate", "wwf_bedload", "--preset", "tiny", "-o", str(tmp_path / "w.nc"),
              "--set", "lx=-1"])
    with pytest.raises(SystemExit, match="overrides .*'no_such'.*not parameters"):
        main(["validate", "wwf_bedload", "--preset", "tiny", "-o", str(tmp_path / "w.nc"),
              "--set", "no_such=1"])


def test_settings_from_a_config_file(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[validate]\nset = ["lx=-1"]\n')
    with pytest.raises(SystemExit, match=r"lx = -1: must be in"):
        main(["validate", "wwf_bedload", "--preset", "tiny", "-o", str(tmp_path / "w.nc"),
              "--config", str(cfg)])
