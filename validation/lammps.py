"""Driving LAMMPS (the optional ``bench-dem`` extra: ``pip install 'lammps[mpi]'``) for the
DEM cross-checks and benchmarks: data file, ``gran/hooke/history`` input, run, dump reading.

LAMMPS runs as a subprocess (the ``lmp`` executable of the PyPI wheel) with the wheel's
``lib/`` on ``LD_LIBRARY_PATH`` set before it starts (the MPI library is found only then),
serially or on several MPI ranks with ``mpiexec``; one OpenMP thread per rank.
"""
from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np


def available() -> bool:
    """True if the ``lammps`` Python package (and so its ``lmp`` executable) is installed."""
    return importlib.util.find_spec("lammps") is not None and lmp_executable() is not None


def lmp_executable() -> str | None:
    spec = importlib.util.find_spec("lammps")
    if spec is not None and spec.origin:
        cand = Path(spec.origin).parent / "lmp"
        if cand.exists():
            return str(cand)
    exe = Path(sys.prefix) / "bin" / "lmp"
    return str(exe) if exe.exists() else shutil.which("lmp")


def _env() -> dict:
    env = dict(os.environ)
    lib = str(Path(sys.prefix) / "lib")
    env["LD_LIBRARY_PATH"] = lib + (":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
    env["OMP_NUM_THREADS"] = "1"
    return env


@dataclass(frozen=True, kw_only=True)
class HookeSetup:
    """One ``gran/hooke/history`` system: grains of one type, optional flat floor at z = 0."""

    kn: float
    kt: float
    gamma_n: float        # 1/s, grain-grain (LAMMPS multiplies by meff)
    mu: float
    dt: float
    skin: float
    box_lo: tuple
    box_hi: tuple
    periodic: tuple
    gravity: tuple = (0.0, 0.0, 0.0)
    floor_gamma_n: float | None = None   # 1/s; None: no floor wall
    floor_mu: float = 0.0
    limit_damping: bool = True


def _f(v) -> str:
    """A number as LAMMPS reads it back exactly (17 significant digits)."""
    return repr(float(v))


def write_data(path, x, radius, mass, v=None, w=None, box_lo=(0, 0, 0), box_hi=(1, 1, 1)):
    """A ``atom_style sphere`` data file; every number written with 17 significant digits."""
    n = len(x)
    v = np.zeros((n, 3)) if v is None else v
    w = np.zeros((n, 3)) if w is None else w
    dens = mass / (4.0 / 3.0 * np.pi * radius ** 3)
    lines = ["grainflow -> LAMMPS", "", f"{n} atoms", "1 atom types", ""]
    for a, ax in enumerate("xyz"):
        lines.append(f"{_f(box_lo[a])} {_f(box_hi[a])} {ax}lo {ax}hi")
    lines += ["", "Atoms # sphere", ""]
    lines += [f"{i + 1} 1 {_f(2 * radius[i])} {_f(dens[i])} {_f(x[i, 0])} {_f(x[i, 1])} {_f(x[i, 2])}" for i in range(n)]
    lines += ["", "Velocities", ""]
    lines += [f"{i + 1} {_f(v[i, 0])} {_f(v[i, 1])} {_f(v[i, 2])} {_f(w[i, 0])} {_f(w[i, 1])} {_f(w[i, 2])}" for i in range(n)]
    Path(path).write_text("\n".join(lines) + "\n")


def input_script(s: HookeSetup, data_file: str, steps: int, *, masses=None, dump_every=0,
                 dump_file="dump.txt", final_dump="final.txt", thermo=0) -> str:
    """The LAMMPS input: masses are set exactly (``set atom``) so contacts agree to round-off."""
    bnd = " ".join("p" if p else "f" for p in s.periodic)
    lim = " limit_damping" if s.limit_damping else ""
    g = np.asarray(s.gravity, float)
    out = ["units si", "atom_style sphere", "atom_modify map array", f"boundary {bnd}", "comm_modify vel yes",
           f"read_data {data_file}"]
    if masses is not None:
        out += [f"set atom {i + 1} mass {_f(m)}" for i, m in enumerate(masses)]
    out += [f"pair_style gran/hooke/history {_f(s.kn)} {_f(s.kt)} {_f(s.gamma_n)} 0.0 {_f(s.mu)} 0{lim}",
            "pair_coeff * *", f"neighbor {_f(s.skin)} bin", "neigh_modify delay 0 every 1 check yes",
            f"timestep {_f(s.dt)}", "fix integ all nve/sphere"]
    if s.floor_gamma_n is not None:
        # the granular-model form of the same law: in LAMMPS 22Jul2025 the classic
        # 'wall/gran hooke/history' builds almost no tangential spring force (its classic
        # tangential model was reworked upstream later); this form matches grainflow's wall
        # to round-off tangentially and to 1e-4 in the normal force
        out.append(f"fix floor all wall/gran granular hooke {_f(s.kn)} {_f(s.floor_gamma_n)} damping mass_velocity "
                   f"tangential linear_history {_f(s.kt)} 0.0 {_f(s.floor_mu)}{lim} zplane 0.0 NULL")
    gn = float(np.linalg.norm(g))
    if gn > 0:
        out.append(f"fix grav all gravity {_f(gn)} vector {_f(g[0] / gn)} {_f(g[1] / gn)} {_f(g[2] / gn)}")
    if thermo:
        out.append(f"thermo {thermo}")
    if dump_every:
        out += [f"dump d all custom {dump_every} {dump_file} id x y z fx fy fz tqx tqy tqz",
                "dump_modify d sort id format float %.17g"]
    out += [f"run {steps}",
            f"write_dump all custom {final_dump} id x y z vx vy vz modify sort id format float %.17g"]
    return "\n".join(out) + "\n"


def run(workdir, script: str, *, ranks: int = 1, timeout: float | None = None) -> dict:
    """Run the script; returns ``{'loop_time': s, 'log': text}`` (loop time from the log)."""
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.lmp").write_text(script)
    exe = lmp_executable()
    if exe is None:
        raise RuntimeError("LAMMPS is not installed (pip install 'lammps[mpi]')")
    cmd = [exe, "-in", "in.lmp", "-log", "log.lammps", "-screen", "none"]
    if ranks > 1:
        mpiexec = Path(sys.prefix) / "bin" / "mpiexec"
        cmd = [str(mpiexec) if mpiexec.exists() else "mpiexec", "-n", str(ranks)] + cmd
    proc = subprocess.run(cmd, cwd=workdir, env=_env(), capture_output=True, text=True, timeout=timeout)
    log = (workdir / "log.lammps").read_text() if (workdir / "log.lammps").exists() else ""
    if proc.returncode != 0:
        hint = (" (the wheel's MPI library is missing: pip install 'lammps[mpi]')"
                if "libmpi" in proc.stderr else "")
        raise RuntimeError(f"LAMMPS failed ({proc.returncode}){hint}: {proc.stderr[-2000:]}\n{log[-2000:]}")
    m = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", log)
    return {"loop_time": float(m[-1][0]) if m else float("nan"), "log": log}


def read_dump(path) -> list[dict[str, np.ndarray]]:
    """All frames of a custom text dump as dicts of columns (sorted by id)."""
    frames = []
    lines = Path(path).read_text().splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            n = int(lines[i + 3])
            cols = lines[i + 8].split()[2:]
            rows = np.array([list(map(float, ln.split())) for ln in lines[i + 9:i + 9 + n]]).reshape(n, len(cols))
            frame = {c: rows[:, k] for k, c in enumerate(cols)}
            frame["step"] = step
            frames.append(frame)
            i += 9 + n
        else:
            i += 1
    return frames
