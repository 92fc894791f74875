"""The command line's one error path: bad input gives exit status 2 and one line on stderr
naming the parameter, never a traceback; Ctrl-C gives 130; a failure while plotting says
what was written."""
import subprocess
import sys

import pytest

from validation.cli import main

BAD_NUMBERS = ("-1", "0", "nan", "inf")

CONTINUUM_NUMERIC = ("--slope", "--diameter", "--density", "--fluid-density", "--viscosity",
                     "--bed", "--resolution", "--tau-star")
CREEP_NUMERIC = ("--top", "--fluidity-top", "--A", "--I0", "--resolution")


def _one_error_line(capsys, *names):
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1, cap.err
    line = lines[0]
    assert line.startswith("grainflow: error: "), line
    assert "Traceback" not in cap.err + cap.out
    for name in names:
        assert name in line, line
    return line


@pytest.fixture(scope="module")
def forcing(tmp_path_factory):
    from continuum.dataset import write_dataset
    from continuum.mixture import steady_state
    path = tmp_path_factory.mktemp("forcing") / "profile.nc"
    write_dataset(steady_state(tau_star=0.085, resolution=5), path)
    return path


@pytest.mark.parametrize("value", BAD_NUMBERS)
@pytest.mark.parametrize("option", CONTINUUM_NUMERIC + ("--processes",))
def test_transport_refuses_every_bad_number(option, value, tmp_path, capsys):
    out = tmp_path / "t.nc"
    assert main(["transport", option, value, "-o", str(out)]) == 2
    _one_error_line(capsys, option)
    assert not out.exists()


@pytest.mark.parametrize("value", BAD_NUMBERS)
@pytest.mark.parametrize("option", CONTINUUM_NUMERIC)
def test_profile_refuses_every_bad_number(option, value, tmp_path, capsys):
    args = ["profile", "-o", str(tmp_path / "p.nc")]
    if option != "--tau-star":
        args += ["--tau-star", "0.085"]
    assert main(args + [option, value]) == 2
    _one_error_line(capsys, option)


@pytest.mark.parametrize("value", BAD_NUMBERS)
@pytest.mark.parametrize("option", CREEP_NUMERIC)
def test_creep_refuses_every_bad_number(option, value, forcing, tmp_path, capsys):
    out = tmp_path / "c.nc"
    assert main(["creep", "--forcing", str(forcing), option, value, "-o", str(out)]) == 2
    _one_error_line(capsys, option)
    assert not out.exists()


@pytest.mark.parametrize("text", ["0.1:0.2", "a,b", "0.1:0.2:0", "0.1:0.2:x", ""])
def test_malformed_tau_star(text, capsys):
    assert main(["transport", "--tau-star", text]) == 2
    _one_error_line(capsys, "--tau-star")


@pytest.mark.parametrize("value", ["-1", "nan", "inf"])
def test_validate_refuses_a_bad_setting(value, tmp_path, capsys):
    assert main(["validate", "wwf_bedload", "--preset", "tiny", "-o", str(tmp_path / "w.nc"),
                 "--set", f"tau_star={value}"]) == 2
    _one_error_line(capsys, "tau_star")


def test_abbreviated_options_are_refused(capsys):
    assert main(["transport", "--slop", "0.02"]) == 2
    _one_error_line(capsys, "--slop")


def test_missing_and_foreign_input_files(tmp_path, capsys):
    assert main(["creep", "--forcing", str(tmp_path / "none.nc")]) == 2
    _one_error_line(capsys, "--forcing", "no such file")
    text = tmp_path / "notes.nc"
    text.write_text("not a netCDF file\n")
    assert main(["creep", "--forcing", str(text), "-o", str(tmp_path / "c.nc")]) == 2
    _one_error_line(capsys, "--forcing", "not a netCDF")
    import xarray as xr
    other = tmp_path / "other.nc"
    xr.Dataset({"a": ("x", [1.0])}).to_netcdf(other)
    assert main(["creep", "--forcing", str(other), "-o", str(tmp_path / "c.nc")]) == 2
    _one_error_line(capsys, "--forcing", "phi")
    assert main(["transport", "--config", str(tmp_path / "none.toml")]) == 2
    _one_error_line(capsys, "--config", "no such file")
    assert main(["validate", "wwf_bedload", "--preset", "tiny",
                 "--resume", str(tmp_path / "none.ckpt")]) == 2
    _one_error_line(capsys, "--resume", "no such file")


