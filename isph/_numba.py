"""Numba flags in one place.

Every compiled kernel in isph is decorated with :func:`njit` (serial) or
:func:`pnjit` (``parallel=True``).  ``fastmath`` stays off: float64 results must not
depend on reassociation, so that runs are reproducible and restarts are bitwise.
"""
import numba

FLAGS = dict(cache=True, fastmath=False, nogil=True, error_model="numpy")


def njit(*args, **kw):
    opts = dict(FLAGS)
    opts.update(kw)
    return numba.njit(*args, **opts)


def pnjit(*args, **kw):
    opts = dict(FLAGS, parallel=True)
    opts.update(kw)
    return numba.njit(*args, **opts)


prange = numba.prange


def set_threads(n):
    """Set numba's thread count (Snakemake does not do this for us)."""
    n = max(1, min(int(n), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    return n
