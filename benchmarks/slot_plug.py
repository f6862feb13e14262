"""The capillary rise's meniscus without its reservoir: a liquid plug in a slot, no gravity,
over slot widths in Δx — the suction a column in that slot would hang from.

Runs ``config/scenes/slot_plug.yaml`` (the rise's liquid and calibrated 30° wall,
renormalised pressure force, α 0.05, shifting 0.5; Δx 0.0625 mm unless ``--dx``) for each
slot width w/Δx, h/Δx, wall adhesion and wall pressure (``numerics.wall_pressure``: mirror,
the scene's default, or deficit; rows written before that column read as mirror), and
reads ``isph measure plug``: the suction on the slot's centreline between the ends, its
ratio to Jurin's −2σ cos θ/w (``jurin_ratio``), the mean over the width, and the ends'
apparent angle θ_m.  For each
(Δx, h/Δx) it also runs a flat slab of the same liquid (``static_drop``, shape slab, 32 Δx
thick; 0.03 s) whose bulk pressure p_flat is the reference a rise's reservoir sets, and
reports ``rise_ratio`` = (suction − p_flat)/(−2σ cos θ/w): the h_b/h_J that a rise in this
slot reaches (isph/measure/capillary.py, measure_plug).  Rows are merged into the CSV by
(dx, w/Δx, h/Δx, adhesion, wall pressure); the merge rereads and rewrites the whole CSV,
so run one process per CSV at a time (two at once can drop each other's rows).

    python benchmarks/slot_plug.py [--widths 8,12,16,24,32] [--h-ratios 3.5] \
        [--adhesion lattice] [--wall-pressure mirror] [--dx 6.25e-5] [--t-end 0.06] \
        [-o results/diagnostics/slot_plug.csv]
    python benchmarks/slot_plug.py --plot results/diagnostics/slot_plug.png [--rise RUN.h5 ...]
    python benchmarks/slot_plug.py --remeasure [--workdir DIR]   # rows again from run files

One core; 0.2–1.5 min a row (w/Δx 8–32, 0.06 s), twice that at Δx 0.03125 mm.
"""
import argparse
import csv
import time
from pathlib import Path

from isph import config
from isph._numba import set_threads
from isph.io import read_meta
from isph.measure.capillary import measure_laplace, measure_plug
from isph.run import run

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "config/scenes/slot_plug.yaml"
KEYS = ("dx", "w_dx", "h_ratio", "adhesion", "wall_pressure")
_TEXT_KEYS = ("adhesion", "wall_pressure")
FIELDS = KEYS + ("width_mm", "t_end", "status", "rise_ratio", "jurin_ratio", "p_flat",
                 "suction", "suction_err", "suction_mean", "suction_jurin", "theta_deg", "theta_top_deg", "theta_bottom_deg",
                 "theta_range_lo", "theta_range_hi", "sigma_implied_ratio", "in_wall",
                 "in_wall_depth_max", "capillary_number", "frames_used", "frames_short_step",
                 "n_fluid", "wall_s")


def flat_pressure(dx, h_ratio, workdir, _cache={}):
    """Bulk p − p_o [Pa] of a flat slab of the plug's liquid and numerics (late mean):
    what a rise's reservoir stands at under its flat surface.  The slab has no wall, so
    one p_flat serves every wall pressure and adhesion."""
    key = (dx, h_ratio)
    if key not in _cache:
        plug = config.load(SCENE, {"numerics.dx": dx, "numerics.h_ratio": h_ratio})
        over = {"geometry.shape": "slab", "geometry.side": 32 * dx, "numerics.dx": dx,
                "numerics.h_ratio": h_ratio, "numerics.t_end": 0.03, "output.every": 0.0025,
                "output.progress": False}
        for k in ("fluid.rho", "fluid.sigma", "fluid.mu", "numerics.pressure_gradient",
                  "numerics.density_relaxation", "numerics.shifting"):
            over[k] = plug[k]
        cfg = config.load(ROOT / "config/scenes/static_drop.yaml", over)
        out = Path(workdir) / f"slab_{dx:g}_{h_ratio:g}.h5"
        meta = read_meta(out) if out.exists() else {}
        done = meta.get("status") == "ok" and meta.get("config_digest") == cfg.digest()
        if not done and run(cfg, out=str(out), progress=False)[0] != "ok":
            raise RuntimeError(f"the flat slab at dx {dx}, h/dx {h_ratio} did not run to the end")
        _cache[key] = measure_laplace(out)["dp"]
    return _cache[key]


