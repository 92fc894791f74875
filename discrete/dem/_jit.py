"""The numba decorators of the DEM kernels (one place for the compile options).

Threaded kernels come in two compiled flavours, chosen per call by the model: ``k[False]`` is
the serial build (``prange`` runs as ``range``), ``k[True]`` the threaded one.  Small systems
run serially: a thread-pool launch costs more than their whole step, and on a loaded machine
(other processes on the cores) each launch can wait a scheduler quantum.  Each flavour is
compiled on first use only.
"""
import platform
import types

import numba as nb
from llvmlite import ir
from numba.core import cgutils, types as nbtypes
from numba.extending import intrinsic

#: serial kernel / device function; numpy error model: no zero-division branches
jit = nb.njit(cache=True, error_model="numpy")

#: a device function inlined into its callers at the numba IR level (contact pieces, the
#: contact core): no call per contact, and the callers' machine code is optimised across it
jit_inline = nb.njit(cache=True, error_model="numpy", inline="always")

#: spheres below which the threaded flavour is not used
PARALLEL_MIN_SPHERES = 1000


class Dual:
    """A kernel compiled serially and with threads; index with ``use_threads``."""

    def __init__(self, func):
        self.py_func = func
        self.serial = nb.njit(cache=True, error_model="numpy")(func)
        # a renamed copy: numba names cache files after the qualified name, and the two
        # flavours must not load each other's machine code
        twin = types.FunctionType(func.__code__, func.__globals__, func.__name__ + "_threaded",
                                  func.__defaults__, func.__closure__)
        twin.__qualname__ = func.__qualname__ + "_threaded"
        twin.__module__ = func.__module__
        self.threaded = nb.njit(cache=True, parallel=True, error_model="numpy")(twin)
        self.__doc__ = func.__doc__
        self.__name__ = func.__name__

    def __getitem__(self, use_threads: bool):
        return self.threaded if use_threads else self.serial

    def __call__(self, *args):
        return self.serial(*args)


def pjit(func) -> Dual:
    return Dual(func)


def use_threads(n_spheres: int, threads: int | None = None) -> bool:
    """Whether a system of ``n_spheres`` runs the threaded kernels (``threads``: numba's
    thread count when the caller has it; asking numba costs microseconds)."""
    threads = nb.get_num_threads() if threads is None else threads
    return threads > 1 and n_spheres >= PARALLEL_MIN_SPHERES


@jit
def serial_max(a):
    """The largest element of a 1-d array, by a plain loop.  In a ``parallel=True`` kernel,
    ``a.max()`` (and ``np.zeros``) become parallel regions of their own: a region launch and a
    meeting of the threads each (an empty region with three such maxima took about 9 us on
    two threads, without them 2 us).  Called as a function compiled without ``parallel``, it
    stays a loop in the calling thread."""
    m = a[0]
    for i in range(1, a.shape[0]):
        m = max(m, a[i])
    return m


#: whether :func:`cycle_counter` may be called: on x86-64 it is the time-stamp counter
#: (constant rate on current processors, readable from user code); elsewhere LLVM's cycle
#: counter may be a register user code cannot read, so the callers skip it
CYCLES_AVAILABLE = platform.machine().lower() in ("x86_64", "amd64")


@intrinsic
def cycle_counter(typingctx):
    """The processor's cycle counter (``llvm.readcyclecounter``; call only where
    :data:`CYCLES_AVAILABLE`): what each thread's share of a parallel step took, for
    :mod:`discrete.dem.balance`."""
    def codegen(context, builder, signature, args):
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.IntType(64), []),
                                            "llvm.readcyclecounter")
        return builder.call(fn, [])
    return nbtypes.int64(), codegen
