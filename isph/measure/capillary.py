"""File-level metrics of the capillary scenes: ``isph measure METRIC FILE [--json]``.

Each function takes a run file and returns a dict of plain numbers and lists (JSON-able;
a quantity that cannot be measured is ``None``, never a made-up number).  They wrap the
array-level functions of :mod:`isph.measure.oscillation`, :mod:`~isph.measure.fluctuation`,
:mod:`~isph.measure.contact_angle`, :mod:`~isph.measure.rise` and
:mod:`~isph.measure.laplace`; the references come from the scene modules.  The keys listed
in each docstring are a stable interface (the Snakemake pipeline reads them).  Every
metric also carries the keys of ``isph measure status`` (status, message, n_frames, steps,
PPE iteration statistics).

Only liquid particles are measured.  Frames are read from the file in order; "late"
means the frames with t ≥ ``LATE_FRACTION``·t_last.
"""
from __future__ import annotations

import math

import numpy as np

from .. import config as _config
from ..io import read_config, read_frames
from ..kinds import FLUID
from ..setup import derive
from . import contact_angle as _ca
from . import fluctuation as _fl
from . import laplace as _lp
from . import oscillation as _osc
from . import rise as _rise
from .core import measure_status

LATE_FRACTION = 0.75
# Narrowest slot [Δx] whose meniscus is fitted: a 30° arc across 12 Δx is 3.5 Δx deep; at
# 8 Δx (2.3 Δx deep) the fit read 51–93° for the margins 0–2 (Δx 0.0625 mm, w 0.5 mm)
MENISCUS_MIN_STRIPS = 12
# measure_plug: a late frame whose last step is shorter than this × the median is left out
# of the suction when numerics.density_relaxation > 0 (its source scales as 1/Δt²)
SHORT_STEP = 0.75

# Paper Table 1 (2D capillary rise, θ = 30°, Δx = 0.03125 mm, h/Δx = 3.5): width [mm] →
# (analytical, SPH) heights [mm].  The paper does not say which height it lists.
PAPER_TABLE1_MM = {0.50: (5.01, 5.12), 0.75: (2.78, 2.95), 1.00: (1.56, 1.31)}


# ------------------------------------------------------------------------------ helpers
def _num(v):
    """float, or None for NaN/inf (JSON has no NaN)."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _nums(a):
    return [_num(v) for v in np.asarray(a, dtype=float).ravel()]


def _load(path):
    """(resolved Config, Derived, frames list)."""
    raw = read_config(path)
    cfg = _config.resolve(raw)
    frames = list(read_frames(path))
    if not frames:
        raise ValueError(f"{path} holds no complete frame")
    return cfg, derive(cfg), frames


def _nonlinear_ratio(cfg, dim):
    """Nonlinear / linear (Eq. 26–27) period of the oscillating drop's initial shape, or
    None (other scenes, an aspect ratio outside the table)."""
    from ..drop_reference import period_ratio
    if cfg["scene"] != "oscillating_drop":
        return None
    return period_ratio(cfg["geometry.minor"] / cfg["geometry.major"], dim=dim)


def _fluid(fr):
    return fr.kind == FLUID


def _late(frames):
    t_last = frames[-1].t
    late = [fr for fr in frames if fr.t >= LATE_FRACTION * t_last]
    return late or frames[-1:]


def _subsample(frames, n_max):
    """At most n_max frames, evenly spaced, always including the last."""
    if len(frames) <= n_max:
        return frames
    idx = np.unique(np.linspace(0, len(frames) - 1, n_max).round().astype(int))
    return [frames[i] for i in idx]


# --------------------------------------------------------------------------- oscillation
def _damped_fit_keys(t, s, ex, period_nonlinear):
    """measure_oscillation's period_fit* / decay_rate_fit* keys (the message if it fails)."""
    f = _osc.damped_sine_fit(t, s, reference=0.0, strict=False)
    if not f.ok:
        return {"fit_message": f.message}
    out = {"period_fit": _num(f.period), "period_fit_err": _num(f.period_err),
           "period_fit_error": _num(f.period / ex["period"] - 1.0),
           "period_undamped_fit": _num(f.period_undamped),
           "period_undamped_fit_err": _num(f.period_undamped_err),
           "period_undamped_fit_error": _num(f.period_undamped / ex["period"] - 1.0),
           "decay_rate_fit": _num(f.rate), "decay_rate_fit_err": _num(f.rate_err),
           "fit_residual_rms": _num(f.residual_rms)}
    if period_nonlinear is not None:
        out["period_fit_error_nonlinear"] = _num(f.period / period_nonlinear - 1.0)
    if ex["decay_rate"] > 0:
        out["decay_ratio_fit"] = _num(f.rate / ex["decay_rate"])
    return out


def _friction_fit_keys(t, s, R, ex, period_nonlinear):
    """measure_oscillation's period_friction_fit* / friction_fit_* keys."""
    f = _osc.friction_fit(t, s, reference=0.0, strict=False)
    if not f.ok:
        return {"friction_fit_message": f.message}
    out = {"period_friction_fit": _num(f.period_undamped),
           "period_friction_fit_err": _num(f.period_undamped_err),
           "period_friction_fit_error": _num(f.period_undamped / ex["period"] - 1.0),
           "friction_fit_rate": _num(f.rate), "friction_fit_rate_err": _num(f.rate_err),
           "friction_fit_band": _num(f.friction / R),
           "friction_fit_band_err": _num(f.friction_err / R),
           "friction_fit_arrest_time": _num(f.arrest_time),
           "friction_fit_residual_rms": _num(f.residual_rms)}
    if period_nonlinear is not None:
        out["period_friction_fit_error_nonlinear"] = _num(f.period_undamped / period_nonlinear
                                                          - 1.0)
    return out


