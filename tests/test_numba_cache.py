"""The parallel variant of a Dual kernel must run in parallel, also when it is loaded
from numba's on-disk cache after the serial one (numba's cache key ignores
``parallel=True``; see isph._numba._renamed)."""
import os
import subprocess
import sys
import textwrap

import numba
import pytest

MODULE = textwrap.dedent('''
    import numba
    import numpy as np
    from isph._numba import dual, prange

    def _ids_impl(out):
        for i in prange(out.shape[0]):
            out[i] = numba.get_thread_id()

    IDS = dual(_ids_impl)
''')

SCRIPT = textwrap.dedent('''
    import numba, numpy as np
    import dualmod
    numba.set_num_threads(2)
    a, b = np.zeros(4096, np.int64), np.zeros(4096, np.int64)
    dualmod.IDS[0](a)          # serial compiled (or loaded) first
    dualmod.IDS[1](b)
    print("RESULT", int(a.max()), int(b.max()))
''')


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two threads")
def test_parallel_variant_survives_the_cache(tmp_path):
    (tmp_path / "dualmod.py").write_text(MODULE)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"),
               PYTHONPATH=os.pathsep.join([str(tmp_path)] + sys.path))
    for attempt in ("compiled", "from cache"):
        r = subprocess.run([sys.executable, "-c", SCRIPT], env=env, cwd=tmp_path,
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        line = [ln for ln in r.stdout.splitlines() if ln.startswith("RESULT")][0]
        serial_max, parallel_max = map(int, line.split()[1:])
        assert serial_max == 0, attempt
        assert parallel_max >= 1, f"parallel variant ran on one thread ({attempt})"
    assert len(list((tmp_path / "cache").rglob("*.nbi"))) == 2


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two threads")
def test_costs_learnt_on_small_problems_do_not_decide_large_ones(monkeypatch):
    from isph import _numba

    def _noop_impl(out):
        for i in _numba.prange(out.shape[0]):
            out[i] = 0.0

    d = _numba.Dual(_noop_impl)
    monkeypatch.setattr(_numba, "FORCE", None)
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(2)
        d._cost(10_000)[:] = [1e-9, 1e-6]  # a warm-up: parallel 1000x slower per unit
        assert d.choose(10_000, threshold=0) == 0
        assert d.choose(50_000_000, threshold=0) == 1  # untried at this size: try it
        numba.set_num_threads(1)
        assert d.choose(50_000_000, threshold=0) == 0  # one thread: always serial
    finally:
        numba.set_num_threads(old)


def test_the_first_call_of_a_variant_is_not_timed():
    """A variant's first call in a process may compile it (seconds on a cold cache);
    that call is not counted, so a cold cache does not keep the parallel variant looking
    slower for the many calls until its probes average the compile time out (measured:
    a cold-cache 2-thread 3D drop of N 2·10⁴ ran the serial deflated PCG for its whole
    run, 0.97–1.01 s a step; with this, the parallel one, 0.64–0.68 s)."""
    import numpy as np
    from isph import _numba

    def _fill_impl(out):
        for i in _numba.prange(out.shape[0]):
            out[i] = 1.0

    d = _numba.Dual(_fill_impl)
    out = np.zeros(10)
    d.run(0, 10, out)
    assert d._cost(10) == [None, None] and out.sum() == 10.0
    d.run(0, 10, out)
    c = d._cost(10)
    assert c[0] is not None and c[0] < 1e-2 and c[1] is None

