"""Study aggregation: what the Snakemake workflow computes from run files and tables.

Pure functions (run files, dicts, DataFrames in; numbers, dicts, DataFrames out), used
by the thin scripts in ``workflow/scripts``:

* free-surface diagnostics of one run — :func:`pressure_noise`, :func:`spray_fraction`,
  :func:`volume_change` (heuristic vs Nair–Tomar model);
* :func:`measure_run` — every configured metric (``isph measure``; these carry the time
  series the figures draw) and diagnostic of one run in one JSON-able dict; a metric
  that cannot be measured on this run (an unstable drop has no period) is recorded as
  ``{"error": ...}``, since unstable runs are results;
* :func:`tidy_table` — one row per run: parameters, measured value, reference, error,
  wall time (from the Snakemake benchmark file), steps, status and stability class;
* :func:`pareto_front`, :func:`cheapest_meeting` — speed vs accuracy;
* :func:`classify` — stable / over-damped / unstable / failed;
* :func:`drop_period` — the Rayleigh period a sweep's t_end is measured in.
"""
from __future__ import annotations

import math
from functools import lru_cache
from typing import Callable, Iterable

import numpy as np

CLASSES = ("stable", "over-damped", "unstable", "failed")


# --------------------------------------------------------------------------------------
# run files
# --------------------------------------------------------------------------------------
def _run(path):
    """(config dict, list of frames) of a run file."""
    from .io import read_config, read_frames
    return read_config(path), list(read_frames(path))


def _fluid(fr):
    from .kinds import FLUID
    return fr.kind == FLUID


def _h(cfg):
    return cfg["numerics"]["h_ratio"] * cfg["numerics"]["dx"]


# --------------------------------------------------------------------------------------
# free-surface diagnostics
# --------------------------------------------------------------------------------------
def _kernel_stats(x, values, h, dim, dx):
    """Shepard-smoothed values and the kernel sum Σ_b V W_ab (over fluid particles)."""
    from .measure.fluctuation import kernel_pairs, wendland_c2
    n = len(x)
    vol = dx ** dim
    s = np.zeros(n)
    sv = np.zeros(n)
    for i, j, r in kernel_pairs(x, h, vol=np.full(n, vol)):
        w = wendland_c2(r, h, dim) * vol
        s += np.bincount(i, weights=w, minlength=n)
        sv += np.bincount(i, weights=w * values[j], minlength=n)
    return sv / np.where(s > 0, s, 1.0), s


def _full_kernel_sum(h, dx, dim):
    from .measure.fluctuation import wendland_c2
    k = int(np.ceil(2 * h / dx)) + 1
    g = np.arange(-k, k + 1) * dx
    pts = np.stack(np.meshgrid(*([g] * dim), indexing="ij"), -1).reshape(-1, dim)
    return float(wendland_c2(np.linalg.norm(pts, axis=1), h, dim).sum() * dx ** dim)


def _pressure_scale(cfg, frame_t, n_fluid):
    """A pressure scale for a run: centre pressure of the exact elliptical drop, σ/R
    (2D) or 2σ/R (3D) for a drop with surface tension, else ρ|g|H."""
    scene = cfg.get("scene")
    if scene == "elliptical_drop":
        from .scenes.elliptical_drop import exact
        g = cfg["geometry"]
        return abs(exact(max(frame_t, 1e-12), g["radius"], cfg["initial"]["strain_rate"],
                         cfg["fluid"]["rho"])["p_centre"])
    sigma = cfg["fluid"].get("sigma", 0.0)
    if sigma > 0:
        from .measure.oscillation import equivalent_radius
        R = float(equivalent_radius(n_fluid, cfg["numerics"]["dx"], cfg["dim"]))
        return (1.0 if cfg["dim"] == 2 else 2.0) * sigma / R
    grav = np.linalg.norm(cfg.get("gravity") or [0.0])
    depth = cfg.get("geometry", {}).get("depth", 1.0)
    return float(cfg["fluid"]["rho"] * grav * depth) or 1.0


def _sample(frames, max_frames):
    """At most ``max_frames`` frames, evenly spaced, the last one included."""
    if max_frames is None or len(frames) <= max_frames:
        return frames
    idx = np.unique(np.round(np.linspace(0, len(frames) - 1, max_frames)).astype(int))
    return [frames[i] for i in idx]


