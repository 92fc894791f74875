"""Materials and per-material-pair contact properties (grain-grain, grain-wall, grain-wheel)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from .contacts import cohesion_law, normal_law, tangential_law


def _check(name: str, value, ok: bool, allowed: str):
    if not ok:
        raise ValueError(f"{name} = {value!r}: must be {allowed}")


def _finite_positive(name, value):
    _check(name, value, isinstance(value, (int, float)) and math.isfinite(value) and value > 0,
           "a finite number > 0")


@dataclass(frozen=True, kw_only=True)
class Material:
    """A solid material; ``density`` in kg/m^3."""

    name: str
    density: float

    def __post_init__(self):
        _check("name", self.name, isinstance(self.name, str) and self.name != "", "a non-empty string")
        _finite_positive("density", self.density)


@dataclass(frozen=True, kw_only=True)
class ContactPair:
    """Contact properties of one material pair.

    kn, kt
        normal and tangential spring stiffness (N/m); ``kt`` defaults to ``2/7 kn``.
    restitution
        dry normal restitution coefficient ``e`` in (0, 1]; the dashpot follows from it,
        ``kn`` and each pair's effective mass (see :meth:`damping_ratio`).
    friction
        Coulomb coefficient ``mu_p`` >= 0.
    cohesion_energy
        well depth ``epsilon`` (J) of the Lennard-Jones overlay for this pair (0: none);
        typically ``2e-9`` when cohesion is on.
    """

    kn: float
    restitution: float
    friction: float
    kt: float | None = None
    cohesion_energy: float = 0.0

    def __post_init__(self):
        _finite_positive("kn", self.kn)
        if self.kt is None:
            object.__setattr__(self, "kt", 2.0 / 7.0 * self.kn)
        _check("kt", self.kt, math.isfinite(self.kt) and self.kt >= 0, "a finite number >= 0")
        _check("restitution", self.restitution, 0 < self.restitution <= 1, "in (0, 1]")
        _check("friction", self.friction, math.isfinite(self.friction) and self.friction >= 0,
               "a finite number >= 0")
        _check("cohesion_energy", self.cohesion_energy,
               math.isfinite(self.cohesion_energy) and self.cohesion_energy >= 0,
               "a finite number >= 0 (J)")


@dataclass(frozen=True, kw_only=True)
class Interactions:
    """Materials (index = position) and the contact properties of every pair that can meet.

    ``pairs`` maps ``(name_a, name_b)`` (either order) to a :class:`ContactPair`.  Pairs
    that never meet (e.g. a wheel's inner particles and the grains) may be omitted; a
    missing pair raises when two such bodies are found in contact range.
    """

    materials: tuple[Material, ...]
    pairs: Mapping[tuple[str, str], ContactPair]
    normal_law: str = "hooke"
    tangential_law: str = "history"
    cohesion_law: str = "none"
    cohesion_d_mean: float | None = None
    cohesion_cut: float = 2.5
    _index: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        mats = tuple(self.materials)
        _check("materials", self.materials, len(mats) > 0 and all(isinstance(m, Material) for m in mats),
               "a non-empty sequence of Material")
        names = [m.name for m in mats]
        _check("materials", names, len(set(names)) == len(names), "uniquely named")
        object.__setattr__(self, "materials", mats)
        object.__setattr__(self, "_index", {n: i for i, n in enumerate(names)})
        for key, cp in self.pairs.items():
            _check("pairs", key, isinstance(key, tuple) and len(key) == 2 and all(k in self._index for k in key),
                   f"keyed by pairs of material names from {names}")
            _check(f"pairs[{key!r}]", cp, isinstance(cp, ContactPair), "a ContactPair")
        normal_law(self.normal_law)
        tangential_law(self.tangential_law)
        coh = cohesion_law(self.cohesion_law)
        if coh.active:
            _finite_positive("cohesion_d_mean", self.cohesion_d_mean)
        _check("cohesion_cut", self.cohesion_cut, self.cohesion_cut > 2.0 ** (1 / 6),
               "> 2^(1/6) (in units of cohesion_d_mean)")

    def index(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise ValueError(f"material = {name!r}: unknown; known: {', '.join(self._index)}") from None

    def pair(self, a: str, b: str) -> ContactPair | None:
        return self.pairs.get((a, b), self.pairs.get((b, a)))

    @property
    def sigma(self) -> float:
        """LJ length with the potential minimum at ``cohesion_d_mean``."""
        return (self.cohesion_d_mean or 0.0) / 2.0 ** (1.0 / 6.0)

    @property
    def cohesion_rcut(self) -> float:
        return self.cohesion_cut * (self.cohesion_d_mean or 0.0) if cohesion_law(self.cohesion_law).active else 0.0

    def tables(self) -> dict[str, np.ndarray]:
        """Per-material-pair arrays for the kernels (``defined`` = 0 where no pair is given)."""
        n = len(self.materials)
        law = normal_law(self.normal_law)
        out = {k: np.zeros((n, n)) for k in ("kn", "kt", "zeta", "mu", "eps")}
        out["defined"] = np.zeros((n, n), dtype=np.int8)
        for a in range(n):
            for b in range(n):
                cp = self.pair(self.materials[a].name, self.materials[b].name)
                if cp is None:
                    continue
                out["kn"][a, b] = cp.kn
                out["kt"][a, b] = cp.kt
                out["zeta"][a, b] = law.damping_ratio(cp.restitution)
                out["mu"][a, b] = cp.friction
                out["eps"][a, b] = cp.cohesion_energy if cohesion_law(self.cohesion_law).active else 0.0
                out["defined"][a, b] = 1
        return out
