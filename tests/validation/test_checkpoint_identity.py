"""A checkpoint records its run (case, preset, every parameter); a resume of another run is
refused naming what differs, and a file that is not a checkpoint gives a named error."""
import numpy as np
import pytest

from discrete.simulation import (CheckpointError, CheckpointMismatch, Simulation,
                                 identity_differences, load_checkpoint, save_checkpoint)
from validation.cases import wwf_bedload as W
from validation.cli import main


class Counter:
    """The smallest model: a counter and its clock."""

    def __init__(self, dt=0.1):
        self.time, self.iteration, self.dt, self.x = 0.0, 0, dt, np.zeros(3)

    def step(self):
        self.iteration += 1
        self.time += self.dt
        self.x += 1.0

    def get_state(self):
        return {"time": self.time, "iteration": self.iteration, "x": self.x}

    def set_state(self, s):
        self.time, self.iteration, self.x = float(s["time"]), int(s["iteration"]), s["x"].copy()


def test_simulation_resumes_its_own_run_and_refuses_another(tmp_path):
    ck = tmp_path / "c.ckpt"
    run = {"case": "counter", "preset": "tiny", "rate": 1.0, "box": (2, 3)}
    Simulation(Counter(), stop_iteration=5, checkpoint_path=ck, identity=run).run()
    same = Simulation(Counter(), stop_iteration=8, identity=dict(run, box=[2, 3])).run(resume=ck)
    assert same.model.iteration == 8 and np.all(same.model.x == 8.0)
    with pytest.raises(CheckpointMismatch, match=r"rate = 1.0 in the checkpoint, 2.0 now"):
        Simulation(Counter(), stop_iteration=8, identity=dict(run, rate=2.0)).run(resume=ck)
    with pytest.raises(CheckpointMismatch, match=r"preset = 'tiny' in the checkpoint, 'full'"):
        Simulation(Counter(), stop_iteration=8, identity=dict(run, preset="full")).run(resume=ck)
    bare = tmp_path / "bare.ckpt"
    save_checkpoint(bare, Counter().get_state())
    with pytest.raises(CheckpointMismatch, match="records no run"):
        load_checkpoint(bare, identity=run)


def test_differences_name_added_and_removed_keys():
    diffs = identity_differences({"a": 1, "b": 2}, {"a": 1, "c": 3})
    assert diffs == ["b = 2 in the checkpoint, (absent) now", "c = (absent) in the checkpoint, 3 now"]


def test_garbage_and_unfitting_files_raise_named_errors(tmp_path):
    junk = tmp_path / "junk.ckpt"
    junk.write_bytes(b"\x00not a checkpoint at all")
    with pytest.raises(CheckpointError, match="not a grainflow checkpoint"):
        load_checkpoint(junk)
    empty = tmp_path / "state.ckpt"
    save_checkpoint(empty, {"unrelated": np.zeros(2)})
    with pytest.raises(CheckpointError, match="does not fit this model"):
        Simulation(Counter(), stop_iteration=2).run(resume=empty)


def _checkpoint_of(path, identity):
    save_checkpoint(path, {"iteration": 0}, identity=identity)
    return path


@pytest.mark.parametrize("identity, differing", [
    (W.run_identity("tiny", restitution=0.5), "restitution = 0.5 in the checkpoint, 0.93 now"),
    (W.run_identity("compact"), "preset = 'compact' in the checkpoint, 'tiny' now"),
    ({"case": "turbulent_channel", "preset": "tiny", "walls": "no_slip"},
     "case = 'turbulent_channel' in the checkpoint, 'wwf_bedload' now"),
])
def test_validate_refuses_to_resume_another_run(identity, differing, tmp_path, capsys):
    ck = _checkpoint_of(tmp_path / "other.ckpt", identity)
    out = tmp_path / "w.nc"
    assert main(["validate", "wwf_bedload", "--preset", "tiny", "--resume", str(ck),
                 "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("grainflow: error: checkpoint")
    assert differing in err[0]
    assert not out.exists()


def test_validate_refuses_a_changed_setting_on_resume(tmp_path, capsys):
    ck = _checkpoint_of(tmp_path / "w.ckpt", W.run_identity("tiny"))
    assert main(["validate", "wwf_bedload", "--preset", "tiny", "--resume", str(ck),
                 "--set", "restitution=0.5", "-o", str(tmp_path / "w.nc")]) == 2
    assert "restitution = 0.93 in the checkpoint, 0.5 now" in capsys.readouterr().err


def test_validate_refuses_a_garbage_checkpoint(tmp_path, capsys):
    junk = tmp_path / "junk.ckpt"
    junk.write_text("garbage\n")
    assert main(["validate", "wwf_bedload", "--preset", "tiny", "--resume", str(junk),
                 "-o", str(tmp_path / "w.nc")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a grainflow checkpoint" in err[0]