def measure_oscillation(path):
    """Mode-2 oscillation of a drop against Rayleigh (Eqs. 26–27) and Lamb.

    Signal: semi-axis difference s(t) = a_x − a_y (2D) or a_x − (a_y + a_z)/2 (3D),
    semi-axes from second moments (:func:`~isph.measure.oscillation.drop_axes`, with the
    Δx cell correction), one value per frame; it oscillates about 0 with the mode-2
    period.  Period by zero crossings and FFT (:func:`~isph.measure.oscillation.
    oscillation_period`, reference 0), envelope decay rate
    (:func:`~isph.measure.oscillation.decay_rate`), Fig. 4c over-damping test
    (:func:`~isph.measure.oscillation.overdamped`).

    Keys
    ----
    t, axis_x, axis_y[, axis_z], signal : per-frame time series [s], [m]
    R : equal-area/volume radius of the liquid particles [m]
    period, period_err : recommended period and uncertainty [s] (None if not measurable)
    period_fft, period_fft_err, period_zc, period_zc_err, n_periods, n_crossings
    period_exact : Eq. 26 (2D) / Eq. 27 (3D) with the configured σ [s]
    period_error : period/period_exact − 1
    sigma : configured σ [N/m];  sigma_measured : σ from the measured period (inverse of
        Eq. 26/27) [N/m];  sigma_ratio : sigma_measured/sigma
    decay_rate, decay_rate_err : envelope rate γ [1/s];  decay_rate_exact : Lamb
        4ν/R² (2D) / 5ν/R² (3D) [1/s];  decay_ratio : decay_rate/decay_rate_exact
    overdamped : bool, no complete oscillation (paper Fig. 4c)
    period_message : why the period is None, if it is
    period_halfcycle : 2 × the mean spacing of consecutive zero crossings (either
        direction, same Schmitt trigger) [s]; needs only two crossings, so it still reads a
        strongly damped drop whose ``period`` is None (then it is the only estimate; it is
        biased by an offset of the mean, which same-direction spacings cancel)
    period_halfcycle_error : period_halfcycle/period_exact − 1
    period_nonlinear : oscillating_drop released at rest: the inviscid *nonlinear*
        period of the configured initial ellipse / prolate spheroid [s]
        (:mod:`isph.drop_reference`; for the paper's A/B = 2.0/1.6 Eq. 26 × 1.0096 in
        2D, Eq. 27 × 1.0126 in 3D); None otherwise
    period_error_nonlinear : period/period_nonlinear − 1
    period_fit, period_fit_err : the damped oscillation's period 2π/ω from one damped sine
        fitted to the whole signal (:func:`~isph.measure.oscillation.damped_sine_fit`) [s];
        reads records with only 2–3 zero crossings and is not biased by the damping the
        way the FFT peak of a short record is
    period_fit_error, period_fit_error_nonlinear : period_fit/period_exact − 1,
        period_fit/period_nonlinear − 1
    period_undamped_fit, period_undamped_fit_err, period_undamped_fit_error : 2π/√(ω² + γ²)
        [s], the fitted oscillator's period without its damping (a linear dashpot's), and
        its error against period_exact
    decay_rate_fit, decay_rate_fit_err : the fit's γ [1/s];  decay_ratio_fit : over Lamb
    fit_residual_rms : the fit's rms misfit over its amplitude;  fit_message : why the
        fit's numbers are None, if they are
    period_friction_fit, period_friction_fit_err : the undamped period 2π/ω of an
        oscillator with viscous and dry (Coulomb) friction fitted to the whole signal
        (:func:`~isph.measure.oscillation.friction_fit`) [s]: free of the bias that a
        dry-friction decay puts in the damped sine's period and in the zero crossings
    period_friction_fit_error, period_friction_fit_error_nonlinear : against
        period_exact, period_nonlinear
    friction_fit_rate, friction_fit_rate_err : its viscous γ [1/s]
    friction_fit_band, friction_fit_band_err : its dry-friction band x_c over R (each
        half-cycle loses 2x_c of the signal; inside ±x_c the drop stays deformed)
    friction_fit_arrest_time : when the fitted oscillator stops [s] (None: not within the
        record);  friction_fit_residual_rms : its rms misfit over |x₀|
    friction_fit_message : why the friction fit's numbers are None, if they are
    """
    from ..scenes.oscillating_drop import exact
    cfg, der, frames = _load(path)
    dim = der.dim
    t, ax = [], []
    for fr in frames:
        ax.append(_osc.drop_axes(fr.x[_fluid(fr)], der.dx).moments)
        t.append(fr.t)
    t = np.asarray(t)
    ax = np.asarray(ax)
    s = ax[:, 0] - ax[:, 1:].mean(axis=1)
    n = int(np.count_nonzero(_fluid(frames[0])))
    R = float(_osc.equivalent_radius(n, der.dx, dim))
    ex = exact(R, der.rho, der.sigma, der.mu, dim)
    out = {"t": _nums(t), "axis_x": _nums(ax[:, 0]), "axis_y": _nums(ax[:, 1])}
    if dim == 3:
        out["axis_z"] = _nums(ax[:, 2])
    out.update({"signal": _nums(s), "R": R, "sigma": der.sigma,
                "period_exact": ex["period"], "decay_rate_exact": ex["decay_rate"]})
    keys = ("period", "period_err", "period_fft", "period_fft_err", "period_zc",
            "period_zc_err", "n_periods", "n_crossings", "period_error", "sigma_measured",
            "sigma_ratio", "decay_rate", "decay_rate_err", "decay_ratio", "period_halfcycle",
            "period_halfcycle_error", "period_nonlinear", "period_error_nonlinear",
            "period_fit", "period_fit_err", "period_fit_error", "period_fit_error_nonlinear",
            "period_undamped_fit", "period_undamped_fit_err", "period_undamped_fit_error",
            "decay_rate_fit", "decay_rate_fit_err", "decay_ratio_fit", "fit_residual_rms",
            "period_friction_fit", "period_friction_fit_err", "period_friction_fit_error",
            "period_friction_fit_error_nonlinear", "friction_fit_rate", "friction_fit_rate_err",
            "friction_fit_band", "friction_fit_band_err", "friction_fit_arrest_time",
            "friction_fit_residual_rms")
    out.update({k: None for k in keys})
    ratio = _nonlinear_ratio(cfg, dim)
    if ratio is not None:
        out["period_nonlinear"] = ratio * ex["period"]
    out["period_message"] = ""
    out["fit_message"] = out["friction_fit_message"] = ""
    if len(t) >= 8:
        pr = _osc.oscillation_period(t, s, reference=0.0, strict=False)
        out["n_crossings"] = pr.n_crossings
        out["n_periods"] = _num(pr.n_periods)
        if pr.ok:
            out.update({"period": _num(pr.period), "period_err": _num(pr.period_err),
                        "period_fft": _num(pr.period_fft),
                        "period_fft_err": _num(pr.period_fft_err),
                        "period_zc": _num(pr.period_zc), "period_zc_err": _num(pr.period_zc_err),
                        "period_error": _num(pr.period / ex["period"] - 1.0)})
            if out["period_nonlinear"] is not None:
                out["period_error_nonlinear"] = _num(pr.period / out["period_nonlinear"] - 1.0)
            sm = float(_osc.sigma_from_period(pr.period, R, der.rho, dim))
            out["sigma_measured"] = sm
            out["sigma_ratio"] = sm / der.sigma
        else:
            out["period_message"] = pr.message
        dr = _osc.decay_rate(t, s, reference=0.0, strict=False)
        if dr.ok:
            out["decay_rate"] = _num(dr.rate)
            out["decay_rate_err"] = _num(dr.rate_err)
            if ex["decay_rate"] > 0:
                out["decay_ratio"] = _num(dr.rate / ex["decay_rate"])
        out.update(_damped_fit_keys(t, s, ex, out["period_nonlinear"]))
        out.update(_friction_fit_keys(t, s, R, ex, out["period_nonlinear"]))
        out["overdamped"] = _osc.overdamped(t, s, reference=0.0)
        times, _ = _osc._crossings(t, s, 0.1)
        if times.size >= 2:
            th = 2.0 * float(np.mean(np.diff(times)))
            out["period_halfcycle"] = th
            out["period_halfcycle_error"] = th / ex["period"] - 1.0
    else:
        out["period_message"] = f"only {len(t)} frames: need at least 8"
        out["fit_message"] = out["friction_fit_message"] = out["period_message"]
        out["overdamped"] = None
    out.update(measure_status(path))
    return out


