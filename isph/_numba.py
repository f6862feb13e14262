"""Numba flags in one place.

Every compiled kernel in isph is decorated with :func:`njit` (serial) or
:func:`pnjit` (``parallel=True``).  ``fastmath`` stays off: float64 results must not
depend on reassociation, so that runs are reproducible and restarts are bitwise.

Hot kernels are compiled twice from one Python body, serially and with ``parallel=True``
(:class:`Dual`).  Waking the worker threads costs microseconds on an idle machine but
a scheduler time slice (milliseconds) on a busy one, which is more than a whole loop on
a small problem: so below ``PARALLEL_MIN_WORK`` pairs (or matrix entries), or on one
thread, the serial variant runs; above it a :class:`Dual` times its calls and runs the
variant that has been faster per unit of work lately (an exponential average, the other
variant re-tried every ``PROBE_EVERY`` calls; a variant's first call in a process is not
timed, since it may include its JIT compilation).  The averages are kept per problem size
(work rounded to a power of two) and thread count: a thread wake-up is a fixed cost, so
a cost per unit of work learnt on a small problem (a warm-up, a tiny test scene) says
nothing about a large one — with one shared average, the warm-up left the parallel
variants looking 3–25× slower per pair and a 50,000-particle 3D drop never ran them.  Every dual kernel computes the same
bits in both variants (sums run over chunks fixed by the problem size, never by the
thread count), so this choice changes only the speed.  ``FORCE`` ("serial",
"parallel" or None) overrides it (benchmarks).
"""
import time
import types

import numba

FLAGS = dict(cache=True, fastmath=False, nogil=True, error_model="numpy")

PARALLEL_MIN_WORK = 200_000  # pairs (or matrix entries) below which a loop runs serially


def njit(*args, **kw):
    opts = dict(FLAGS)
    opts.update(kw)
    return numba.njit(*args, **opts)


def pnjit(*args, **kw):
    opts = dict(FLAGS, parallel=True)
    opts.update(kw)
    return numba.njit(*args, **opts)


prange = numba.prange

def _renamed(fn, suffix):
    """``fn`` under its own qualname (``qualname + suffix``), so that each compiled
    variant has its own on-disk cache entry.

    Numba's on-disk cache names its files after the qualname and first line, and its
    index key (signature, CPU, bytecode) does not include ``parallel``: two
    ``cache=True`` dispatchers of one function share one entry, and whichever variant
    compiled first is what both load, in this process and every later one.  Until
    these copies existed, every "parallel" kernel of isph ran the serial code or the
    other way round (1 → 2 threads: 1.03× per step).  Both variants are renamed, so
    that cache files written before the fix (under the plain qualname) are never
    read.  tests/test_numba_cache.py guards it."""
    g = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + suffix,
                           fn.__defaults__, fn.__closure__)
    g.__qualname__ = fn.__qualname__ + suffix
    g.__module__ = fn.__module__
    g.__doc__ = fn.__doc__
    g.__kwdefaults__ = fn.__kwdefaults__
    return g


PROBE_EVERY = 16  # calls between re-tries of the currently slower variant
FORCE = None      # "serial" | "parallel" | None (adaptive)


class Dual:
    """Serial and parallel compilations of one kernel body (``prange`` is ``range`` in
    the serial one), with the choice between them described in the module docstring.
    ``d[0]``, ``d[1]``: the serial and parallel dispatchers."""

    def __init__(self, fn):
        self.variants = (njit(_renamed(fn, "__serial")),
                         pnjit(_renamed(fn, "__parallel")))
        self.costs = {}  # (log2 work, threads) -> [serial, parallel] s per unit of work
        self.calls = 0
        # the first call of each variant in a process is not timed: it may include the
        # JIT compilation (a cold cache), seconds that would make that variant look
        # slower than it is for many calls (until probes average it out)
        self.warmed = [False, False]
        self.__doc__ = fn.__doc__
        self.__name__ = fn.__name__

    def __getitem__(self, k):
        return self.variants[k]

    def __iter__(self):
        return iter(self.variants)

    def choose(self, work, threshold=None):
        thr = PARALLEL_MIN_WORK if threshold is None else threshold
        if FORCE is not None:
            return 1 if FORCE == "parallel" and numba.get_num_threads() > 1 else 0
        if work < thr or numba.get_num_threads() == 1:
            return 0
        self.calls += 1
        cost = self._cost(work)
        for k in (1, 0):
            if cost[k] is None:
                return k
        best = 0 if cost[0] <= cost[1] else 1
        return 1 - best if self.calls % PROBE_EVERY == 0 else best

    def _cost(self, work):
        key = (max(int(work), 1).bit_length(), numba.get_num_threads())
        c = self.costs.get(key)
        if c is None:
            c = self.costs[key] = [None, None]
        return c

    def __call__(self, work, *args, threshold=None, units=None):
        """Run on ``args``; ``work`` (pairs, entries) picks and normalises.  ``units``:
        optional function of the result giving a further work factor (e.g. CG
        iterations + 1)."""
        return self.run(self.choose(work, threshold), work, *args, units=units)

    def run(self, k, work, *args, units=None):
        """Run variant k (0 serial, 1 parallel) and update its cost."""
        t0 = time.perf_counter()
        res = self.variants[k](*args)
        dt = time.perf_counter() - t0
        if not self.warmed[k]:
            self.warmed[k] = True
            return res
        w = max(work, 1) * (units(res) if units is not None else 1)
        c = dt / w
        cost = self._cost(work)
        old = cost[k]
        cost[k] = c if old is None else 0.7 * old + 0.3 * c
        return res


def dual(fn):
    """A :class:`Dual` of ``fn``."""
    return Dual(fn)


def pick(variants, work, threshold=None):
    """The variant a :class:`Dual` would run now (no timing), or for a plain
    (serial, parallel) pair: serial below the threshold or on one thread."""
    if isinstance(variants, Dual):
        return variants[variants.choose(work, threshold)]
    thr = PARALLEL_MIN_WORK if threshold is None else threshold
    if work < thr or numba.get_num_threads() == 1:
        return variants[0]
    return variants[1]


def set_threads(n):
    """Set numba's thread count (Snakemake does not do this for us)."""
    n = max(1, min(int(n), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    return n
