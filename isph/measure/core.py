"""Metrics of the engine validation scenes (no surface tension)."""
from __future__ import annotations

import numpy as np

from ..io import read_config, read_frames, read_meta
from ..kinds import FLUID


def _frames(path):
    frs = list(read_frames(path))
    if not frs:
        raise ValueError(f"{path} holds no complete frame")
    return frs


def measure_status(path):
    m = read_meta(path)
    lg = m["log"]
    out = {"status": m["status"], "message": m["message"], "n_frames": m["n_frames"],
           "steps": int(lg["step"][-1]) if "step" in lg and len(lg["step"]) else 0}
    if "ppe_iterations" in lg and len(lg["ppe_iterations"]):
        out["ppe_iterations_mean"] = float(np.mean(lg["ppe_iterations"]))
        out["ppe_iterations_max"] = int(np.max(lg["ppe_iterations"]))
        out["ppe_residual_max"] = float(np.max(lg["ppe_residual"]))
    if "ppe_amg" in lg and len(lg["ppe_amg"]):
        # numerics.preconditioner auto/amg: the share of steps solved with AMG
        out["ppe_amg_fraction"] = float(np.mean(lg["ppe_amg"]))
    if "ppe_deflated" in lg and len(lg["ppe_deflated"]):
        # numerics.preconditioner auto/deflation: the share of steps solved deflated
        out["ppe_deflated_fraction"] = float(np.mean(lg["ppe_deflated"]))
    return out


def measure_ellipse(path):
    """Semi-axes and centre pressure of the elliptical drop against the exact ODE.

    b (stretching axis, y) from 2√⟨y²⟩ (uniform ellipse) and from the extent
    (max |y| + Δx/2); a (x) from the extent; centre pressure = mean p of particles
    within 0.1 R of the centre.
    """
    from ..scenes.elliptical_drop import exact
    cfg = read_config(path)
    fr = _frames(path)[-1]
    R = cfg["geometry"]["radius"]
    A0 = cfg["initial"]["strain_rate"]
    rho = cfg["fluid"]["rho"]
    dx = cfg["numerics"]["dx"]
    ex = exact(fr.t, R, A0, rho)
    x = fr.x[fr.kind == FLUID]
    c = x.mean(0)
    y = x[:, 1] - c[1]
    xx = x[:, 0] - c[0]
    b_mom = 2.0 * np.sqrt(np.mean(y ** 2))
    b_ext = 0.5 * (y.max() - y.min()) + 0.5 * dx
    a_ext = 0.5 * (xx.max() - xx.min()) + 0.5 * dx
    r = np.hypot(xx, y)
    pc = float(np.mean(fr.p[fr.kind == FLUID][r < 0.1 * R]))
    return {"t": fr.t, "a": a_ext, "a_exact": ex["a"], "a_error": a_ext / ex["a"] - 1,
            "b_moment": b_mom, "b_extent": b_ext, "b_exact": ex["b"],
            "b_error": b_mom / ex["b"] - 1, "b_extent_error": b_ext / ex["b"] - 1,
            "p_centre": pc, "p_centre_exact": ex["p_centre"],
            "p_centre_error": pc / ex["p_centre"] - 1, **measure_status(path)}


def measure_hydrostatic(path):
    """p(z) against ρg(H − z) in 10 depth bins (last frame); leakage; max speed.

    ``bin_rel_error``: (p̄ − p_exact)/p_exact per bin, the top bin (p → p_o) left out;
    ``bin_error_over_rho_g_H``: the same difference over the bottom pressure ρgH.
    """
    cfg = read_config(path)
    fr = _frames(path)[-1]
    f = fr.kind == FLUID
    H = cfg["geometry"]["depth"]
    g = float(np.linalg.norm(cfg["gravity"]))
    rho = cfg["fluid"]["rho"]
    p_o = cfg["numerics"]["p_ambient"]
    z = fr.x[f, -1]
    p = fr.p[f]
    ex = p_o + rho * g * (H - z)
    bins = np.linspace(0, H, 11)
    idx = np.digitize(z, bins)
    # compare bin means away from the free surface (top bin: p → p_o, relative error undefined)
    rel, nrm = [], []
    for i in range(1, 10):
        sel = idx == i
        if np.any(sel):
            rel.append(float((p[sel].mean() - ex[sel].mean()) / ex[sel].mean()))
            nrm.append(float((p[sel].mean() - ex[sel].mean()) / (rho * g * H)))
    return {"t": fr.t, "bin_rel_error": rel, "max_rel_error": float(np.max(np.abs(rel))),
            "bin_error_over_rho_g_H": nrm,
            "max_error_over_rho_g_H": float(np.max(np.abs(nrm))),
            "rms_rel_error_particles": float(np.sqrt(np.mean(((p - ex) / (rho * g * H)) ** 2))),
            "leaked": int(np.sum(z < 0)), "max_speed": float(np.abs(fr.v[f]).max()),
            **measure_status(path)}


def measure_rest(path):
    """Maximum fluid speed over all frames (a fluid at rest must stay at rest)."""
    vmax = [float(np.abs(fr.v[fr.kind == FLUID]).max()) for fr in _frames(path)]
    return {"max_speed": max(vmax), "max_speed_per_frame": vmax, **measure_status(path)}