# --------------------------------------------------------------------------- fluctuation
def _periodic_box(cfg):
    """Periodic box lengths of the scene (0 on non-periodic axes), from its builder."""
    from ..run import build
    _, setup = build(cfg)
    return setup.box.lengths[: cfg["dim"]]


def measure_fluctuation(path, max_frames=200):
    """Normalised fluctuation kinetic energy Ê′ (paper Eq. 28, Fig. 5) per frame.

    Ê′ = Σ_a |u_a − ū_a|² / Σ_a |ū_a|², ū_a = Σ_b u_b W_ab m_b/ρ_b over the liquid
    particles (a and b; wall particles are left out), Wendland C2 of support 2h, periodic
    axes of the scene respected (:func:`~isph.measure.fluctuation.fluctuation_energy`).
    Frames without mean flow (e.g. t = 0 at rest) give None.  At most ``max_frames``
    frames, evenly spaced.

    Keys
    ----
    t : frame times [s];  fluctuation : Ê′ per frame (None where undefined)
    fluctuation_mean, fluctuation_median : over the frames where it is defined
    fluctuation_late_mean : mean over the late frames (t ≥ 0.75 t_last)
    """
    cfg, der, frames = _load(path)
    box = _periodic_box(cfg)
    box = box if np.any(box > 0) else None
    frames = _subsample(frames, max_frames)
    t, e = [], []
    for fr in frames:
        f = _fluid(fr)
        try:
            val = _fl.fluctuation_energy(fr.x[f], fr.v[f], der.m, der.rho, der.h, der.dim, box)
        except ValueError:
            val = None
        t.append(fr.t)
        e.append(val)
    good = np.array([v for v in e if v is not None], dtype=float)
    t_last = frames[-1].t
    late = np.array([v for tt, v in zip(t, e) if v is not None and tt >= LATE_FRACTION * t_last],
                    dtype=float)
    out = {"t": _nums(t), "fluctuation": [_num(v) for v in e],
           "fluctuation_mean": _num(good.mean()) if good.size else None,
           "fluctuation_median": _num(np.median(good)) if good.size else None,
           "fluctuation_late_mean": _num(late.mean()) if late.size else None}
    out.update(measure_status(path))
    return out


# ------------------------------------------------------------------------- contact angle
def capillary_length(cfg):
    """√(σ/(ρ g)) [m] of a sessile scene's gravity, g its component into the wall (−z);
    inf without gravity.  Gravity with a component along the wall is refused (the drop
    is then not at rest on it)."""
    g = np.asarray(cfg["gravity"], dtype=float)
    if np.any(g[:-1] != 0.0) or g[-1] > 0.0:
        raise ValueError(f"config key 'gravity' = {list(g)}: a sessile drop's angle needs "
                         "gravity along -z, into the wall, or none")
    if g[-1] == 0.0:
        return math.inf
    return math.sqrt(float(cfg["fluid.sigma"]) / (float(cfg["fluid.rho"]) * -g[-1]))


def _angles(fr, der, wall_level, lc=math.inf):
    """(paper angle, cap-fit angle, particles below the wall, wall gap, gravity-fit angle)
    of one frame (the last None without gravity, ``lc`` = inf).

    The wall row that locates the contact point is the liquid within
    max(1, gap/Δx + 1/2)·Δx of the wall, gap = lowest liquid centre − Δx/2: the pressure
    of the wall particles can hold the first liquid row off the lattice position Δx/2."""
    x = fr.x[_fluid(fr)]
    below = x[:, -1] < wall_level - 0.5 * der.dx
    x = x[~below]
    gap = float(x[:, -1].min() - wall_level - 0.5 * der.dx)
    if gap > der.dx:  # lowest row more than 1.5 Δx up: the drop has left the wall
        return None, None, int(np.count_nonzero(below)), gap, None
    band = max(1.0, gap / der.dx + 0.5 + 1e-6)
    surf = _ca.surface_particles(x, der.dx, der.h, wall_level=wall_level)
    try:
        paper = _ca.contact_angle_paper(x, wall_level, der.dx, der.h, surface=surf,
                                        wall_band=band).angle
    except ValueError:
        paper = None
    try:
        cap = _ca.contact_angle_capfit(x, wall_level, der.dx, der.h, surface=surf).angle
    except ValueError:
        cap = None
    grav = None
    if cap is not None and math.isfinite(lc):
        try:
            grav = _ca.contact_angle_gravity_fit(x, wall_level, der.dx, der.h, lc,
                                                 surface=surf).angle
        except ValueError:
            grav = None
    return paper, cap, int(np.count_nonzero(below)), gap, grav


def wall_standoff(fr, dx, band=3.0):
    """How far the liquid's first row rests from the wall [Δx]: every liquid particle
    within ``band`` Δx of the wall picks its nearest wall particle; each picked wall
    particle keeps its closest liquid particle; the median of those distances (1 on the
    lattice; None when no liquid is that close)."""
    from scipy.spatial import cKDTree
    f = _fluid(fr)
    if f.all() or not f.any():
        return None
    d, j = cKDTree(fr.x[~f]).query(fr.x[f], distance_upper_bound=band * dx)
    ok = np.isfinite(d)
    if not ok.any():
        return None
    best = np.full(int(np.count_nonzero(~f)), np.inf)
    np.minimum.at(best, j[ok], d[ok])
    return float(np.median(best[np.isfinite(best)]) / dx)


