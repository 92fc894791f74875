"""``grainflow validate``: the case registry, the run/compare protocol of every case, the table."""
import importlib
import inspect
import re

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


def _err(capsys) -> str:
    return capsys.readouterr().err


def test_unknown_case_and_preset_are_refused(capsys):
    assert main(["validate", "no_such_case"]) == 2
    assert "must be one of" in _err(capsys)
    assert main(["validate", "turbulent_channel", "--preset", "huge"]) == 2
    assert "--preset" in _err(capsys)


def test_tiny_run_writes_dataset_prints_verdicts_and_removes_its_checkpoint(tmp_path, capsys):
    out = tmp_path / "tc.nc"
    ck = tmp_path / "tc.ckpt"
    assert main(["validate", "turbulent_channel", "--preset", "tiny", "-o", str(out),
                 "--checkpoint", str(ck)]) == 0
    text = capsys.readouterr().out
    assert str(out) in text
    row = next(ln for ln in text.splitlines() if ln.startswith("slip_log_region_max_error"))
    assert row.split()[2:] == ["0.05", "ok"]            # the limit and the verdict
    with xr.open_dataset(out) as ds:
        assert "compare_slip_max_error" in ds.attrs and "grainflow validate" in ds.attrs["history"]
        assert ds.attrs["compare_slip_log_region_max_error_limit"] == 0.05
        assert not any(k.startswith("error_") for k in ds.attrs)
    from validation.cases.turbulent_channel import checkpoint_files
    assert not any(p.exists() for p in checkpoint_files(ck))
    assert main(["validate", "turbulent_channel", "--preset", "tiny", "-o", str(out)]) == 2
    assert "exists" in _err(capsys)
    assert main(["validate", "turbulent_channel", "--preset", "tiny", "-o", str(out),
                 "--overwrite", "--checkpoint", str(ck), "--keep-checkpoint"]) == 0
    assert all(p.exists() for p in checkpoint_files(ck))


def test_error_table_marks_limits():
    t = commands.error_table({"a": 0.01, "b": 0.5, "c_1": 0.3, "d": 1.0},
                             {"a": 0.02, "b": 0.1, "c_*": 0.2})
    lines = t.splitlines()
    assert lines[1].endswith("ok") and lines[2].endswith("FAIL") and lines[3].endswith("FAIL")
    assert lines[4].split() == ["d", "1"]                  # no limit, no verdict
    assert commands.verdicts({"a": 0.01, "d": 1.0}, {"a": 0.02}) == {"a": True}


def test_settings_are_read_as_toml_values_else_strings():
    from validation.cases import wwf_bedload
    got = commands.parse_settings("wwf_bedload", wwf_bedload,
                                  ["tau_star=0.085", "lx=16", "window=[1.0, 4.0]",
                                   "initial_state=runs/a.npz", "group=\"S010\"",
                                   "progress=true"])
    assert got == {"tau_star": 0.085, "lx": 16, "window": [1.0, 4.0],
                   "initial_state": "runs/a.npz", "group": "S010", "progress": True}


def test_bad_settings_are_refused_with_names(capsys):
    assert main(["validate", "turbulent_channel", "--preset", "tiny", "--set", "lx=2"]) == 2
    assert "takes no settings" in _err(capsys)
    assert main(["validate", "wwf_bedload", "--preset", "tiny", "--set", "lx"]) == 2
    assert "must be KEY=VALUE" in _err(capsys)
    assert main(["validate", "wwf_bedload", "--preset", "tiny", "--set", "resume=a.npz"]) == 2
    assert "use the option --resume" in _err(capsys)


def test_a_bad_setting_value_names_the_parameter(tmp_path, capsys):
    args = ["validate", "wwf_bedload", "--preset", "tiny", "-o", str(tmp_path / "w.nc")]
    assert main(args + ["--set", "lx=-1"]) == 2
    assert re.search(r"lx = -1: must be in \[2, 1000\]", _err(capsys))
    assert main(args + ["--set", "no_such=1"]) == 2
    assert re.search("overrides .*'no_such'.*not parameters", _err(capsys))


def test_settings_from_a_config_file(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[validate]\nset = ["lx=-1"]\n')
    assert main(["validate", "wwf_bedload", "--preset", "tiny", "-o", str(tmp_path / "w.nc"),
                 "--config", str(cfg)]) == 2
    assert "lx = -1: must be in" in _err(capsys)
