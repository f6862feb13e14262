"""Where are capillary columns of one setting heading?  A joint relaxation fit of runs
started at different heights (:func:`isph.measure.rise.relaxation_fit`).

A free column approaches its equilibrium viscously, Δh ∝ exp(−t/τ), τ ≈ 12 μ h/(ρ g w²)
in a no-slip slot (0.12 s for the rise liquid at w 0.5 mm, h 5 mm).  The error series
e(t) = h_mean/h_Jurin − 1 of each run (``isph measure rise``) are fitted from ``--t0`` on
with one e_eq and one τ and an amplitude each.  An estimate, printed with its standard
error, the fit's residual and each run's last value.

    python benchmarks/rise_relaxation.py RUN1.h5 RUN2.h5 [--t0 0.03]
"""
import argparse
import json

import numpy as np

from isph.measure.capillary import measure_rise
from isph.measure.rise import relaxation_fit


def series(path):
    m = measure_rise(path)
    t = np.asarray(m["t"], float)
    return t, np.asarray(m["heights_mean"], float) / np.asarray(m["jurin_mean"], float) - 1.0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--t0", type=float, default=0.03, help="fit from this time on [s]")
    a = ap.parse_args(argv)
    runs = [series(p) for p in a.runs]
    out = relaxation_fit(runs, a.t0)
    out["last"] = [{"run": p, "t": float(t[-1]), "e": float(e[-1])}
                   for p, (t, e) in zip(a.runs, runs)]
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