def measure_contact_angle(path, max_frames=40):
    """Apparent contact angle of a sessile drop (paper §3.2, Figs. 7–8) against Eq. 24.

    Two methods (:mod:`isph.measure.contact_angle`), on the wall plane y = 0 (2D) /
    z = 0 (3D) of the sessile_drop scene: the paper's (surface particles by a kernel sum,
    a straight line through the six nearest the contact point; 2D: mean of the left and
    right contact points) and a circle/sphere fit to the free surface above 2Δx.  The
    expected angle is the configured ``wall.contact_angle_deg`` (Eq. 24 sets s_ls from it).
    An angle is None in a frame where it cannot be measured (e.g. the liquid spread into
    a film too thin for a cap fit, or left the wall).

    Keys
    ----
    angle_paper, angle_capfit : last frame [deg] (None if the drop left the wall)
    angle_expected : the configured θ [deg] (None when ``wall.strength_ratio`` sets s_ls)
    error_deg : angle_paper − angle_expected (last frame) [deg]
    error_capfit_deg : angle_capfit − angle_expected [deg]
    angle_paper_late_mean, angle_paper_late_std, angle_capfit_late_mean,
    angle_capfit_late_std : over the late frames (t ≥ 0.75 t_last) [deg]
    error_late_deg : angle_paper_late_mean − angle_expected [deg]
    error_capfit_late_deg : angle_capfit_late_mean − angle_expected [deg] (the macroscopic
        angle's error; the one ``wall.wetting_model: calibrated`` is built to remove)
    t, angles_paper, angles_capfit : time series (at most ``max_frames`` frames) [s], [deg]
    n_below_wall, n_below_wall_max : liquid particles more than Δx/2 below the wall plane
        (penetrated into the wall), last frame and worst frame; they are left out of the
        angle measurements
    wall_gap : lowest liquid particle centre − Δx/2 above the wall, last frame [m] (0 on
        the lattice; > 0 when the drop is held off the wall or lifts off)
    detached : the last frame's lowest liquid row is more than 1.5Δx above the wall (the
        drop left it; its angles are None)
    capillary_length : √(σ/(ρ g)) [m] of the run's gravity (None without gravity)
    angle_gravity_fit, angle_gravity_fit_late_mean, angle_gravity_fit_late_std,
    angles_gravity_fit : with gravity only (None otherwise): the angle of the
        Young–Laplace profile fitted to the outline
        (:func:`isph.measure.contact_angle.contact_angle_gravity_fit`) — under gravity
        the drop is no cap, and the cap fit reads low for θ > 90° (150° at Bo 0.5: 129°)
    error_gravity_fit_late_deg : angle_gravity_fit_late_mean − angle_expected [deg]
    angle_macro_late_mean, angle_macro_late_std, error_macro_late_deg : the macroscopic
        angle — the gravity fit's with gravity, the cap fit's without (what
        ``wall.wetting_model: calibrated`` is built to give)
    wall_standoff : median distance from the liquid's first row to the wall particles
        it rests on, late frames [Δx] (1 on the lattice; :func:`wall_standoff`).  The
        wall carries the liquid's full PPE pressure (≈ −P_v) but only s_ls of its
        cohesion, so the first row rests further out as θ grows — 0.95 Δx at 10°,
        1.5 Δx at 60°, 2.15 Δx at 90° (2D, R0/Δx 20, h/Δx 3.75, t = 11–15) — and the
        drop's base shrinks (cap-fit angle above θ)
    """
    cfg, der, frames = _load(path)
    wall_level = 0.0
    # with wall.strength_ratio set, s_ls does not come from θ: nothing to compare with
    expected = (float(cfg["wall.contact_angle_deg"]) if cfg["wall.strength_ratio"] is None
                else None)
    lc = capillary_length(cfg)
    series = _subsample(frames, max_frames)
    ts, ap, ac, nb, gaps, ag = [], [], [], [], [], []
    for fr in series:
        p, c, b, g, gf = _angles(fr, der, wall_level, lc)
        ts.append(fr.t)
        ap.append(p)
        ac.append(c)
        nb.append(b)
        gaps.append(g)
        ag.append(gf)
    p_last, c_last = ap[-1], ac[-1]
    t_last = frames[-1].t
    stand = [wall_standoff(fr, der.dx) for fr in series if fr.t >= LATE_FRACTION * t_last]
    stand = np.array([v for v in stand if v is not None])
    late_p = np.array([v for t, v in zip(ts, ap) if v is not None and t >= LATE_FRACTION * t_last])
    late_c = np.array([v for t, v in zip(ts, ac) if v is not None and t >= LATE_FRACTION * t_last])
    late_g = np.array([v for t, v in zip(ts, ag) if v is not None and t >= LATE_FRACTION * t_last])

    def stat(a, f):
        return _num(f(a)) if a.size else None

    def error(angle):
        return _num(angle - expected) if angle is not None and expected is not None else None
    out = {"angle_paper": _num(p_last), "angle_capfit": _num(c_last), "angle_expected": expected,
           "error_deg": error(p_last), "error_capfit_deg": error(c_last),
           "angle_paper_late_mean": stat(late_p, np.mean),
           "angle_paper_late_std": stat(late_p, np.std),
           "angle_capfit_late_mean": stat(late_c, np.mean),
           "angle_capfit_late_std": stat(late_c, np.std),
           "t": _nums(ts), "angles_paper": [_num(v) for v in ap],
           "angles_capfit": [_num(v) for v in ac], "n_below_wall": nb[-1],
           "n_below_wall_max": max(nb), "wall_gap": gaps[-1],
           "detached": bool(gaps[-1] > der.dx),
           "wall_standoff": _num(np.mean(stand)) if stand.size else None,
           "capillary_length": _num(lc) if math.isfinite(lc) else None,
           "angle_gravity_fit": _num(ag[-1]),
           "angle_gravity_fit_late_mean": stat(late_g, np.mean),
           "angle_gravity_fit_late_std": stat(late_g, np.std),
           "angles_gravity_fit": [_num(v) for v in ag]}
    out["error_late_deg"] = error(out["angle_paper_late_mean"])
    out["error_capfit_late_deg"] = error(out["angle_capfit_late_mean"])
    out["error_gravity_fit_late_deg"] = error(out["angle_gravity_fit_late_mean"])
    macro = "angle_gravity_fit" if math.isfinite(lc) else "angle_capfit"
    out["angle_macro_late_mean"] = out[f"{macro}_late_mean"]
    out["angle_macro_late_std"] = out[f"{macro}_late_std"]
    out["error_macro_late_deg"] = error(out["angle_macro_late_mean"])
    out.update(measure_status(path))
    return out