def pressure_noise(path, skip_first=True, max_frames=40):
    """Particle-scale pressure noise: rms(p − p̄)/P over the fluid, p̄ the Shepard
    kernel average of p, P the run's pressure scale (exact centre pressure of the
    elliptical drop; σ/R of a capillary drop).  Mean and maximum over the frames
    (the first frame, before any step, is skipped; at most ``max_frames`` frames,
    evenly spaced).  Dimensionless."""
    cfg, frames = _run(path)
    dx = cfg["numerics"]["dx"]
    dim = cfg["dim"]
    h = _h(cfg)
    vals = []
    for fr in _sample(frames[1 if skip_first and len(frames) > 1 else 0:], max_frames):
        f = _fluid(fr)
        x, p = fr.x[f], fr.p[f]
        if len(x) < 2 or not np.all(np.isfinite(p)) or not np.all(np.isfinite(x)):
            continue
        pbar, _ = _kernel_stats(x, p, h, dim, dx)
        scale = _pressure_scale(cfg, fr.t, len(x))
        vals.append(float(np.sqrt(np.mean((p - pbar) ** 2)) / scale))
    if not vals:
        return {"pressure_noise": math.nan, "pressure_noise_max": math.nan}
    return {"pressure_noise": float(np.mean(vals)), "pressure_noise_max": float(np.max(vals))}


def spray_fraction(path, threshold=0.25, max_frames=40):
    """Spraying: the fraction of fluid particles whose kernel sum Σ_b V W_ab is below
    ``threshold`` × the full-lattice value — particles torn off the bulk (a free-surface
    particle keeps about half a kernel).  Last frame and maximum over (at most
    ``max_frames``, evenly spaced) frames."""
    cfg, frames = _run(path)
    dx = cfg["numerics"]["dx"]
    dim = cfg["dim"]
    h = _h(cfg)
    full = _full_kernel_sum(h, dx, dim)
    fr_vals = []
    for fr in _sample(frames, max_frames):
        f = _fluid(fr)
        x = fr.x[f]
        if len(x) < 2 or not np.all(np.isfinite(x)):
            continue
        _, s = _kernel_stats(x, np.zeros(len(x)), h, dim, dx)
        fr_vals.append(float(np.mean(s < threshold * full)))
    if not fr_vals:
        return {"spray_fraction": math.nan, "spray_fraction_max": math.nan}
    return {"spray_fraction": fr_vals[-1], "spray_fraction_max": float(np.max(fr_vals))}


def _area(x):
    """Area (2D) / volume (3D) of a uniform ellipse/ellipsoid with the second moments of
    the points x: π·4√det C (2D), (4π/3)·5^(3/2)√det C (3D)."""
    c = np.cov(x.T, bias=True)
    det = max(float(np.linalg.det(c)), 0.0)
    return math.pi * 4.0 * math.sqrt(det) if x.shape[1] == 2 else \
        4.0 / 3.0 * math.pi * 5.0 ** 1.5 * math.sqrt(det)


def volume_change(path):
    """Relative change of the drop's area (2D) / volume (3D) from the first to the last
    frame, both from second moments (:func:`_area`) -- an incompressible drop keeps it;
    particles crowding at a free surface shrink it."""
    _, frames = _run(path)
    x0 = frames[0].x[_fluid(frames[0])]
    x1 = frames[-1].x[_fluid(frames[-1])]
    if len(x0) < 3 or len(x1) < 3 or not np.all(np.isfinite(x1)):
        return {"volume_change": math.nan}
    return {"volume_change": _area(x1) / _area(x0) - 1.0}


DIAGNOSTICS: dict[str, Callable] = {
    "pressure_noise": pressure_noise,
    "spray": spray_fraction,
    "volume_change": volume_change,
}


