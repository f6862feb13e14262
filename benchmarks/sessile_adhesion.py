"""The calibration's sessile drop on another wall adhesion: does the wetting table carry
over?  (``wall.adhesion``: lattice, smooth, normal; isph/forces.py.)

The 2D calibration drop of :mod:`isph.wetting` (semicircle R₀ = 1, ρ = σ = 1, μ = 0.05,
relaxed to t = 15 without gravity on a wall 8 R₀ wide, renormalised pressure force,
mirror wall) at the strength ratio that the table gives for each angle, run with the
chosen adhesion; the macroscopic angle by the circle fit, late mean (t ≥ 11.25).

    python benchmarks/sessile_adhesion.py --adhesion smooth [--h-ratio 3.5] \
        [--radius-dx 20] [--angles 30,60,90]

About a minute a drop on one core at R₀/Δx 20.
"""
import argparse
import os
import tempfile
import time

from isph import config, wetting
from isph._numba import set_threads
from isph.measure.capillary import measure_contact_angle
from isph.run import run


def sessile(adhesion, h_ratio, radius_dx, ratio, points=3):
    """Circle-fit angle (late mean, its sd), the paper's angle, wall standoff, wall time."""
    raw = {"scene": "sessile_drop", "dim": 2,
           "geometry": {"radius": 1.0, "wall_width": wetting.RUN[2]["wall_width"]},
           "numerics": {"dx": 1.0 / radius_dx, "h_ratio": h_ratio,
                        "t_end": wetting.RUN[2]["t_end"],
                        "pressure_gradient": "renormalised", "wall_pressure": "mirror"},
           "fluid": {"rho": 1.0, "sigma": 1.0, "mu": 0.05},
           "wall": {"strength_ratio": ratio, "adhesion": adhesion, "adhesion_points": points},
           "output": {"every": wetting.RUN[2]["every"], "progress": False}}
    cfg = config.resolve(raw)
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "sessile.h5")
        t0 = time.perf_counter()
        status = run(cfg, out=out, progress=False)[0]
        m = measure_contact_angle(out) if status == "ok" else {}
    return {"status": status, "angle_capfit": m.get("angle_capfit_late_mean"),
            "angle_capfit_sd": m.get("angle_capfit_late_std"),
            "angle_paper": m.get("angle_paper_late_mean"), "standoff": m.get("wall_standoff"),
            "wall_s": time.perf_counter() - t0}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--adhesion", default="smooth", choices=("lattice", "smooth", "normal"))
    ap.add_argument("--points", type=int, default=3, help="wall.adhesion_points (smooth)")
    ap.add_argument("--h-ratio", type=float, default=3.5)
    ap.add_argument("--radius-dx", type=int, default=20)
    ap.add_argument("--angles", default="30,60,90")
    a = ap.parse_args(argv)
    set_threads(1)
    for th in (float(v) for v in a.angles.split(",")):
        ratio = wetting.ratio_for_angle(th, 2, a.h_ratio, "renormalised", "mirror")
        r = sessile(a.adhesion, a.h_ratio, a.radius_dx, ratio, a.points)
        print(f"theta {th:g} (ratio {ratio:.4f}), {a.adhesion}: " + ", ".join(
            f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in r.items()),
            flush=True)


if __name__ == "__main__":
    main()
