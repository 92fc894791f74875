"""How the registered contact-law pieces reach the kernels: inlined, and cached across runs.

A piece (normal, tangential or cohesion law) is handed to a kernel as a :class:`Piece`
object whose numba type names the law and a digest of its code.  The kernels call the
generic :func:`normal_force` / :func:`tangential_force` / :func:`cohesion_force`; at compile
time these resolve, by the argument's type, to the registered function and are inlined into
the kernel (``inline='always'`` at the numba IR level), so a contact costs no function call.

Why not pass the law function itself: a dispatcher-typed argument is called through a
function call that LLVM does not inline (about 5 ns a contact), and its type does not match
across processes, so the kernels were recompiled in every new process (``cache=True`` never
hit).  A piece's type is its name and code digest: equal across processes (the on-disk cache
hits), different when the law's code changes (the cache is not stale then).
"""
from __future__ import annotations

import hashlib

from numba.core import types
from numba.extending import NativeValue, models, overload, register_model, unbox

#: (kind, name) -> numba dispatcher of the registered law
_FUNCS: dict[tuple[str, str], object] = {}
#: cohesion names whose law never acts (the kernels then skip the cohesion test per pair)
_INACTIVE: set[str] = set()


class PieceType(types.Type):
    """The numba type of one registered piece: ``kind`` law ``name`` with a code digest."""

    def __init__(self, kind: str, law_name: str, digest: str):
        self.kind = kind
        self.law_name = law_name
        self.digest = digest
        super().__init__(name=f"{kind}_law[{law_name}:{digest}]")


register_model(PieceType)(models.OpaqueModel)


@unbox(PieceType)
def _unbox_piece(typ, obj, c):
    return NativeValue(c.context.get_dummy_value())


class Piece:
    """A registered piece as a kernel argument (carries only its numba type)."""

    def __init__(self, kind: str, name: str, func):
        self.kind, self.name, self.func = kind, name, func
        off = "-off" if kind == "cohesion" and name in _INACTIVE else ""
        self._numba_type_ = PieceType(kind, name, _digest(func) + off)

    def __repr__(self):
        return f"Piece({self._numba_type_.name})"


def _digest(func) -> str:
    py = getattr(func, "py_func", func)
    code = py.__code__
    text = (py.__module__ + "." + py.__qualname__).encode() + code.co_code + repr(code.co_consts).encode()
    return hashlib.sha1(text).hexdigest()[:12]


_PIECES: dict[tuple[str, str], Piece] = {}


def register(kind: str, name: str, func, active: bool = True) -> None:
    _FUNCS[(kind, name)] = func
    _PIECES.pop((kind, name), None)
    if kind == "cohesion" and not active:
        _INACTIVE.add(name)


def unregister(kind: str, name: str) -> None:
    _FUNCS.pop((kind, name), None)
    _PIECES.pop((kind, name), None)
    if kind == "cohesion":
        _INACTIVE.discard(name)


def piece(kind: str, name: str) -> Piece:
    """The kernel argument for a registered piece (one object per piece)."""
    if (kind, name) not in _PIECES:
        _PIECES[(kind, name)] = Piece(kind, name, _FUNCS[(kind, name)])
    return _PIECES[(kind, name)]


def _resolve(law, kind):
    if isinstance(law, PieceType) and law.kind == kind:
        return _FUNCS[(kind, law.law_name)]
    return None


# -- the generic calls the kernels make -------------------------------------------------
def normal_force(law, overlap, rinv, rsqinv, vnnr, meff, kn, gamma_n):  # pragma: no cover
    raise NotImplementedError("call from a numba kernel")


def tangential_force(law, s0, s1, s2, vtr1, vtr2, vtr3, delx, dely, delz, rsqinv, fn, kt, dt,
                     update):  # pragma: no cover
    raise NotImplementedError("call from a numba kernel")


def cohesion_force(law, r, eps, sigma, rcut):  # pragma: no cover
    raise NotImplementedError("call from a numba kernel")


def cohesion_active(law):  # pragma: no cover
    raise NotImplementedError("call from a numba kernel")


@overload(normal_force, inline="always")
def _normal_force(law, overlap, rinv, rsqinv, vnnr, meff, kn, gamma_n):
    fn = _resolve(law, "normal")
    if fn is not None:
        def impl(law, overlap, rinv, rsqinv, vnnr, meff, kn, gamma_n):
            return fn(overlap, rinv, rsqinv, vnnr, meff, kn, gamma_n)
        return impl


@overload(tangential_force, inline="always")
def _tangential_force(law, s0, s1, s2, vtr1, vtr2, vtr3, delx, dely, delz, rsqinv, fn, kt, dt, update):
    func = _resolve(law, "tangential")
    if func is not None:
        def impl(law, s0, s1, s2, vtr1, vtr2, vtr3, delx, dely, delz, rsqinv, fn, kt, dt, update):
            return func(s0, s1, s2, vtr1, vtr2, vtr3, delx, dely, delz, rsqinv, fn, kt, dt, update)
        return impl


@overload(cohesion_force, inline="always")
def _cohesion_force(law, r, eps, sigma, rcut):
    fn = _resolve(law, "cohesion")
    if fn is not None:
        def impl(law, r, eps, sigma, rcut):
            return fn(r, eps, sigma, rcut)
        return impl


@overload(cohesion_active, inline="always")
def _cohesion_active(law):
    if _resolve(law, "cohesion") is not None:
        active = law.law_name not in _INACTIVE
        return lambda law: active