# --------------------------------------------------------------------------------------
# one run → one record
# --------------------------------------------------------------------------------------
def _jsonable(v):
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return [_jsonable(x) for x in v.tolist()]
    if isinstance(v, (np.bool_, bool)):
        return bool(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        v = float(v)
        return v if math.isfinite(v) else None
    return v


def measure_run(path, metrics=(), diagnostics=()):
    """Everything the tables and figures need from one run file, JSON-able.

    ``{"status": {...}, "<metric>": {...}, "diagnostics": {...}}``.  Metrics come from :data:`isph.measure.METRICS`; an
    unknown metric name raises ``KeyError`` (a workflow error), a metric that does not
    apply to this run (``ValueError``, e.g. no oscillation left to time) is recorded as
    ``{"error": message}``.  Non-finite numbers become ``null``.
    """
    from .measure import METRICS
    out = {"status": METRICS["status"](path)}
    for m in metrics:
        if m not in METRICS:
            raise KeyError(f"unknown metric {m!r}; known: {sorted(METRICS)}")
        if m == "status":
            continue
        try:
            out[m] = METRICS[m](path)
        except (ValueError, KeyError, IndexError, ZeroDivisionError, FloatingPointError) as e:
            out[m] = {"error": f"{type(e).__name__}: {e}"}
    if diagnostics:
        out["diagnostics"] = {}
        for d in diagnostics:
            out["diagnostics"].update(DIAGNOSTICS[d](path))
    return _jsonable(out)


# --------------------------------------------------------------------------------------
# tables
# --------------------------------------------------------------------------------------
def read_benchmark(path):
    """Wall time [s], CPU time [s] and peak RSS [MB] from a Snakemake benchmark TSV
    (the last repeat if there are several)."""
    import pandas as pd
    try:
        b = pd.read_csv(path, sep="\t")
    except (OSError, ValueError):
        return {"wall_s": math.nan, "cpu_s": math.nan, "max_rss_mb": math.nan}
    if b.empty:
        return {"wall_s": math.nan, "cpu_s": math.nan, "max_rss_mb": math.nan}
    row = b.iloc[-1]

    def num(k):
        try:
            return float(row[k])
        except (KeyError, TypeError, ValueError):
            return math.nan
    return {"wall_s": num("s"), "cpu_s": num("cpu_time"), "max_rss_mb": num("max_rss")}


def lookup(record, dotted, default=math.nan):
    """``record["a"]["b"]`` for ``"a.b"``; ``default`` if any part is missing/null."""
    cur = record
    for part in dotted.split("."):
        if not isinstance(cur, dict) or part not in cur or cur[part] is None:
            return default
        cur = cur[part]
    return cur


def _scalars(d, prefix=""):
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_scalars(v, key + "."))
        elif isinstance(v, (int, float, str, bool)) or v is None:
            out[key] = v
    return out


def classify(status, overdamped=None, error=None, tolerance=None):
    """Stability class of a run: ``failed`` (PPE did not converge), ``unstable``
    (status unstable: blow-up, particles lost, Δt collapse), ``over-damped`` (ran to the
    end but the drop did not complete an oscillation), ``stable`` otherwise.  With a
    ``tolerance``, a finite |error| above it also counts as over-damped (the period is
    wrong although zero crossings exist)."""
    if status == "failed":
        return "failed"
    if status != "ok":
        return "unstable"
    if overdamped is True:
        return "over-damped"
    if tolerance is not None and error is not None and np.isfinite(error) \
            and abs(error) > tolerance:
        return "over-damped"
    return "stable"


def tidy_table(study, suite, runs, records, benchmarks, columns=None, stability_tol=None):
    """One row per run (a pandas DataFrame).

    runs:       {run_id: {"axes": {...}, "derived": {...}, "set": {config key: value}}}
                (the workflow's run table; every ``set`` key becomes a column, and so
                do the derived axes ``resolution``, ``periods``, ``frames_per_period``)
    records:    {run_id: measure_run(...) dict}
    benchmarks: {run_id: read_benchmark(...) dict}
    columns:    {"measured": dotted, "reference": dotted, "error": dotted} into a record
    """
    import pandas as pd
    columns = columns or {}
    rows = []
    for rid, spec in runs.items():
        rec = records.get(rid, {})
        row = {"study": study, "suite": suite, "run": rid}
        if "name" in spec.get("axes", {}):
            row["case"] = spec["axes"]["name"]
        for k, v in spec.get("derived", {}).items():
            row[k] = v
        sets = spec.get("set", {})
        for k, v in sorted(sets.items()):
            row[k] = v if not isinstance(v, (list, dict)) else str(v)
        for k in ("measured", "reference", "error"):
            path = columns.get(k)
            val = lookup(rec, path) if path else math.nan
            if path in sets and isinstance(val, float) and math.isnan(val):
                val = sets[path]  # a parameter as the reference (e.g. fluid.sigma)
            row[k] = val
        try:
            row["abs_error"] = abs(float(row["error"]))
        except (TypeError, ValueError):
            row["abs_error"] = math.nan
        row.update(benchmarks.get(rid, {}))
        st = rec.get("status", {})
        row["steps"] = st.get("steps", math.nan)
        row["status"] = st.get("status", "missing")
        row["message"] = st.get("message", "")
        od = None
        for m, v in rec.items():
            if isinstance(v, dict) and "overdamped" in v:
                od = bool(v["overdamped"]) if v["overdamped"] is not None else None
        row["overdamped"] = od
        row["class"] = classify(row["status"], od, row["abs_error"], stability_tol)
        for k, v in _scalars(rec).items():
            row.setdefault(k, v)
        rows.append(row)
    return pd.DataFrame(rows)


