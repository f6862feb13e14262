"""Numba flags in one place.

Every compiled kernel in isph is decorated with :func:`njit` (serial) or
:func:`pnjit` (``parallel=True``).  ``fastmath`` stays off: float64 results must not
depend on reassociation, so that runs are reproducible and restarts are bitwise.

Hot kernels are compiled twice from one Python body, serially and with ``parallel=True``
(:func:`dual`): on a small problem, or a machine whose cores are busy, waking the
worker threads for a few-millisecond loop costs more than it saves, so
:func:`pick` takes the serial variant below ``PARALLEL_MIN_WORK`` pairs (or matrix
entries) and whenever numba runs on one thread.
"""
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


def dual(fn):
    """(serial, parallel) compilations of one kernel body (``prange`` is ``range`` in
    the serial one)."""
    return njit(fn), pnjit(fn)


def pick(variants, work, threshold=None):
    """The serial variant for ``work`` < threshold pairs or a single thread, else the
    parallel one."""
    thr = PARALLEL_MIN_WORK if threshold is None else threshold
    if work < thr or numba.get_num_threads() == 1:
        return variants[0]
    return variants[1]


def set_threads(n):
    """Set numba's thread count (Snakemake does not do this for us)."""
    n = max(1, min(int(n), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    return n
