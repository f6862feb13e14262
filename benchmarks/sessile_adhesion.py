"""The calibration's sessile drop on another wall adhesion: does the wetting table carry
over?  (``wall.adhesion``: lattice, smooth, normal; isph/forces.py.)

The 2D calibration drop of :mod:`isph.wetting` (semicircle R₀ = 1, ρ = σ = 1, μ = 0.05,
relaxed to t = 15 without gravity on a wall 8 R₀ wide, renormalised pressure force,
mirror wall) at the strength ratio that the table gives for each angle, run with the
chosen adhesion; the macroscopic angle by the circle fit, late mean (t ≥ 11.25).

    python benchmarks/sessile_adhesion.py --adhesion smooth [--h-ratio 3.5] \
        [--radius-dx 20] [--angles 30,60,90] [--initial-angle-deg 20] [--t-end 15] \
        [--out F.csv]

``--radius-dx 20,30,40,60``: the same drops at several sizes (the calibration's table
holds 2D drops of R₀/Δx 20 and 40: a size off the table tests whether the angle it
gives is the wall's or the drop's).  About a minute a drop on one core at R₀/Δx 20, 4
at 30, 7 at 40, ≈ 30 at 60.
"""
import argparse

from isph import wetting
from isph._numba import set_threads
from isph.bench import write_rows


def _sizes(text):
    try:
        out = [int(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--radius-dx must be whole numbers, got {text!r}")
    if any(n < 4 for n in out):
        raise argparse.ArgumentTypeError(f"--radius-dx must be >= 4 (a drop of a few "
                                         f"particles has no angle), got {text!r}")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--adhesion", default="smooth", choices=("lattice", "smooth", "normal"))
    ap.add_argument("--points", type=int, default=3, help="wall.adhesion_points (smooth)")
    ap.add_argument("--h-ratio", type=float, default=3.5)
    ap.add_argument("--radius-dx", type=_sizes, default=[20], help="R₀/Δx, one or a list")
    ap.add_argument("--angles", default="30,60,90")
    ap.add_argument("--initial-angle-deg", type=float, default=None,
                    help="start as a cap of this angle (geometry.initial_angle_deg) instead "
                         "of the semicircle: a drop that must recede (below θ) or advance")
    ap.add_argument("--t-end", type=float, default=None, help="numerics.t_end (default 15)")
    ap.add_argument("--out", help="also write the rows to this CSV")
    a = ap.parse_args(argv)
    if a.t_end is not None and not a.t_end > 0:
        ap.error(f"--t-end must be > 0, got {a.t_end}")
    over = {"wall.adhesion": a.adhesion, "wall.adhesion_points": a.points}
    if a.initial_angle_deg is not None:
        over["geometry.initial_angle_deg"] = a.initial_angle_deg  # checked by the scene
    set_threads(1)
    rows = []
    keys = ("status", "angle_capfit", "angle_capfit_sd", "angle_paper", "standoff", "wall_s")
    for th in (float(v) for v in a.angles.split(",")):
        ratio = wetting.ratio_for_angle(th, 2, a.h_ratio, "renormalised", "mirror")
        for n in a.radius_dx:
            r = wetting.measure_row(2, a.h_ratio, "renormalised", "mirror", ratio, n,
                                    t_end=a.t_end, overrides=over)
            print(f"theta {th:g} (ratio {ratio:.4f}), R0/dx {n}, {a.adhesion}: " + ", ".join(
                f"{k} {r[k]:.4g}" if isinstance(r[k], float) else f"{k} {r[k]}"
                for k in keys), flush=True)
            rows.append(dict(r, theta_set_deg=th, adhesion=a.adhesion,
                             initial_angle_deg=(90.0 if a.initial_angle_deg is None
                                                else a.initial_angle_deg)))
    if a.out:
        write_rows(a.out, rows)


if __name__ == "__main__":
    main()
