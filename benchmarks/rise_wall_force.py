"""Where does the wall hold a capillary column up?  A force census of one run file.

For the last frame of a ``capillary_rise`` run: the vertical pair force [N/m, 2D] of the
wall particles on the liquid in the slot above a height ``--y0`` (default the plates'
bottom ends), Σ_i Σ_wall F_ls(r) r̂ (Eq. 12, the lattice sum the engine uses by default),
its part along the wall normal −Σ_wall ∇W/|·| (what ``wall.adhesion: normal`` keeps), and
the force of ``wall.adhesion: smooth`` (that normal part plus the tangential part of the
wall's cell points, ``--points`` per axis), against 2σ cos θ.  Session 13: at h/Δx 3.75, Δx 0.0625 mm the whole vertical force
(1.2 × 2σ cos θ) acts within 0.5 mm of the plates' ends; above them it is 0.4 % of 2σ cos θ.

    python benchmarks/rise_wall_force.py RUN.h5 [--y0 Y0] [--points K]

Seconds for a Δx 0.0625 mm run (numpy and scipy only).
"""
import argparse
import math

import numpy as np
from scipy.spatial import cKDTree

from isph import config, forces, kernels
from isph.capillary import pair_force_array
from isph.io import read_config, read_last_frame
from isph.kinds import FLUID
from isph.setup import derive


def census(path, y0=None, points=3):
    """dict: vertical wall pair force on the slot liquid above y0 (lattice sum, its
    wall-normal part, the smooth wall's force), 2σ cos θ, the particle count, the
    frame's time."""
    cfg = config.resolve(read_config(path))
    if cfg["scene"] != "capillary_rise":
        raise ValueError(f"{path}: a capillary_rise run is needed, got {cfg['scene']!r}")
    der = derive(cfg)
    w, h = cfg["geometry.width"], der.h
    if y0 is None:
        y0 = cfg["geometry.depth"] - cfg["geometry.immersion"]
    fr = read_last_frame(path)
    x, kind = fr.x, fr.kind
    liquid = np.where((kind == FLUID) & (np.abs(x[:, 0]) < 0.5 * w) & (x[:, 1] > y0))[0]
    wall = np.where(kind != FLUID)[0]
    tree = cKDTree(x[wall])
    off, c, amp = forces.smooth_wall(points, der.dx, h, 2)
    pts = np.stack(np.meshgrid(off, off, indexing="ij"), -1).reshape(-1, 2)
    lattice = normal = smooth = 0.0
    for i in liquid:
        js = wall[tree.query_ball_point(x[i], 2.0 * h)]
        if len(js) == 0:
            continue
        r = x[i] - x[js]
        rn = np.sqrt((r ** 2).sum(axis=1))
        f = ((pair_force_array(rn, h, der.s_ls) / rn)[:, None] * r).sum(axis=0)
        g = (np.array([kernels.dw_over_r(a, h, 2) for a in rn])[:, None] * r).sum(axis=0)
        n = g / np.linalg.norm(g)
        e = (r[:, None, :] - pts[None, :, :]).reshape(-1, 2)
        en = np.sqrt((e ** 2).sum(axis=1))
        fs = (amp / len(pts) * (pair_force_array(en, c * h, der.s_ls) / en)[:, None]
              * e).sum(axis=0)
        lattice += f[1]
        normal += np.dot(f, n) * n[1]
        smooth += np.dot(f, n) * n[1] + fs[1] - np.dot(fs, n) * n[1]
    return {"t": fr.t, "y0": y0, "n_liquid": len(liquid), "Fy_lattice": lattice,
            "Fy_normal_part": normal, "Fy_smooth": smooth,
            "two_sigma_cos_theta": 2.0 * der.sigma * math.cos(
                math.radians(cfg["wall.contact_angle_deg"]))}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--y0", type=float, default=None, help="lowest liquid height counted [m]")
    ap.add_argument("--points", type=int, default=3, help="cell points per axis (smooth)")
    a = ap.parse_args(argv)
    c = census(a.run, a.y0, a.points)
    print(f"t = {c['t']:.4f} s, liquid above y0 = {c['y0'] * 1e3:.3f} mm: {c['n_liquid']} "
          f"particles; vertical wall pair force {c['Fy_lattice']:.5f} N/m (its wall-normal "
          f"part {c['Fy_normal_part']:.5f}; smooth wall {c['Fy_smooth']:.5f}); 2 sigma cos theta = "
          f"{c['two_sigma_cos_theta']:.5f} N/m")


if __name__ == "__main__":
    main()