def to_markdown(df, cols=None, floatfmt="{:.4g}"):
    """A GitHub-flavoured Markdown table of ``df`` (no extra dependency)."""
    cols = list(cols or df.columns)

    def fmt(v):
        if isinstance(v, float):
            return "" if math.isnan(v) else floatfmt.format(v)
        return "" if v is None else str(v)
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for _, r in df[cols].iterrows():
        lines.append("| " + " | ".join(fmt(r[c]) for c in cols) + " |")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------
# speed vs accuracy
# --------------------------------------------------------------------------------------
def pareto_front(cost: Iterable[float], error: Iterable[float]):
    """Boolean mask of the Pareto-optimal points (no other point is at least as cheap
    and at least as accurate, and strictly better in one).  NaNs are never optimal."""
    c = np.asarray(list(cost), dtype=float)
    e = np.asarray(list(error), dtype=float)
    ok = np.isfinite(c) & np.isfinite(e)
    mask = np.zeros(len(c), dtype=bool)
    for i in np.flatnonzero(ok):
        dom = ok & (c <= c[i]) & (e <= e[i]) & ((c < c[i]) | (e < e[i]))
        mask[i] = not dom.any()
    return mask


def cheapest_meeting(df, target, cost="wall_s", error="abs_error"):
    """The cheapest ``status == ok`` row with error ≤ target (None if none)."""
    if target is None or df.empty:
        return None
    ok = df[(df["status"] == "ok") & (df[error] <= target) & df[cost].notna()]
    if ok.empty:
        return None
    return ok.sort_values([cost, error]).iloc[0]


# --------------------------------------------------------------------------------------
# sweep parameters in physical time units
# --------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def _scene_yaml_text(path, mtime):
    import yaml
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    with open(path) as fh:
        return yaml.load(fh, Loader=loader)


def _scene_yaml(path):
    """A scene file's raw mapping (parsed once per file version)."""
    import copy
    import os
    return copy.deepcopy(_scene_yaml_text(path, os.stat(path).st_mtime_ns))


def drop_period(scene_file, overrides):
    """Mode-2 Rayleigh period T [s] (Eqs. 26–27) of the oscillating drop that
    ``scene_file`` + ``overrides`` describe, for R of the equal-area ellipse /
    equal-volume spheroid of semi-axes (A/2, B/2[, B/2]).  Lets a sweep over σ and ρ set
    t_end and the frame interval in periods, so every run costs the same."""
    from .config import resolve
    from .measure.oscillation import rayleigh_period
    cfg = resolve(_scene_yaml(str(scene_file)), overrides)
    a = 0.5 * cfg["geometry.major"]
    b = 0.5 * cfg["geometry.minor"]
    dim = cfg["dim"]
    R = math.sqrt(a * b) if dim == 2 else (a * b * b) ** (1.0 / 3.0)
    return float(rayleigh_period(R, cfg["fluid.rho"], cfg["fluid.sigma"], dim))


def load_study(csv, jsons):
    """(table, {run id: record}) of a study from its tidy CSV and its runs' JSON files
    (a run's id is its JSON file name without the suffix)."""
    import json
    from pathlib import Path

    import pandas as pd
    df = pd.read_csv(csv)
    records = {Path(p).stem: json.loads(Path(p).read_text()) for p in jsons}
    return df, records


def speed_summary(tables, targets, cost="wall_s", error="abs_error"):
    """One row per study: its target, how many runs (of how many) meet it, the cheapest
    one (run id, wall time, |error|) and the most accurate one."""
    import pandas as pd
    rows = []
    for study, df in tables.items():
        target = targets.get(study)
        ok = df[(df["status"] == "ok") & df[error].notna()]
        meet = ok[ok[error] <= target] if target is not None else ok.iloc[0:0]
        best = cheapest_meeting(df, target, cost, error)
        acc = ok.sort_values(error).iloc[0] if len(ok) else None
        rows.append({
            "study": study, "target": target, "runs": len(df), "measured": len(ok),
            "meeting_target": len(meet),
            "cheapest_run": best["run"] if best is not None else "none meets the target",
            "cheapest_wall_s": best[cost] if best is not None else math.nan,
            "cheapest_error": best[error] if best is not None else math.nan,
            "most_accurate_run": acc["run"] if acc is not None else "",
            "most_accurate_error": acc[error] if acc is not None else math.nan,
            "most_accurate_wall_s": acc[cost] if acc is not None else math.nan,
        })
    return pd.DataFrame(rows)