def run_file(workdir, dx, w_dx, h_ratio, adhesion, wall_pressure="mirror"):
    tail = "" if wall_pressure == "mirror" else f"_{wall_pressure}"
    return Path(workdir) / f"plug_{dx:g}_{w_dx}_{h_ratio:g}_{adhesion}{tail}.h5"


def row(dx, w_dx, h_ratio, adhesion, wall_pressure, t_end, workdir):
    over = {"numerics.dx": dx, "geometry.width": w_dx * dx, "numerics.h_ratio": h_ratio,
            "wall.adhesion": adhesion, "numerics.wall_pressure": wall_pressure,
            "numerics.t_end": t_end, "output.progress": False}
    cfg = config.load(SCENE, over)
    out = run_file(workdir, dx, w_dx, h_ratio, adhesion, wall_pressure)
    t0 = time.perf_counter()
    status, _, sim = run(cfg, out=str(out), progress=False)
    return measured(out, dx, w_dx, h_ratio, adhesion, wall_pressure, t_end, status, sim.nf,
                    round(time.perf_counter() - t0, 1), workdir)


def measured(out, dx, w_dx, h_ratio, adhesion, wall_pressure, t_end, status, n_fluid, wall,
             workdir):
    """One CSV row from the run file ``out``."""
    m = measure_plug(out)
    rng = m["theta_range_deg"] or (None, None)
    p_flat = flat_pressure(dx, h_ratio, workdir)
    r = {"dx": dx, "w_dx": w_dx, "h_ratio": h_ratio, "adhesion": adhesion,
         "wall_pressure": wall_pressure,
         "width_mm": w_dx * dx * 1e3, "t_end": t_end, "status": status, "p_flat": p_flat,
         "rise_ratio": (m["suction"] - p_flat) / m["suction_jurin"],
         "theta_range_lo": rng[0], "theta_range_hi": rng[1], "n_fluid": n_fluid,
         "wall_s": wall}
    for k in FIELDS:
        if k not in r:
            r[k] = m[k]
    return r


def merge(path, rows):
    path = Path(path)
    old = _read(path) if path.exists() else []
    key = lambda r: tuple(r[k] if k in _TEXT_KEYS else str(float(r[k])) for k in KEYS)  # noqa: E731
    new = {key(r): r for r in rows}
    keep = [r for r in old if key(r) not in new]
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=FIELDS)
        wr.writeheader()
        for r in sorted(keep + list(new.values()),
                        key=lambda r: (r["wall_pressure"], r["adhesion"], float(r["h_ratio"]),
                                       float(r["dx"]), float(r["w_dx"]))):
            wr.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v)
                         for k, v in r.items() if k in FIELDS})


def _read(path):
    """The CSV's rows; rows written before the wall_pressure column read as mirror."""
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        r["wall_pressure"] = r.get("wall_pressure") or "mirror"
    return rows


def rise_point(path):
    """(w/Δx, h/Δx, error_bottom of the last frame, wall.adhesion, numerics.wall_pressure)
    of a capillary_rise run file."""
    from isph.io import read_config
    from isph.measure.capillary import measure_rise
    cfg = config.resolve(read_config(path))
    m = measure_rise(path)
    return (round(cfg["geometry.width"] / cfg["numerics.dx"]), cfg["numerics.h_ratio"],
            m["error_bottom"], cfg["wall.adhesion"], cfg["numerics.wall_pressure"])