# ---------------------------------------------------------------------------------- rise
def measure_rise(path, max_frames=60):
    """Capillary rise in the 2D slot (paper §3.3, Table 1) against Jurin.

    Heights above the outer level (:func:`~isph.measure.rise.rise_height`): the outer
    level is the far-field level z∞ of the reservoir, fitted with the two outer menisci's
    exponential tails (:func:`~isph.measure.rise.outer_level_fit`, strips ≥ 2 l_c from
    the plates; in a box whose reservoir is shorter than 6 l_c the mean below, with
    ``outer_level_method`` saying so); ``outer_level_mean`` is the plain mean over the middle half of the
    reservoir (until session 9 the reference: it stands 0.03–0.04 mm above z∞ in the
    default 10 l_c box, i.e. it read the rise 0.7–1.4 % low); the meniscus
    bottom is the top at the slot centre; the mean column height is the mean height of
    the liquid surface across the slot.  References: Jurin h_b = 2σ cos θ/(ρ g w) for
    the meniscus bottom and h̄ = h_b + A_men/w for the mean height (meniscus correction,
    REFERENCES.md).  The primary comparison is the mean height with the meniscus
    correction (``error``): it averages over the surface particles, while the bottom is
    one strip of them.  The area height (liquid area between the plates / w, the primary
    height until session 9) reads high by the slot's crowding: the calibrated wall packs
    the column 5–7 % denser than one particle per Δx² (``slot_fill``), which also makes
    the SPH column that much heavier (``numerics.density_relaxation`` removes it).

    Keys
    ----
    height_bottom, height_mean, height_contact : last frame [m]
    jurin_bottom, jurin_mean : Jurin, and Jurin + meniscus correction [m]
    error : height_mean/jurin_mean − 1;  error_bottom : height_bottom/jurin_bottom − 1
    outer_level, outer_level_std : absolute far-field level z∞ and the spread of the
        strip tops about the tail fit [m]
    outer_level_mean, outer_tail_amplitude : mean top over the middle half of the
        reservoir, and the fitted amplitude A of the outer menisci's tails [m]
    outer_level_method : "tail_fit", or "mean (reservoir < 6 l_c)" where the box is too
        narrow to fit the far-field level (outer_level is then the mean, as before)
    error_vs_mean_level : height_mean/jurin_mean − 1 with heights from outer_level_mean
    height_area, error_area : area height [m] (last frame) and height_area/jurin_mean − 1
    slot_fill : particles per Δx² in the column below the meniscus (last frame; 1 = the
        lattice, None when the column is shorter than 8Δx)
    width, capillary_length [m], theta_deg, sigma [N/m]
    t, heights_mean, heights_bottom : time series (≤ ``max_frames`` frames) [s], [m]
    drift_mean : relative change of height_mean over the late frames (settling check)
    paper_analytic, paper_sph : the paper's Table 1 heights for this width [m] (None if
        the width is not one of 0.50/0.75/1.00 mm)
    meniscus_theta_deg, meniscus_radius, sigma_meniscus, sigma_meniscus_ratio : the
        circular arc fitted to the late frames' mean strip tops, 1 Δx clear of the plates
        (:func:`~isph.measure.rise.meniscus_fit`): apparent contact angle [deg], radius
        [m], and the tension σ_m = ρ g h_b / k the meniscus exerts [N/m] and σ_m/σ, h_b
        the fitted bottom above the late mean outer level, so that error_bottom ≈
        (σ_m/σ)(cos θ_m/cos θ) − 1 for the late frames (None where the slot is narrower
        than ``MENISCUS_MIN_STRIPS`` = 12 Δx or the tops are no arc across it; σ_m None
        for a flat meniscus)
    meniscus_theta_range_deg : (min, max) of θ_m over margins of 0, 1, 2 Δx (the fit's
        sensitivity to the strips next to the plates)
    meniscus_theta_series_deg, sigma_meniscus_ratio_series : θ_m and σ_m/σ of each frame
        of the ``t`` series on its own (the same fit, one frame's tops; None where that
        frame has none): whether two columns that stop apart differ in the angle their
        menisci meet the plates at (contact-angle hysteresis) or in the tension ρ g h_b /
        k, i.e. in a column that the plates hold off its hydrostatic balance
    outer_contact_height, outer_theta_deg : the reservoir's contact line on the plates'
        outer faces above outer_level [m] (last frame), and the angle it implies on a
        single vertical plate, h_c = l_c √(2(1 − sin θ)) (:func:`~isph.measure.rise.
        outer_contact`): the vertical wall's apparent angle, free of the slot
    in_plates, in_plates_depth_max : fluid particles inside the plates (more than Δx/4
        past a face, above the plates' bottom ends), mean per frame over the late frames,
        and the deepest of them [Δx] (a wetting wall draws contact-line particles into
        its lattice's hollows)
    """
    from ..scenes.capillary_rise import exact, layout
    cfg, der, frames = _load(path)
    lay = layout(cfg, der)
    w, t_pl, L = lay["width"], lay["plate_thickness"], lay["domain_width"]
    span = L - w - 2.0 * t_pl
    q = 0.25 * span
    outside = [(-0.5 * L - 1e-12, -0.5 * L + q), (0.5 * L - q, 0.5 * L + 1e-12)]
    theta = float(cfg["wall.contact_angle_deg"])
    ex = exact(der.sigma, theta, der.rho, lay["g"], w)

    def liquid(fr):
        """Liquid positions with x wrapped into the period centred on the slot."""
        x = fr.x[_fluid(fr)].copy()
        x[:, 0] = (x[:, 0] + 0.5 * L) % L - 0.5 * L
        return x
    lc = lay["capillary_length"]
    tail = ({"face_lo": -0.5 * w - t_pl, "face_hi": 0.5 * w + t_pl, "period": L,
             "capillary_length": lc} if span >= _rise.tail_fit_min_span(lc) else None)
    series = _subsample(frames, max_frames)
    xl = [liquid(fr) for fr in series]
    hs = [_rise.rise_height(x, -0.5 * w, 0.5 * w, der.dx, outside=outside, tail=tail)
          for x in xl]
    last = hs[-1]
    hm = np.array([h["mean_column"] for h in hs])
    t_last = frames[-1].t
    tt = np.array([fr.t for fr in series])
    late = hm[tt >= LATE_FRACTION * t_last]
    drift = (late[-1] - late[0]) / late[-1] if late.size > 1 and late[-1] != 0 else None
    row = PAPER_TABLE1_MM.get(round(w * 1e3, 2))
    late_idx = np.flatnonzero(tt >= LATE_FRACTION * t_last)
    men = _meniscus([xl[k] for k in late_idx], [hs[k]["outer_level"] for k in late_idx], w,
                    der, lay["g"])
    per_frame = [_meniscus([xk], [hk["outer_level"]], w, der, lay["g"])
                 for xk, hk in zip(xl, hs)]
    hc, th_out = _rise.outer_contact(xl[-1], -0.5 * w - t_pl, 0.5 * w + t_pl, der.dx,
                                     last["outer_level"], lc)
    out = {"height_bottom": _num(last["meniscus_bottom"]), "height_mean": _num(last["mean_column"]),
           "height_contact": _num(last["contact_line"]),
           "jurin_bottom": _num(ex["height_bottom"]), "jurin_mean": _num(ex["height_mean"]),
           "error": _num(last["mean_column"] / ex["height_mean"] - 1.0),
           "error_bottom": _num(last["meniscus_bottom"] / ex["height_bottom"] - 1.0),
           "outer_level": last["outer_level"], "outer_level_std": last["outer_level_std"],
           "outer_level_mean": last["outer_level_mean"],
           "outer_level_method": "tail_fit" if tail else "mean (reservoir < 6 l_c)",
           "outer_tail_amplitude": _num(last["tail_amplitude"]),
           "error_vs_mean_level": _num((last["mean_column"] + last["outer_level"]
                                        - last["outer_level_mean"]) / ex["height_mean"] - 1.0),
           "height_area": _num(last["area_height"]),
           "error_area": _num(last["area_height"] / ex["height_mean"] - 1.0),
           "slot_fill": _num(last["slot_fill"]),
           "width": w, "capillary_length": lc, "theta_deg": theta,
           "sigma": der.sigma, "t": _nums(tt), "heights_mean": _nums(hm),
           "heights_bottom": _nums([h["meniscus_bottom"] for h in hs]),
           "drift_mean": _num(drift),
           "paper_analytic": row[0] * 1e-3 if row else None,
           "paper_sph": row[1] * 1e-3 if row else None,
           "outer_contact_height": _num(hc), "outer_theta_deg": _num(th_out), **men,
           "meniscus_theta_series_deg": [m["meniscus_theta_deg"] for m in per_frame],
           "sigma_meniscus_ratio_series": [m["sigma_meniscus_ratio"] for m in per_frame],
           **_in_plates([xl[k] for k in late_idx], w, t_pl, der.dx,
                        cfg["geometry.depth"] - cfg["geometry.immersion"])}
    out.update(measure_status(path))
    return out