@pytest.mark.parametrize("content, names", [
    ('overwrite = "no"\n', ["'overwrite'", "boolean"]),
    ('slope = "0.02"\n', ["'slope'", "a number"]),
    ('processes = 1.5\n', ["'processes'", "an integer"]),
    ('drag = 3\n', ["'drag'", "a string"]),
    ('drag = "stokes"\n', ["'drag'", "must be one of"]),
    ('[transprot]\nslope = 0.02\n', ["[transprot]", "transport"]),
    ('slop = 0.02\n', ["'slop'", "known keys"]),
    ('slope = 0.02\n[transport\n', ["--config", "not valid TOML"]),
])
def test_config_file_errors(content, names, tmp_path, capsys):
    cfg = tmp_path / "case.toml"
    cfg.write_text(content)
    out = tmp_path / "t.nc"
    assert main(["transport", "--config", str(cfg), "-o", str(out)]) == 2
    _one_error_line(capsys, *names)
    assert not out.exists()


@pytest.mark.parametrize("command, wrong_type", [
    ("transport", ('bed = "10"', "a number")),
    ("profile", ('resolution = true', "a number")),
    ("creep", ('top = [1, 2]', "a number")),
    ("validate", ('preset = 3', "a string")),
])
def test_every_subcommand_checks_its_config_file(command, wrong_type, forcing, tmp_path, capsys):
    base = {"transport": [], "profile": ["--tau-star", "0.085"],
            "creep": ["--forcing", str(forcing)], "validate": ["wwf_bedload"]}[command]
    cfg = tmp_path / "c.toml"
    line, expected = wrong_type
    for content, names in ((f"[{command}]\n{line}\n", [line.split()[0], expected]),
                           (f"[{command}]\noverwrite = \"yes\"\n", ["'overwrite'", "boolean"]),
                           ("[nosuch]\nx = 1\n", ["[nosuch]", command])):
        cfg.write_text(content)
        assert main([command, *base, "--config", str(cfg), "-o", str(tmp_path / "o.nc")]) == 2
        _one_error_line(capsys, *names)
    assert not (tmp_path / "o.nc").exists()


def test_string_boolean_never_overwrites(tmp_path, capsys):
    out = tmp_path / "p.nc"
    out.write_text("earlier results")
    cfg = tmp_path / "p.toml"
    cfg.write_text('overwrite = "no"\n')
    assert main(["profile", "--tau-star", "0.085", "--config", str(cfg), "-o", str(out)]) == 2
    assert out.read_text() == "earlier results"
    _one_error_line(capsys, "'overwrite'")


def test_plot_suffix_is_checked_before_any_work(tmp_path, capsys, monkeypatch):
    import continuum.mixture as mixture

    def never(**kw):
        raise AssertionError("solved before the plot name was checked")

    monkeypatch.setattr(mixture, "steady_state", never)
    assert main(["profile", "--tau-star", "0.085", "-o", str(tmp_path / "p.nc"),
                 "--plot", str(tmp_path / "figure")]) == 2
    _one_error_line(capsys, "--plot", ".png")
    assert not (tmp_path / "p.nc").exists()


def test_a_failed_plot_says_what_was_written(tmp_path, capsys, monkeypatch):
    import continuum.plots as plots

    def broken(ds, path, overwrite=False):
        raise RuntimeError("no display")

    monkeypatch.setattr(plots, "plot_profile", broken)
    out = tmp_path / "p.nc"
    assert main(["profile", "--tau-star", "0.085", "--resolution", "5", "-o", str(out)]) == 1
    line = _one_error_line(capsys, f"wrote {out}", "p.png", "no display")
    assert out.exists() and not (tmp_path / "p.png").exists(), line


def test_ctrl_c_gives_one_line_and_status_130(tmp_path, capsys, monkeypatch):
    import continuum.sweep as sweep

    def interrupted(*a, **kw):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep, "transport_curve", interrupted)
    assert main(["transport", "--tau-star", "0.085", "-o", str(tmp_path / "t.nc")]) == 130
    err = capsys.readouterr().err.strip()
    assert err.splitlines()[-1] == "grainflow: interrupted"     # after the progress bar
    assert err.count("grainflow:") == 1 and "Traceback" not in err


def test_the_installed_command_prints_one_line_and_debug_the_traceback(tmp_path):
    cmd = [sys.executable, "-m", "validation.cli", "transport", "--slope", "-0.1",
           "-o", str(tmp_path / "t.nc")]
    plain = subprocess.run(cmd, capture_output=True, text=True)
    assert plain.returncode == 2
    assert plain.stderr.strip().splitlines() == [
        "grainflow: error: --slope = -0.1: must be in (0, 0.2]"]
    debug = subprocess.run(cmd + ["--debug"], capture_output=True, text=True)
    assert debug.returncode != 0 and "Traceback" in debug.stderr