def plot(csv_path, png, rises=()):
    """rise_ratio − 1 against w/Δx, one line per (h/Δx, adhesion, wall pressure, Δx); rise
    runs' meniscus-bottom errors as triangles (filled with the colour of their h/Δx,
    adhesion and wall pressure)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = _read(csv_path)
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    series = sorted({(r["h_ratio"], r["adhesion"], r["wall_pressure"], r["dx"]) for r in rows})
    colours = {}
    for k, (hr, adh, wp, dx) in enumerate(series):
        rs = sorted((r for r in rows
                     if (r["h_ratio"], r["adhesion"], r["wall_pressure"], r["dx"])
                     == (hr, adh, wp, dx)), key=lambda r: float(r["w_dx"]))
        wd = [float(r["w_dx"]) for r in rs]
        c = f"C{k % 10}"
        colours.setdefault((float(hr), adh, wp), c)
        ax.plot(wd, [100 * (float(r["rise_ratio"]) - 1) for r in rs],
                "s--" if wp == "deficit" else "o-", color=c,
                label=f"plug, h/Δx {hr}, {adh}, {wp}, Δx {float(dx) * 1e3:g} mm")
    for w_dx, hr, err, adh, wp in rises:
        ax.plot([w_dx], [100 * err], "k^" if adh == "lattice" else "kv", ms=7,
                mfc=colours.get((hr, adh, wp), "w"))
    if rises:
        ax.plot([], [], "k^", mfc="w", label="rise run (meniscus bottom), lattice")
        if any(r[3] == "smooth" for r in rises):
            ax.plot([], [], "kv", mfc="w", label="rise run, smooth")
    ax.axhspan(-3, 3, color="0.9", zorder=0, label="±3 % (the Table 1 target)")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel("slot width w/Δx")
    ax.set_ylabel("h_b/h_Jurin − 1 [%]")
    ax.set_title("Slot meniscus suction against Jurin (30°, calibrated wall)", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=130)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--widths", default="8,12,16,24,32", help="slot widths w/Δx")
    ap.add_argument("--h-ratios", default="3.5")
    ap.add_argument("--adhesion", default="lattice", help="comma list: lattice, smooth")
    ap.add_argument("--wall-pressure", default="mirror",
                    help="comma list of numerics.wall_pressure: mirror, deficit")
    ap.add_argument("--dx", type=float, default=6.25e-5, help="Δx [m]")
    ap.add_argument("--t-end", type=float, default=0.06, help="simulated time [s]")
    ap.add_argument("--workdir", default="/tmp/isph_slot_plug")
    ap.add_argument("-o", "--output", default=str(ROOT / "results/diagnostics/slot_plug.csv"))
    ap.add_argument("--plot", metavar="PNG", help="plot the CSV (no runs) to PNG")
    ap.add_argument("--remeasure", action="store_true", help="no runs: measure the CSV's "
                    "rows again from their run files in --workdir (wall_s kept)")
    ap.add_argument("--rise", nargs="*", default=(), help="with --plot: capillary_rise run "
                    "files whose meniscus-bottom error to mark")
    a = ap.parse_args(argv)
    if a.plot:
        plot(a.output, a.plot, [rise_point(p) for p in a.rise])
        return
    if a.remeasure:
        rows = []
        for r in _read(a.output):
            dx, w_dx, hr = float(r["dx"]), int(float(r["w_dx"])), float(r["h_ratio"])
            adh, wp = r["adhesion"], r["wall_pressure"]
            rows.append(measured(run_file(a.workdir, dx, w_dx, hr, adh, wp), dx, w_dx, hr,
                                 adh, wp, float(r["t_end"]), r["status"],
                                 int(r["n_fluid"]), float(r["wall_s"]), a.workdir))
        merge(a.output, rows)
        return
    walls = a.wall_pressure.split(",")
    for wp in walls:   # refuse a bad value before any run, naming the config key
        config.load(SCENE, {"numerics.wall_pressure": wp})
    set_threads(1)
    Path(a.workdir).mkdir(parents=True, exist_ok=True)
    for wp in walls:
        for adh in a.adhesion.split(","):
            for hr in (float(v) for v in a.h_ratios.split(",")):
                for wdx in (int(v) for v in a.widths.split(",")):
                    r = row(a.dx, wdx, hr, adh, wp, a.t_end, a.workdir)
                    merge(a.output, [r])
                    print(", ".join(f"{k} {r[k]:.4g}" if isinstance(r[k], float)
                                    else f"{k} {r[k]}" for k in FIELDS if r[k] is not None),
                          flush=True)


if __name__ == "__main__":
    main()