def _in_plates(xl, w, t_pl, dx, y_bottom):
    """in_plates keys of :func:`measure_rise`: fluid particles more than Δx/4 inside a
    plate (|x| in (w/2, w/2 + t), above the plates' bottom ends y_bottom), over frames."""
    depth = []
    for x in xl:
        d = np.abs(x[:, 0]) - 0.5 * w
        inside = (d > 0.25 * dx) & (d < t_pl - 0.25 * dx) & (x[:, 1] > y_bottom + 0.25 * dx)
        # distance to the nearest face of the plate (either side, or its bottom end)
        depth.append(np.minimum(np.minimum(d[inside], t_pl - d[inside]),
                                x[inside, 1] - y_bottom) / dx)
    return {"in_plates": float(np.mean([a.size for a in depth])),
            "in_plates_depth_max": float(max((a.max() for a in depth if a.size), default=0.0))}


def _slot_tops(xl, w, dx):
    """Mean liquid top of each Δx strip inside the slot |x| < w/2 over the frames whose
    liquid positions are ``xl`` (strips present in every frame): (xs, top) [m], or None
    where fewer than ``MENISCUS_MIN_STRIPS`` strips are common to all frames."""
    tops = []
    for x in xl:
        xs, top = _rise._tops(x, dx)
        ins = np.abs(xs) < 0.5 * w
        tops.append(dict(zip(np.round(xs[ins] / dx, 3), top[ins])))
    common = sorted(set.intersection(*(set(t) for t in tops))) if tops else []
    if len(common) < MENISCUS_MIN_STRIPS:
        return None
    return (np.array(common) * dx,
            np.array([[t[k] for k in common] for t in tops]).mean(axis=0))


def _arc_fits(xs, top, w, dx):
    """:func:`~isph.measure.rise.meniscus_fit` of the tops for margins 0, 1, 2 Δx (those
    that fit): {margin: fit}."""
    fits = {}
    for margin in (0.0, 1.0, 2.0):
        try:
            fits[margin] = _rise.meniscus_fit(xs, top, -0.5 * w, 0.5 * w, dx, margin)
        except ValueError:
            pass
    return fits


def _meniscus(xl, levels, w, der, g):
    """Meniscus keys of :func:`measure_rise`: circle fit to the mean strip tops in the
    slot of the late frames (their liquid positions ``xl``, x wrapped about the slot, and
    outer levels ``levels``)."""
    keys = ("meniscus_theta_deg", "meniscus_radius", "sigma_meniscus", "sigma_meniscus_ratio",
            "meniscus_theta_range_deg")
    none = dict.fromkeys(keys)
    tops = _slot_tops(xl, w, der.dx)
    if tops is None:
        return none
    level = float(np.mean(levels))
    fits = _arc_fits(*tops, w, der.dx)
    f = fits.get(1.0)
    if f is None or f["at_bound"]:
        return none
    sig = der.rho * g * (f["bottom"] - level) / f["curvature"] if f["curvature"] else None
    th = [v["theta_deg"] for v in fits.values()]
    return {"meniscus_theta_deg": f["theta_deg"], "meniscus_radius": _num(f["radius"]),
            "sigma_meniscus": _num(sig),
            "sigma_meniscus_ratio": None if sig is None else _num(sig / der.sigma),
            "meniscus_theta_range_deg": [min(th), max(th)]}


def measure_plug(path):
    """A liquid plug in a slot without gravity (``slot_plug``): the suction the slot
    meniscus holds and its apparent angle, against Young–Laplace and Jurin.

    Over the late frames (t ≥ ``LATE_FRACTION``·t_last).  The suction is the physical
    pressure (Frame.p, virial removed) minus p_o of the liquid farther than 2h from both
    ends' lowest points, on the slot's centreline (|x| < Δx; ``suction``) and over the
    whole width (``suction_mean``).  The two differ: within ~2Δx of a plate the wall's
    attraction raises the pressure to 0.2–0.5 of the centre's suction.  The centreline
    is what a capillary rise in this slot hangs from: there the pair forces have no
    vertical part (the slot's mirror symmetry), so the pressure falls hydrostatically,
    ρ g, from the outer level to the meniscus bottom, and ρ g h_b = p_flat − suction,
    p_flat the bulk pressure under a flat free surface (the reservoir), which the
    engine's Eqs. 22–23 virial sets to p_o only up to its own error (a flat slab reads
    −0.6 Pa at h/Δx 3.5 and +1.4 Pa at 3.75 for this liquid at Δx 0.0625 mm:
    ``benchmarks/slot_plug.py`` measures it and reports the rise's h_b/h_J with it).
    ``jurin_ratio`` = suction/(−2σ cos θ/w), θ the set angle, is that ratio with p_flat
    = p_o.  The ends are fitted as circular arcs (:func:`~isph.measure.rise.meniscus_fit`
    on the mean strip tops of the top end, and of the bottom end mirrored), 1 Δx clear of
    the plates, in slots at least ``MENISCUS_MIN_STRIPS`` Δx wide; the fit of a lattice
    staircase reads 2–5° off at 12–24 Δx (tests/test_slot_plug.py), so θ_m is a
    coarse reading there.

    Keys
    ----
    suction, suction_err : late mean of p − p_o on the centreline between the ends, and
        its standard error over the frames [Pa];  suction_mean : the same over the width
    suction_jurin : −2σ cos θ / w [Pa];  jurin_ratio : suction / suction_jurin;
        error : jurin_ratio − 1
    theta_top_deg, theta_bottom_deg, theta_deg : apparent angle of each end and their
        mean [deg] (None: slot narrower than MENISCUS_MIN_STRIPS Δx, or no arc)
    theta_range_deg : (min, max) over both ends and margins 0, 1, 2 Δx
    curvature : mean k of the two ends [1/m];  sigma_implied, sigma_implied_ratio :
        −suction/k [N/m] and its ratio to σ (the tension the arcs carry)
    in_wall : fluid particles inside the plates (more than Δx/4 past a face), late mean
        per frame;  in_wall_depth_max : deepest of them [Δx] (measure_rise's in_plates)
    speed_mean, capillary_number : late mean particle speed [m/s] and μ·speed/σ (the
        residual flow of a plug that should be at rest)
    frames_used, frames_short_step : late frames averaged, and those left out because
        their last step was shorter than ``SHORT_STEP`` × the late median Δt (only with
        numerics.density_relaxation, whose source scales as 1/Δt²)
    width [m], theta_set_deg, sigma [N/m], t, suction_series : per frame [s], [Pa]
    """
    from ..scenes.slot_plug import layout
    cfg, der, frames = _load(path)
    if cfg["scene"] != "slot_plug":
        raise ValueError(f"isph measure plug reads slot_plug runs, not {cfg['scene']!r}")
    lay = layout(cfg, der)
    w, dx, h = lay["width"], der.dx, der.h
    p_o = float(cfg["numerics.p_ambient"])
    theta = float(cfg["wall.contact_angle_deg"])
    suction_jurin = -2.0 * der.sigma * math.cos(math.radians(theta)) / w

    def liquid(fr):
        return fr.x[_fluid(fr)]

    def middle(fr):
        """p − p_o of the liquid 2h clear of both ends' lowest points: (centreline mean,
        mean over the width), or None where no liquid lies there."""
        x = liquid(fr)
        p = fr.p[_fluid(fr)] - p_o
        xs, top = _rise._tops(x, dx)
        _, bot = _rise._tops(x * np.array([1.0, -1.0]), dx)
        inside = np.abs(xs) < 0.5 * w
        y_hi, y_lo = top[inside].min() - 2.0 * h, -bot[inside].min() + 2.0 * h
        sel = (np.abs(x[:, 0]) < 0.5 * w) & (x[:, 1] > y_lo) & (x[:, 1] < y_hi)
        axis = sel & (np.abs(x[:, 0]) < dx)
        if not np.count_nonzero(axis):
            return None
        return float(p[axis].mean()), float(p[sel].mean())

    series = [middle(fr) for fr in frames]
    late = _late(frames)
    late_vals = series[len(frames) - len(late):]  # _late is a tail of the frames
    # with numerics.density_relaxation the source carries α·excess/Δt², so a frame whose
    # last step was cut short to land on the frame time (Δt halved when the stability
    # limit falls just below the remaining interval) reads that pressure up to 4× (a
    # 2D plug at 16 Δx, h/Δx 3.75: one late frame at 0.15 of the others' suction)
    dts = np.array([fr.dt for fr in late])
    short = (dts < SHORT_STEP * np.median(dts)) if cfg["numerics.density_relaxation"] > 0 \
        else np.zeros(len(late), dtype=bool)
    vals = np.array([v for v, cut in zip(late_vals, short) if not cut and v is not None])
    if vals.size == 0:
        raise ValueError(f"{path}: no liquid lies 2h clear of both plug ends: the plug "
                         "is too short to read its suction (raise geometry.plug_length)")
    suction = float(vals[:, 0].mean())
    err = float(vals[:, 0].std(ddof=1) / math.sqrt(len(vals))) if len(vals) > 1 else None
    xl = [liquid(fr) for fr in late]
    ends = {"top": _slot_tops(xl, w, dx),
            "bottom": _slot_tops([x * np.array([1.0, -1.0]) for x in xl], w, dx)}
    th, ks, rng = {}, [], []
    for name, tops in ends.items():
        fits = _arc_fits(*tops, w, dx) if tops is not None else {}
        f = fits.get(1.0)
        th[name] = None if f is None or f["at_bound"] else f["theta_deg"]
        if th[name] is not None:
            ks.append(f["curvature"])
            rng += [v["theta_deg"] for v in fits.values() if not v["at_bound"]]
    k = float(np.mean(ks)) if len(ks) == 2 else None
    sig = -suction / k if k else None
    inside = _in_plates(xl, w, lay["plate_thickness"], dx, -lay["overhang"])
    speed = float(np.mean([np.linalg.norm(fr.v[_fluid(fr)], axis=1).mean() for fr in late]))
    thetas = [v for v in th.values() if v is not None]
    out = {"suction": suction, "suction_err": _num(err),
           "suction_mean": float(vals[:, 1].mean()), "suction_jurin": suction_jurin,
           "jurin_ratio": suction / suction_jurin, "error": suction / suction_jurin - 1.0,
           "theta_top_deg": _num(th["top"]), "theta_bottom_deg": _num(th["bottom"]),
           "theta_deg": _num(np.mean(thetas)) if len(thetas) == 2 else None,
           "theta_range_deg": [min(rng), max(rng)] if rng else None,
           "curvature": _num(k), "sigma_implied": _num(sig),
           "sigma_implied_ratio": None if sig is None else _num(sig / der.sigma),
           "in_wall": inside["in_plates"], "in_wall_depth_max": inside["in_plates_depth_max"],
           "speed_mean": speed, "capillary_number": der.mu * speed / der.sigma,
           "width": w, "theta_set_deg": theta, "sigma": der.sigma,
           "frames_used": int(len(vals)), "frames_short_step": int(np.count_nonzero(short)),
           "t": _nums([fr.t for fr in frames]),
           "suction_series": _nums([np.nan if v is None else v[0] for v in series])}
    out.update(measure_status(path))
    return out


# ------------------------------------------------------------------------------- laplace
def slab_surface_tension(x, p_gauge, period, der, pressure_gradient="symmetric"):
    """Mechanical surface tension of a flat slab from its pair forces [N/m].

    σ = (1/(2A)) Σ_{pairs} (z_ab f_ab,z − x_ab,∥·f_ab,∥/(d − 1)), f_ab the force on a
    from b, r_ab = r_a − r_b (for a central force f = F r̂, F > 0 repulsive, the summand
    is F (z_ab² − |x_ab,∥|²/(d − 1))/r_ab), A = period^(d−1) the area of one face (two
    faces), the sum over pairs within 2h with the minimum image along the periodic
    axes.  Two contributions (returned separately):

    * ``pair``: the cosine force of Eq. 12 (s_ll) — the Kirkwood–Buff σ of Eqs. 20–21;
    * ``pressure``: the SPH pressure force written as a pair force,
      f_ab = −m² (p'_a L_a + p'_b L_b)/ρ² ∇_aW_ab, p' = p_ISPH − p_o (the engine's gauge),
      L = I for ``symmetric`` (Eq. 3) and L = M⁻¹ for ``renormalised``
      (:func:`isph.forces.renormalisation`).  The symmetric form is isotropic in the bulk
      but not in the surface layer, where p' ≈ −P_v ≫ σ/R; the renormalised form's
      virial is −Σ V p' I, isotropic, so its σ vanishes up to the det-threshold fallback.

    x : (N, d) liquid positions, last axis normal to the slab;  p_gauge : (N,) p_ISPH − p_o
    period : x-period (and y in 3D) [m];  der : :class:`isph.setup.Derived`.
    """
    from scipy.spatial import cKDTree
    from ..capillary import pair_force_array
    d = x.shape[1]
    h = der.h
    xw = np.array(x, dtype=float)
    xw[:, :-1] = np.mod(xw[:, :-1], period)
    xw[:, -1] -= xw[:, -1].min()
    span = xw[:, -1].max() + 4.0 * h + 1.0
    tree = cKDTree(xw, boxsize=[period] * (d - 1) + [span])
    ij = tree.query_pairs(2.0 * h, output_type="ndarray")
    dv = xw[ij[:, 0]] - xw[ij[:, 1]]
    dv[:, :-1] -= period * np.round(dv[:, :-1] / period)
    r = np.linalg.norm(dv, axis=1)
    aniso = (dv[:, -1] ** 2 - np.sum(dv[:, :-1] ** 2, axis=1) / (d - 1)) / r
    q = r / h
    alpha = 7.0 / (4.0 * np.pi * h * h) if d == 2 else 21.0 / (16.0 * np.pi * h ** 3)
    dW = np.where(q < 2.0, -5.0 * alpha * q * (1.0 - 0.5 * q) ** 3 / h, 0.0)
    f_pair = pair_force_array(r, h, der.s_ll)
    area = 2.0 * period ** (d - 1)
    out = {"pair": float(np.sum(f_pair * aniso) / area)}
    grad = (dW / r)[:, None] * dv  # ∇_aW_ab
    if pressure_gradient == "renormalised":
        from ..forces import renormalisation
        # the engine's L = M⁻¹ over a CSR list of the same pairs (both directions)
        n = len(xw)
        rows = np.concatenate([ij[:, 0], ij[:, 1]])
        cols = np.concatenate([ij[:, 1], ij[:, 0]])
        order = np.argsort(rows, kind="stable")
        indptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(np.bincount(rows, minlength=n), out=indptr[1:])
        lengths = np.zeros(3)
        lengths[:d - 1] = period
        L = renormalisation(np.ascontiguousarray(xw), n, indptr,
                            cols[order].astype(np.int32), lengths, h, der.V)[:, :d, :d]
        ga = np.einsum("pij,pj->pi", L[ij[:, 0]], grad)
        gb = np.einsum("pij,pj->pi", L[ij[:, 1]], grad)
        f = -der.m ** 2 / der.rho ** 2 * (p_gauge[ij[:, 0], None] * ga
                                          + p_gauge[ij[:, 1], None] * gb)
    else:
        f = -der.m ** 2 / der.rho ** 2 * (p_gauge[ij[:, 0]] + p_gauge[ij[:, 1]])[:, None] * grad
    s = dv[:, -1] * f[:, -1] - np.sum(dv[:, :-1] * f[:, :-1], axis=1) / (d - 1)
    out["pressure"] = float(np.sum(s) / area)
    return out


def measure_laplace(path, radius_fraction=0.5):
    """Young–Laplace pressure jump of a drop at rest (static_drop) against σ/R, 2σ/R.

    Centre pressure: mean of the physical pressure Frame.p = p_ISPH + P_v (virial
    removed, Eqs. 22–23) of the liquid within ``radius_fraction``·R of the centroid
    (:func:`~isph.measure.laplace.centre_pressure`), averaged over the late frames
    (t ≥ 0.75 t_last) to beat the particle noise; Δp = that − p_o.  R is the radius of
    the equal-area circle / equal-volume sphere of the liquid particles.

    Because P_v is 10–20× Δp, this is also the check of the virial term:
    ``p_virial_implied`` is the P_v that would make Δp exact, to compare with the
    ``p_virial`` of Eqs. 22–23 that the engine uses.  For a slab
    (``geometry.shape: slab``) Δp must be 0: the "centre" is the middle half of the
    layer, ``dp_exact`` = 0, ``error`` is None, ``virial_error`` = p_virial_implied/p_virial
    − 1, and the mechanical surface tension of the last frame is summed from the pair
    forces (:func:`slab_surface_tension`).  For a bubble (``geometry.shape: bubble``) the
    liquid's pressure is measured farther than R + 4h from the hole
    (:func:`~isph.measure.laplace.far_pressure`), R the radius of the equal-area /
    equal-volume hole, and Δp = −σ/R (2D), −2σ/R (3D).

    Keys
    ----
    dp, dp_err : measured jump and its standard error (frame-to-frame) [Pa]
    dp_exact : σ/R (2D) or 2σ/R (3D), negative for a bubble, 0 for a slab [Pa];
        error : dp/dp_exact − 1
    p_centre_raw : mean centre p_ISPH − p_o [Pa];  p_virial : P_v of Eqs. 22–23 [Pa]
    p_virial_implied : dp_exact − p_centre_raw [Pa];  virial_error : its ratio to
        p_virial − 1
    sigma_implied : σ that the measured dp implies, σ·dp/dp_exact [N/m] (None for a slab)
    sigma_pair, sigma_pressure, sigma_mechanical : slab only, last frame [N/m]
    R [m] (None for a slab), t, dp_series : per-frame Δp over all frames [s], [Pa]
    """
    cfg, der, frames = _load(path)
    p_o = float(cfg["numerics.p_ambient"])
    slab = cfg["geometry.shape"] == "slab"
    bubble = cfg["geometry.shape"] == "bubble"
    n = int(np.count_nonzero(_fluid(frames[0])))
    if slab:
        R, dp_exact = None, 0.0
    elif bubble:
        period = float(_periodic_box(cfg)[0])
        from ..scenes.static_drop import bubble_radius
        R = bubble_radius(n, der.dx, der.dim, period)
        dp_exact = -float(_lp.laplace_jump(der.sigma, R, der.dim))
    else:
        R = float(_osc.equivalent_radius(n, der.dx, der.dim))
        dp_exact = float(_lp.laplace_jump(der.sigma, R, der.dim))

    def centre(fr, field):
        f = _fluid(fr)
        p = getattr(fr, field)[f]
        if slab:
            z = fr.x[f, -1]
            sel = np.abs(z - z.mean()) < 0.25 * cfg["geometry.side"]
            return float(p[sel].mean()) - p_o
        if bubble:
            return _lp.far_pressure(fr.x[f], p, period, R, 4.0 * der.h).mean - p_o
        return _lp.centre_pressure(fr.x[f], p, radius_fraction, radius=R).mean - p_o
    series = [centre(fr, "p") for fr in frames]
    late = _late(frames)
    dps = np.array([centre(fr, "p") for fr in late])
    raws = np.array([centre(fr, "p_raw") for fr in late])
    dp = float(dps.mean())
    dp_err = float(dps.std(ddof=1) / np.sqrt(dps.size)) if dps.size > 1 else None
    implied = dp_exact - float(raws.mean())
    out = {"dp": dp, "dp_err": dp_err, "dp_exact": dp_exact,
           "error": None if slab else dp / dp_exact - 1.0,
           "p_centre_raw": float(raws.mean()), "p_virial": der.p_virial,
           "p_virial_implied": implied,
           "virial_error": implied / der.p_virial - 1.0 if der.p_virial else None,
           "sigma_implied": None if slab else dp / dp_exact * der.sigma, "R": R,
           "t": _nums([fr.t for fr in frames]), "dp_series": _nums(series)}
    if slab:
        fr = frames[-1]
        f = _fluid(fr)
        st = slab_surface_tension(fr.x[f], fr.p_raw[f] - p_o, float(_periodic_box(cfg)[0]), der,
                                  cfg["numerics.pressure_gradient"])
        out.update({"sigma_pair": st["pair"], "sigma_pressure": st["pressure"],
                    "sigma_mechanical": st["pair"] + st["pressure"]})
    out.update(measure_status(path))
    return out
