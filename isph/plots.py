"""Figures of the studies, mirroring Nair & Pöschel (2018) Figs. 2–5, 7, 8 and Table 1,
plus the speed-vs-accuracy charts, the stability map and the free-surface comparison.

Every function takes the study's tidy table (``pandas.DataFrame``, one row per run, see
:func:`isph.aggregate.tidy_table`), the per-run measurement records (``{run: dict}``)
and, where particles are drawn, the run files (``{run: path}``), and returns a
matplotlib Figure; :func:`save` writes it as PNG and PDF.  Units are those of the runs
(the paper's §3.1–3.2 use arbitrary consistent units).
"""
from __future__ import annotations

import math

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .aggregate import cheapest_meeting, pareto_front  # noqa: E402

CLASS_COLOURS = {"stable": "#2a9d4b", "over-damped": "#e09f1f", "unstable": "#c0392b",
                 "failed": "#222222"}


def _style():
    plt.rcParams.update({"figure.dpi": 110, "font.size": 9, "axes.titlesize": 9,
                         "axes.labelsize": 9, "legend.fontsize": 7.5, "lines.linewidth": 1.2,
                         "axes.grid": True, "grid.alpha": 0.3})


_style()


def save(fig, png, pdf):
    """PNG (150 dpi) and PDF, without timestamps (same bytes for the same figure)."""
    fig.savefig(png, dpi=150, metadata={"Software": None})
    fig.savefig(pdf, metadata={"CreationDate": None, "Creator": None, "Producer": None})
    plt.close(fig)


def _empty(ax, msg):
    ax.text(0.5, 0.5, msg, ha="center", va="center", transform=ax.transAxes, fontsize=8,
            color="0.4", wrap=True)
    ax.set_xticks([])
    ax.set_yticks([])


def _marker(n):
    """Scatter marker size [pt²] so that n particles fill a panel about evenly."""
    return float(np.clip(2500.0 / max(n, 1), 0.3, 10.0))


def _floats(v):
    return np.asarray([np.nan if x is None else x for x in v], dtype=float)


def _series(rec, name):
    """A run's time series from its metric records: ``axes`` (oscillation: t, a, b, R),
    ``fluctuation`` (t, E_fluct), ``contact_angle`` (t, angle); None if absent."""
    rec = rec or {}
    if name == "axes":
        m = rec.get("oscillation") or {}
        if "t" not in m:
            return None
        return {"t": _floats(m["t"]), "a": _floats(m["axis_x"]), "b": _floats(m["axis_y"]),
                "R": m.get("R") or math.nan}
    if name == "fluctuation":
        m = rec.get("fluctuation") or {}
        return {"t": _floats(m["t"]), "E_fluct": _floats(m["fluctuation"])} if "t" in m else None
    if name == "contact_angle":
        m = rec.get("contact_angle") or {}
        return {"t": _floats(m["t"]), "angle": _floats(m["angles_paper"])} if "t" in m else None
    raise KeyError(name)


def spectrum(t, y, pad=8):
    """Amplitude spectrum of a (uniformly sampled) signal minus its mean: (f, |Y|/max)."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(t) & np.isfinite(y)
    t, y = t[ok], y[ok]
    if len(t) < 4:
        return np.array([]), np.array([])
    tu = np.linspace(t[0], t[-1], len(t))
    yu = np.interp(tu, t, y)
    yu = (yu - yu.mean()) * np.hanning(len(yu))
    n = pad * len(yu)
    Y = np.abs(np.fft.rfft(yu, n))
    f = np.fft.rfftfreq(n, tu[1] - tu[0])
    return f, Y / Y.max() if Y.max() > 0 else Y


def _fmt(v):
    return f"{v:g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)


def _col(df, name):
    return df[name] if name in df.columns else None


def _fill(d, defaults):
    """``d`` with each column of ``defaults`` present, its missing cells (or the whole
    column, where a table lacks it: the axis was not varied) set to the default."""
    for name, value in defaults.items():
        d[name] = d[name].fillna(value) if name in d else value
    return d


def _period_ref(rec):
    v = (rec or {}).get("oscillation", {}).get("period_exact")
    return float(v) if v is not None else math.nan


def _inset_spectrum(ax, curves, f_ref):
    ins = ax.inset_axes([0.62, 0.55, 0.36, 0.4])
    for f, A, kw in curves:
        if len(f):
            ins.plot(f, A, **kw)
    if np.isfinite(f_ref):
        ins.axvline(f_ref, color="k", ls="--", lw=0.8)
        ins.set_xlim(0, 4 * f_ref)
    ins.set_xlabel("f", fontsize=6, labelpad=1)
    ins.tick_params(labelsize=6)
    ins.grid(False)
    return ins


# ------------------------------------------------------------------------ Fig. 2
def fig2_radii(df2, rec2, df3=None, rec3=None):
    """Fig. 2: semi-axes a (x) and b (y) of a 2D and a 3D drop divided by the reference
    radius R, with the spectrum of a(t) as an inset and Rayleigh's frequency dashed
    (Eqs. 26–27).  2D: the run of ``df2`` at the largest h/Δx and finest resolution
    (drop_resolution); 3D: the same choice in ``df3`` (drop_3d)."""
    panels = []
    for df, rec in ((df2, rec2), (df3, rec3)):
        if df is None or df.empty:
            continue
        keys = [k for k in ("numerics.h_ratio", "resolution") if k in df]
        row = df.sort_values(keys).iloc[-1] if keys else df.iloc[0]
        panels.append((row, rec.get(row["run"], {})))
    fig, axes = plt.subplots(1, max(1, len(panels)), figsize=(3.8 * max(1, len(panels)), 3.1),
                             squeeze=False)
    for k, (ax, (row, rec)) in enumerate(zip(axes[0], panels)):
        dim = int(row.get("dim", 2)) if np.isfinite(row.get("dim", 2)) else 2
        s = _series(rec, "axes")
        if s is None:
            _empty(ax, f"{row['run']}: no axes series ({row['status']})")
            continue
        t, R = s["t"], s["R"]
        ax.plot(t, s["a"] / R, label="a (x)")
        ax.plot(t, s["b"] / R, label="b (y)")
        ax.axhline(1.0, color="0.5", lw=0.8, ls=":")
        T = _period_ref(rec)
        err = row.get("error")
        head = (f"({'ab'[k]}) {dim}D, h/Δx = {_fmt(row['numerics.h_ratio'])}, "
                f"A/Δx = {_fmt(row.get('resolution', math.nan))}")
        ax.set_title(head + (f"\nperiod error {100 * err:+.1f} % (Eq. {26 if dim == 2 else 27})"
                             if err is not None and np.isfinite(err)
                             else "\nperiod not measurable"))
        ax.set_xlabel("t")
        ax.set_ylabel("semi-axis / R")
        ax.legend(loc="lower left")
        f, A = spectrum(t, s["a"])
        _inset_spectrum(ax, [(f, A, {"color": "C0"})], 1.0 / T if T > 0 else math.nan)
    if not panels:
        _empty(axes[0, 0], "no runs")
    fig.tight_layout()
    return fig


def fig_period_convergence(df, records=None, target=None):
    """Period error of the oscillating drop against the resolution A/Δx (log axis), one
    line per h/Δx, pressure force and σ model (dashed, open: ``fluid.sigma_model:
    slab``), with the measurement's uncertainty (the ``oscillation.period_err`` of the
    zero-crossing / FFT estimate) as error bars: (a) against Rayleigh's linear period
    (Eq. 26 / 27) with the issue's ± ``target`` band, (b) against the nonlinear period of
    the same ellipse (``isph.drop_reference``), where a converged run should sit.
    ``target`` defaults to the capillarity issue's 2 % (2D) / 3 % (3D).  Where the table
    has them, the undamped periods of the viscous + dry-friction oscillator fitted to each
    record (``oscillation.period_friction_fit_error`` ± ``period_friction_fit_err``;
    :func:`isph.measure.oscillation.friction_fit`) are drawn as crosses beside each
    point, also for a run whose zero crossings give no period.  Runs without any period
    (over-damped, unstable) are left out and named in the title."""
    d = _fill(df.copy(), {"numerics.pressure_gradient": "symmetric",
                          "fluid.sigma_model": "kirkwood_buff"})
    dim = int(d["dim"].iloc[0]) if "dim" in d and len(d) else 2
    eq = 26 if dim == 2 else 27
    target = (0.02 if dim == 2 else 0.03) if target is None else float(target)
    fig, axes = plt.subplots(1, 2, figsize=(7.6, 3.1))

    def col(name, den=None):
        """Column ``name`` (over column ``den``) as floats, NaN where the table lacks it."""
        if name not in d or (den is not None and den not in d):
            return np.full(len(d), np.nan)
        return _floats(d[name]) / (_floats(d[den]) if den else 1.0)
    err_lin = col("oscillation.period_error") if "oscillation.period_error" in d \
        else _floats(d["error"])
    d = d.assign(_lin=err_lin, _nl=col("oscillation.period_error_nonlinear"),
                 _unc=np.nan_to_num(col("oscillation.period_err", "oscillation.period_exact")),
                 _fit=col("oscillation.period_friction_fit_error"),
                 _fit_nl=col("oscillation.period_friction_fit_error_nonlinear"),
                 _fit_unc=np.nan_to_num(col("oscillation.period_friction_fit_err",
                                            "oscillation.period_exact")))
    any_period = np.isfinite(d["_lin"]) | np.isfinite(d["_fit"])
    missing = ([f"{r['run']}" + (f" ({r['class']})" if isinstance(r.get("class"), str) else "")
                for _, r in d[~any_period].iterrows()] if "run" in d else [])
    fit_only = ([f"A/Δx {_fmt(r['resolution'])}" for _, r in
                 d[np.isfinite(d["_fit"]) & ~np.isfinite(d["_lin"])].iterrows()]
                if "resolution" in d else [])
    fit_label = "friction-oscillator fit, undamped (×)"
    k = 0
    for form, marker in (("renormalised", "s"), ("symmetric", "o")):
        for model, ls in (("kirkwood_buff", "-"), ("slab", "--")):
            for hr in sorted(d["numerics.h_ratio"].unique()):
                g = d[(d["numerics.pressure_gradient"] == form) & (d["numerics.h_ratio"] == hr)
                      & (d["fluid.sigma_model"] == model) & any_period].sort_values("resolution")
                if g.empty:
                    continue
                s = g[np.isfinite(g["_lin"])]
                f = g[np.isfinite(g["_fit"])]
                lab = f"{form}, h/Δx = {_fmt(hr)}" + (", s_ll from σ/χ" if model == "slab" else "")
                for ax, c, cf in zip(axes, ("_lin", "_nl"), ("_fit", "_fit_nl")):
                    if not s.empty:
                        ax.errorbar(s["resolution"], 100 * s[c], yerr=100 * s["_unc"],
                                    marker=marker, ls=ls, mfc="none" if model == "slab" else None,
                                    color=f"C{k}", capsize=2, label=lab)
                    if not f.empty:  # beside the point (×1.04 in A/Δx), so both bars show
                        ax.errorbar(1.04 * f["resolution"], 100 * f[cf], yerr=100 * f["_fit_unc"],
                                    marker="x", ls="none", color=f"C{k}", capsize=2, lw=0.8,
                                    label=lab if s.empty else "_nolegend_")
                        if fit_label and ax is axes[0]:
                            ax.plot([], [], "x", color="0.3", label=fit_label)
                            fit_label = None
                k += 1
    # the paper's symmetric force reads tens of per cent off (README "Status"): keep the
    # axes on the renormalised runs where there are any and name the points off scale
    ren = d[(d["numerics.pressure_gradient"] == "renormalised") & any_period]
    off = []
    if not ren.empty:
        vals = 100 * np.concatenate([ren["_lin"] + ren["_unc"], ren["_lin"] - ren["_unc"],
                                     ren["_nl"].dropna(), ren["_fit"] + ren["_fit_unc"],
                                     ren["_fit"] - ren["_fit_unc"], ren["_fit_nl"],
                                     [target, -target]])
        lo, hi = np.nanmin(vals), np.nanmax(vals)
        pad = 0.15 * (hi - lo)
        for ax in axes:
            ax.set_ylim(lo - pad, hi + pad)
        rest = d[(d["numerics.pressure_gradient"] != "renormalised") & np.isfinite(d["_lin"])]
        off = [f"{r['numerics.pressure_gradient']} A/Δx {_fmt(r['resolution'])} h/Δx "
               f"{_fmt(r['numerics.h_ratio'])}: {100 * r['_lin']:+.0f} %"
               for _, r in rest.iterrows() if not lo - pad <= 100 * r["_lin"] <= hi + pad]
    if off:
        axes[0].text(0.02, 0.02, "off scale: " + "; ".join(off), transform=axes[0].transAxes,
                     fontsize=6, color="0.3", va="bottom")
    for ax, ref in zip(axes, (f"Eq. {eq} (linear)", "the nonlinear period")):
        ax.axhline(0.0, color="k", ls="--", lw=0.8)
        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        res = sorted(d["resolution"].unique()) if "resolution" in d else []
        if res:
            ax.set_xticks(res)
        ax.set_xlabel("A/Δx")
        ax.set_ylabel(f"period error vs {ref} [%]")
    axes[0].axhspan(-100 * target, 100 * target, color="0.85", zorder=0,
                    label=f"target ±{100 * target:g} %")
    axes[0].set_title(f"(a) {dim}D drop against Eq. {eq}")
    axes[1].set_title("(b) against the nonlinear period"
                      + (f"\nno period: {', '.join(missing)}" if missing else "")
                      + (f"\nfit only (no zero-crossing period): {', '.join(fit_only)}"
                         if fit_only else ""), fontsize=9 if fit_only or missing else None)
    axes[0].legend(fontsize=6.5, loc="best")
    fig.tight_layout()
    return fig


def fig_drop_decay(df, records):
    """The drop's mode-2 signal a_x − mean(a_y, a_z) over R against t/T (Eq. 26 / 27), one
    panel per resolution (rows) and h/Δx (columns), renormalised pressure force with the
    Kirkwood–Buff s_ll only (every run, its force named, where there is none): the
    record (grey), the damped sine fitted to it (dashed,
    :func:`isph.measure.oscillation.damped_sine_fit`, recomputed from the record), the
    viscous + dry-friction oscillator fitted to it (dash-dot, :func:`isph.measure.
    oscillation.friction_fit`: its undamped period T₀, γ, band x_c and arrest) and the
    envelope that Lamb's viscous rate would leave from the fit's start amplitude (dotted).
    Titles: the fit's period against Eq. 26 / 27 and its decay rate over Lamb's — where
    the numerical damping of the pair-force fluid shows as Δx falls."""
    from .measure.oscillation import damped_sine_fit, friction_fit
    d = _fill(df.copy(), {"numerics.pressure_gradient": "symmetric",
                          "fluid.sigma_model": "kirkwood_buff"})
    ren = d[(d["numerics.pressure_gradient"] == "renormalised")
            & (d["fluid.sigma_model"] == "kirkwood_buff")]
    named = ren.empty  # no such runs (a quick suite): draw every run, its force named
    d = d if named else ren
    if d.empty:
        fig, ax = plt.subplots(figsize=(4, 2))
        _empty(ax, "no runs")
        return fig
    hrs = sorted(d["numerics.h_ratio"].unique())
    res = sorted(d["resolution"].unique())
    fig, axes = plt.subplots(len(res), len(hrs), figsize=(5.2 * len(hrs), 1.6 * len(res) + 0.8),
                             sharex=True, squeeze=False)
    dim = int(d["dim"].iloc[0]) if "dim" in d else 2
    for j, hr in enumerate(hrs):
        for i, r in enumerate(res):
            ax = axes[i, j]
            row = d[(d["numerics.h_ratio"] == hr) & (d["resolution"] == r)]
            m = (records.get(row["run"].iloc[0], {}) if len(row) else {}).get("oscillation") or {}
            if "signal" not in m or not m.get("period_exact"):
                _empty(ax, f"A/Δx {_fmt(r)}, h/Δx {_fmt(hr)}: no record")
                continue
            t, s, R, T = _floats(m["t"]), _floats(m["signal"]), m["R"], m["period_exact"]
            ax.plot(t / T, s / R, color="0.7", lw=2.2)
            head = f"A/Δx {_fmt(r)}, h/Δx {_fmt(hr)}" + (
                f" ({row['numerics.pressure_gradient'].iloc[0]}): " if named else ": ")
            f = damped_sine_fit(t, s, reference=0.0, strict=False) if t.size >= 8 else None
            g_l = m.get("decay_rate_exact") or 0.0
            if f is not None and f.ok:
                tau = t - t[0]
                ax.plot(t / T, f.curve(t) / R, "C0--", lw=1.0)
                env = f.amplitude * np.exp(-g_l * tau) / R
                ax.plot(t / T, env, ":", color="C3", lw=0.9)
                ax.plot(t / T, -env, ":", color="C3", lw=0.9)
                ratio = f" ({f.rate / g_l:.0f}× Lamb)" if g_l > 0 else ""
                head += (f"damped sine T {100 * (f.period / T - 1):+.1f} ± "
                         f"{100 * f.period_err / T:.1f} %, γ {f.rate:.2g}{ratio}")
                c = friction_fit(t, s, reference=0.0, strict=False)
                if c.ok:
                    ax.plot(t / T, c.curve(t) / R, "-.", color="C1", lw=1.0)
                    stop = (f", stops at {c.arrest_time / T:.1f} T"
                            if np.isfinite(c.arrest_time) else "")
                    head += (f"\nfriction fit T₀ {100 * (c.period_undamped / T - 1):+.1f} ± "
                             f"{100 * c.period_undamped_err / T:.1f} %, γ {c.rate:.2g}, "
                             f"x_c/R {c.friction / R:.3f}{stop}")
            else:
                head += "no damped-sine fit" + (f" ({f.message[:40]})" if f is not None else "")
            ax.set_title(head, fontsize=7)
            ax.axhline(0.0, color="k", lw=0.5)
            ax.set_ylabel("signal / R", fontsize=7)
            ax.tick_params(labelsize=7)
    for ax in axes[-1]:
        ax.set_xlabel(f"t / T (Eq. {26 if dim == 2 else 27})")
    fig.suptitle(f"{dim}D drop, mode-2 signal a_x − a_⊥: run (grey), damped sine (blue --),\n"
                 "viscous + dry friction (orange -.), Lamb's viscous envelope (red :)",
                 fontsize=8)
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------------ Fig. 3
def fig3_sigma(df, records):
    """Fig. 3: σ measured from the period against the pairwise-force strength s, with the
    Kirkwood–Buff relation σ = λ s (2h/Δx)⁴ (2D, Eq. 20) / λ s (2h/Δx)⁵/Δx (3D, Eq. 21)."""
    from .capillary import sigma_from_strength, strength_from_sigma
    d = df.copy()
    if "dim" not in d:
        d["dim"] = 2
    d["s"] = [strength_from_sigma(r["fluid.sigma"], int(r["dim"]), r["numerics.dx"],
                                  r["numerics.h_ratio"] * r["numerics.dx"])
              for _, r in d.iterrows()]
    dims = sorted(d["dim"].unique())
    fig, axes = plt.subplots(1, len(dims), figsize=(3.6 * len(dims), 3.2), squeeze=False)
    for ax, dim in zip(axes[0], dims):
        sub = d[d["dim"] == dim]
        r0 = sub.iloc[0]
        s_line = np.logspace(np.log10(sub["s"].min()) - 0.3, np.log10(sub["s"].max()) + 0.3, 50)
        ax.loglog(s_line, [sigma_from_strength(s, int(dim), r0["numerics.dx"],
                                               r0["numerics.h_ratio"] * r0["numerics.dx"])
                           for s in s_line], "k-", label=f"Eq. {20 if dim == 2 else 21}")
        rhos = sorted(sub["fluid.rho"].unique()) if "fluid.rho" in sub else [None]
        for k, rho in enumerate(rhos):
            g = sub if rho is None else sub[sub["fluid.rho"] == rho]
            ok = g["measured"].notna() & (g["measured"] > 0)
            ax.loglog(g["s"][ok], g["measured"][ok], "os^dv"[k % 5], mfc="none",
                      label=f"ρ = {_fmt(rho)}" if rho is not None else "measured")
            bad = g[~ok]
            if len(bad):
                ax.loglog(bad["s"], bad["fluid.sigma"], "x", color="C3",
                          label="no period" if k == 0 else None)
        ax.set_xlabel("pairwise-force strength s")
        ax.set_ylabel("σ measured from the period")
        ax.set_title(f"({'ab'[dims.index(dim)]}) {int(dim)}D, h/Δx = "
                     f"{_fmt(r0['numerics.h_ratio'])}")
        ax.legend()
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------------ Fig. 4
def fig4_resolution(df, records):
    """Fig. 4: major-axis length A(t) = 2a(t) and its spectrum, (a, b) for the spatial
    resolutions A/Δx at the largest h/Δx and (c, d) for the smoothing resolutions h/Δx
    at the coarsest A/Δx; Rayleigh's frequency (Eq. 26) dashed."""
    hr_max = df["numerics.h_ratio"].max()
    res_min = df["resolution"].min()
    fig, axes = plt.subplots(2, 2, figsize=(7.2, 5.6))
    panels = [(df[df["numerics.h_ratio"] == hr_max].sort_values("resolution"), "resolution",
               "A/Δx", f"h/Δx = {_fmt(hr_max)}", axes[0]),
              (df[df["resolution"] == res_min].sort_values("numerics.h_ratio"),
               "numerics.h_ratio", "h/Δx", f"A/Δx = {_fmt(res_min)}", axes[1])]
    letters = iter("abcd")
    for sub, key, label, fixed, (ax_t, ax_f) in panels:
        f_ref = math.nan
        for k, (_, row) in enumerate(sub.iterrows()):
            rec = records.get(row["run"], {})
            s = _series(rec, "axes")
            if s is None:
                continue
            T = _period_ref(rec)
            f_ref = 1.0 / T if T > 0 else f_ref
            col = plt.cm.viridis(0.85 * k / max(1, len(sub) - 1))
            lab = f"{label} = {_fmt(row[key])}"
            if row.get("class") not in (None, "stable"):
                lab += f" ({row['class']})"
            ax_t.plot(s["t"], 2 * np.asarray(s["a"]), color=col, label=lab)
            f, A = spectrum(s["t"], s["a"])
            ax_f.plot(f, A, color=col, label=f"{label} = {_fmt(row[key])}")
        ax_t.set_xlabel("t")
        ax_t.set_ylabel("major axis length")
        ax_t.set_title(f"({next(letters)}) {fixed}")
        ax_t.legend(loc="best")
        if np.isfinite(f_ref):
            ax_f.axvline(f_ref, color="k", ls="--", lw=0.9, label="Eq. 26")
            ax_f.set_xlim(0, 4 * f_ref)
        ax_f.set_xlabel("frequency")
        ax_f.set_ylabel("amplitude (normalised)")
        ax_f.set_title(f"({next(letters)}) spectrum, {fixed}")
        ax_f.legend(loc="upper right")
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------------ Fig. 5
def fig5_fluctuation(df, records):
    """Fig. 5: (a) normalised fluctuation kinetic energy Ê′(t) (Eq. 28) for the smallest
    and largest h/Δx at the coarsest A/Δx; (b) spectra of log₁₀ Ê′ (the log keeps the
    spikes where the mean flow reverses from dominating), the drop's frequency (Eq. 26)
    dashed green (the paper draws (b) as an inset)."""
    res_min = df["resolution"].min()
    sub = df[df["resolution"] == res_min]
    pick = [sub["numerics.h_ratio"].min(), sub["numerics.h_ratio"].max()]
    fig, (ax, axf) = plt.subplots(1, 2, figsize=(7.6, 3.0), gridspec_kw={"width_ratios": [3, 2]})
    f_ref = math.nan
    for k, hr in enumerate(dict.fromkeys(pick)):
        row = sub[sub["numerics.h_ratio"] == hr].iloc[0]
        rec = records.get(row["run"], {})
        s = _series(rec, "fluctuation")
        if s is None:
            continue
        t, e = s["t"], s["E_fluct"]
        ax.semilogy(t, e, color=f"C{k}", label=f"h/Δx = {_fmt(hr)}")
        ok = np.isfinite(e) & (e > 0)
        f, A = spectrum(t[ok], np.log10(e[ok]))
        axf.semilogy(f, A, color=f"C{k}", lw=0.9, label=f"h/Δx = {_fmt(hr)}")
        T = _period_ref(rec)
        f_ref = 1.0 / T if T > 0 else f_ref
    ax.set_xlabel("t")
    ax.set_ylabel("Ê′ (Eq. 28)")
    ax.set_title(f"(a) fluctuation kinetic energy, A/Δx = {_fmt(res_min)}")
    ax.legend(loc="best")
    if np.isfinite(f_ref):
        axf.axvline(f_ref, color="g", ls="--", lw=0.9, label="drop frequency")
    axf.set_xlabel("frequency")
    axf.set_ylabel("amplitude (normalised)")
    axf.set_title("(b) spectrum of log₁₀ Ê′")
    axf.set_ylim(1e-3, 1.5)
    axf.legend(loc="upper right")
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------- Figs. 7, 8
def _final_frame(path):
    from .io import read_frames
    last = None
    for fr in read_frames(path):
        last = fr
    return last


_VARIANT_AXES = ("numerics.pressure_gradient", "numerics.wall_pressure")


def _variant(row):
    """Short label of a run's pressure-force / wall-pressure axes ('' if the study has none)."""
    parts = []
    pg, wp = row.get("numerics.pressure_gradient"), row.get("numerics.wall_pressure")
    if isinstance(pg, str):
        parts.append("renorm." if pg == "renormalised" else "symm.")
    if isinstance(wp, str):
        parts.append(f"{wp} wall")
    return ", ".join(parts)


def fig7_profiles(df, records, h5):
    """Fig. 7: sessile-drop profiles at the end of each run (3D: the slice |y| < Δx), on
    one scale per dimension, titled with the measured angle (paper's method) and, in
    brackets, the angle expected from Eq. 24; runs that did not end ``ok`` say so.  With
    ``numerics.pressure_gradient`` / ``numerics.wall_pressure`` axes, one row of panels
    per variant."""
    from .kinds import FLUID
    keys = [k for k in _VARIANT_AXES if k in df] + (["dim"] if "dim" in df else [])
    rows = df.sort_values(keys + ["wall.contact_angle_deg"])
    n = len(rows)
    ncol = min(n, 5)
    nrow = int(math.ceil(n / ncol))
    drawn = []
    for _, row in rows.iterrows():
        fr = _final_frame(h5[row["run"]])
        if fr is None:
            drawn.append((row, None, None, None))
            continue
        x = fr.x
        dim = x.shape[1]
        keep = np.ones(len(x), bool) if dim == 2 else np.abs(x[:, 1]) < row["numerics.dx"]
        drawn.append((row, x, (fr.kind == FLUID) & keep, (fr.kind != FLUID) & keep))
    # one scale per dimension, from the drops that stayed on the wall
    lim = {}
    for row, x, f, _ in drawn:
        if x is None or row["status"] != "ok" or not f.any():
            continue
        d = x.shape[1]
        w, top = np.abs(x[f, 0]).max(), x[f, -1].max()
        W, T = lim.get(d, (0.0, 0.0))
        lim[d] = (max(W, w), max(T, top))
    fig, axes = plt.subplots(nrow, ncol, figsize=(2.3 * ncol, 1.9 * nrow + 0.4), squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for ax, (row, x, f, w) in zip(axes.flat, drawn):
        if x is None:
            _empty(ax, f"{row['run']}: no frame")
            continue
        dim = x.shape[1]
        dx = row["numerics.dx"]
        W, T = lim.get(dim, (np.abs(x[f, 0]).max() if f.any() else 1.0,
                             x[f, -1].max() if f.any() else 1.0))
        W, T = 1.1 * W + 2 * dx, 1.1 * T + 2 * dx
        ms = _marker(f.sum()) * 0.6
        w = w & (x[:, -1] > -4 * dx)
        ax.scatter(x[w, 0], x[w, -1], s=ms, c="0.6", lw=0)
        ax.scatter(x[f, 0], x[f, -1], s=ms, c="C0", lw=0)
        ax.set_xlim(-W, W)
        ax.set_ylim(-4 * dx, T)
        ax.set_aspect("equal")
        meas = row.get("measured")
        exp = row["wall.contact_angle_deg"]
        label = f"{meas:.0f}°" if meas is not None and np.isfinite(meas) else "–"
        note = "" if row["status"] == "ok" else f", {row['status']}"
        if row["status"] == "ok" and f.any() and x[f, -1].min() > 1.5 * dx:
            note = ", off the wall"
        var = _variant(row)
        ax.set_title(f"{dim}D{' ' + var if var else ''}: {label} ({exp:g}°){note}",
                     fontsize=7 if var else 8)
        ax.tick_params(labelsize=6)
        ax.grid(False)
    fig.suptitle("Sessile drops: measured contact angle (expected, Eq. 24)", fontsize=9)
    fig.tight_layout()
    return fig


def fig8_angle_time(df, records, angles=(30, 60)):
    """Fig. 8: contact angle against time for a wetting and a less wetting drop (3D runs
    if the suite has them, else 2D), expected angles (Eq. 24) dashed."""
    d = df
    if "dim" in d and (d["dim"] == 3).any():
        d = d[d["dim"] == 3]
    fig, ax = plt.subplots(figsize=(5.2, 3.6))
    dim = int(d["dim"].iloc[0]) if "dim" in d else 2
    shown = 0
    for k, th in enumerate(angles):
        sel = d[d["wall.contact_angle_deg"] == th]
        if sel.empty:
            continue
        ax.axhline(th, color=f"C{k}", ls="--", lw=0.8)
        for v, (_, row) in enumerate(sel.iterrows()):
            s = _series(records.get(row["run"], {}), "contact_angle")
            if s is None:
                continue
            var = _variant(row)
            ax.plot(s["t"], s["angle"], color=f"C{k}", ls=("-", ":", "-.", (0, (5, 1)))[v % 4],
                    lw=1.0, label=f"θ = {th}° (Eq. 24){', ' + var if var else ''}")
            shown += 1
    if not shown:
        _empty(ax, "no contact-angle series")
    ax.set_xlabel("t")
    ax.set_ylabel("contact angle [deg]")
    ax.set_ylim(0, 180)
    ax.set_title(f"Contact angle of a {dim}D sessile drop over time")
    ax.legend(loc="upper right", fontsize=6)
    fig.tight_layout()
    return fig


# ----------------------------------------------------------------------- Table 1
PAPER_TABLE1 = {0.50: (5.01, 5.12), 0.75: (2.78, 2.95), 1.00: (1.56, 1.31)}  # mm


def table1(df):
    """Table 1 rows: width, analytic (Jurin: meniscus bottom, mean column), SPH here
    (bottom, mean surface height, area height and the slot's particles per Δx²), the
    column's start height and whether it started above or below Jurin's mean height
    (a column that stops where it arrives — contact-angle hysteresis — reads differently
    from the two sides), the meniscus fit's angle and tension ratio, and the paper's
    analytic and SPH values; heights in mm."""
    import pandas as pd
    rows = []
    for _, r in df.sort_values("geometry.width").iterrows():
        w_mm = 1e3 * r["geometry.width"]
        model = r.get("wall.wetting_model")
        model = model if isinstance(model, str) else "eq24"
        paper = PAPER_TABLE1.get(round(w_mm, 2), (math.nan, math.nan))

        def mm(key):
            v = r.get(key)
            return 1e3 * float(v) if v is not None and np.isfinite(v) else math.nan
        start = mm("initial.column_height")
        start = 0.0 if math.isnan(start) else start  # the scene's default: a flat start
        rows.append({"width_mm": w_mm, "wetting_model": model,
                     "start_mm": start,
                     "start": "above" if start > mm("rise.jurin_mean") else "below",
                     "jurin_bottom_mm": mm("rise.jurin_bottom"),
                     "jurin_mean_mm": mm("rise.jurin_mean"),
                     "sph_bottom_mm": mm("rise.height_bottom"),
                     "sph_mean_mm": mm("rise.height_mean"),
                     "error_mean": r.get("rise.error", math.nan),
                     "error_bottom": r.get("rise.error_bottom", math.nan),
                     "sph_area_mm": mm("rise.height_area"),
                     "slot_fill": r.get("rise.slot_fill", math.nan),
                     "meniscus_theta_deg": r.get("rise.meniscus_theta_deg", math.nan),
                     "sigma_meniscus_ratio": r.get("rise.sigma_meniscus_ratio", math.nan),
                     "paper_analytic_mm": paper[0], "paper_sph_mm": paper[1],
                     "status": r["status"], "wall_s": r.get("wall_s", math.nan)})
    return pd.DataFrame(rows)


def fig_table1(t1):
    """Rise height against slot width: Jurin's law, this run's SPH heights and the
    paper's Table 1 values."""
    fig, ax = plt.subplots(figsize=(7.2, 3.4))
    w = t1["width_mm"].to_numpy()
    if len(w) and np.isfinite(t1["jurin_bottom_mm"]).any():
        k = np.nanmean(t1["jurin_bottom_mm"] * t1["width_mm"])
        ww = np.linspace(0.8 * w.min(), 1.1 * w.max(), 50)
        ax.plot(ww, k / ww, "k-", lw=0.9, label="Jurin (meniscus bottom)")
    first = t1.drop_duplicates("width_mm")
    ax.plot(first["width_mm"], first["jurin_mean_mm"], "k:", marker=".",
            label="Jurin + meniscus (mean)")
    models = t1["wetting_model"] if "wetting_model" in t1 else ["eq24"] * len(t1)
    side = t1["start"] if "start" in t1 else ["below"] * len(t1)
    for k, m in enumerate(dict.fromkeys(models)):
        for s in ("below", "above"):
            sel = t1[(np.asarray(models) == m) & (np.asarray(side) == s)]
            if not len(sel):
                continue
            tag = {"eq24": "Eq. 24 wall (paper)",
                   "calibrated": "calibrated wall, renormalised"}.get(m, m)
            tag += ", from above" if s == "above" else ""
            ax.plot(sel["width_mm"], sel["sph_bottom_mm"], "o" if s == "below" else "D",
                    color=f"C{2 * k}" if s == "below" else f"C{5 + k}", label=f"isph, {tag}: bottom")
            ax.plot(sel["width_mm"], sel["sph_mean_mm"], "s" if s == "below" else "d",
                    mfc="none", color=f"C{2 * k}" if s == "below" else f"C{5 + k}",
                    label=f"isph, {tag}: mean")
    ax.plot(first["width_mm"], first["paper_sph_mm"], "^", color="C3", mfc="none",
            label="paper SPH")
    ax.plot(first["width_mm"], first["paper_analytic_mm"], "v", color="0.4", mfc="none",
            label="paper analytic")
    ax.set_xlabel("slot width [mm]")
    ax.set_ylabel("rise height [mm]")
    ax.set_title("Capillary rise, θ = 30° (Table 1)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------ Laplace, engine
def fig_laplace(df, records):
    """Static drop: (a) pressure jump Δp at rest (late-frame mean ± standard error)
    against Young–Laplace σ/R (2σ/R in 3D) for each resolution (one series per dimension,
    ``numerics.pressure_gradient`` and ``fluid.sigma_model``); (b) Δp(t)/Δp_exact, to
    show the drop has settled."""
    fig, (ax, axt) = plt.subplots(1, 2, figsize=(8.6, 3.4))
    d = df.copy()
    if "dim" not in d:
        d["dim"] = 2
    if "fluid.sigma_model" not in d:
        d["fluid.sigma_model"] = "kirkwood_buff"
    if "numerics.pressure_gradient" not in d:
        d["numerics.pressure_gradient"] = "symmetric"
    x = d["resolution"] if "resolution" in d else np.arange(len(d))
    groups = sorted({(int(a), b, c) for a, b, c in zip(d["dim"], d["numerics.pressure_gradient"],
                                                       d["fluid.sigma_model"])})
    for k, (dim, form, model) in enumerate(groups):
        sel = ((d["dim"] == dim) & (d["fluid.sigma_model"] == model)
               & (d["numerics.pressure_gradient"] == form))
        err = d["laplace.dp_err"][sel] / d["reference"][sel] if "laplace.dp_err" in d else None
        lab = (f"{dim}D {form}" + (", s from σ/χ (slab)" if model == "slab" else ""))
        ax.errorbar(x[sel], d["measured"][sel] / d["reference"][sel], yerr=err, fmt="os^v"[k % 4],
                    color=f"C{k}", capsize=3, label=lab)
    ax.axhspan(0.95, 1.05, color="0.9", zorder=0, label="target ±5 %")
    ax.axhline(1.0, color="k", ls="--", lw=0.8, label="Young–Laplace")
    ax.set_xlabel("L/Δx")
    ax.set_ylabel("Δp / Δp_exact")
    ax.set_title("(a) static drop: Laplace pressure jump")
    ax.legend(fontsize=7)
    for k, (_, row) in enumerate(d.iterrows()):
        m = records.get(row["run"], {}).get("laplace") or {}
        if "dp_series" in m and m.get("dp_exact"):
            axt.plot(_floats(m["t"]), _floats(m["dp_series"]) / m["dp_exact"], color=f"C{k}",
                     lw=0.9, label=row["run"])
    axt.axhline(1.0, color="k", ls="--", lw=0.8)
    axt.set_xlabel("t")
    axt.set_ylabel("Δp(t) / Δp_exact")
    axt.set_ylim(-1, 3)
    axt.set_title("(b) pressure jump over time")
    axt.legend(fontsize=5)
    fig.tight_layout()
    return fig


def fig_engine(ell, ell_records, ell_h5, hyd, hyd_h5):
    """Engine checks: (a) elliptical drop at t_end coloured by pressure, exact ellipse
    dashed; (b) semi-axis and centre-pressure errors against resolution; (c) hydrostatic
    pressure against depth."""
    from .kinds import FLUID
    from .scenes.elliptical_drop import exact
    fig, axes = plt.subplots(1, 3, figsize=(10.0, 3.2))
    ax = axes[0]
    if len(ell):
        best = ell.sort_values(["resolution", "numerics.h_ratio"]).iloc[-1]
        fr = _final_frame(ell_h5[best["run"]])
        if fr is not None:
            f = fr.kind == FLUID
            sc = ax.scatter(fr.x[f, 0], fr.x[f, 1], c=fr.p[f], s=_marker(f.sum()),
                            cmap="viridis", lw=0)
            fig.colorbar(sc, ax=ax, label="p", shrink=0.8)
            ex = exact(fr.t)
            th = np.linspace(0, 2 * np.pi, 200)
            ax.plot(ex["a"] * np.cos(th), ex["b"] * np.sin(th), "r--", lw=0.8)
            ax.set_aspect("equal")
            ax.set_title(f"(a) elliptical drop, {best['run']}, t = {fr.t:.4g}")
    ax = axes[1]
    if len(ell):
        for k, hr in enumerate(sorted(ell["numerics.h_ratio"].unique())):
            g = ell[ell["numerics.h_ratio"] == hr].sort_values("resolution")
            ax.loglog(g["resolution"], g["ellipse.b_error"].abs(), "o-", color=f"C{k}",
                      label=f"|b error|, h/Δx = {_fmt(hr)}")
            ax.loglog(g["resolution"], g["ellipse.p_centre_error"].abs(), "s--", color=f"C{k}",
                      mfc="none", label=f"|p₀ error|, h/Δx = {_fmt(hr)}")
        res = sorted(ell["resolution"].unique())
        ax.set_xticks(res, [_fmt(r) for r in res])
        ax.minorticks_off()
        ax.set_xlabel("particles across the diameter")
        ax.set_ylabel("relative error")
        ax.set_title("(b) elliptical drop vs exact (Monaghan 1994)")
        ax.legend(fontsize=6)
    ax = axes[2]
    if hyd is not None and len(hyd):
        row = hyd.sort_values("resolution").iloc[-1]
        fr = _final_frame(hyd_h5[row["run"]])
        if fr is not None:
            f = fr.kind == FLUID
            z = fr.x[f, -1]
            ax.plot(fr.p[f], z, ".", ms=1.5, label="particles")
            zz = np.linspace(0, z.max(), 20)
            H = row.get("geometry.depth", 0.1)
            H = 0.1 if H is None or not np.isfinite(H) else H
            ax.plot(row.get("fluid.rho", 1000.0) * 9.81 * (H - zz), zz, "k--", label="ρg(H − y)")
            ax.set_xlabel("p [Pa]")
            ax.set_ylabel("y [m]")
            ax.set_title(f"(c) hydrostatic tank, max bin error {100 * row['error']:.1f} %")
            ax.legend()
    else:
        _empty(ax, "no hydrostatic run")
    fig.tight_layout()
    return fig


# ------------------------------------------------------------- speed vs accuracy
def fig_speed_accuracy(df, study, target=None):
    """|error| against wall time of every run of a study, coloured by stability class;
    the Pareto front (no run both cheaper and more accurate) joined, the target dashed,
    and the cheapest run meeting it starred."""
    fig, ax = plt.subplots(figsize=(4.8, 3.4))
    d = df[np.isfinite(df["wall_s"])]
    e = d["abs_error"].where(d["abs_error"] > 0)
    if d.empty or e.notna().sum() == 0:
        _empty(ax, f"{study}: no run with a measured error")
        return fig
    for cls, col in CLASS_COLOURS.items():
        sel = (d["class"] == cls) & e.notna()
        if sel.any():
            ax.scatter(d["wall_s"][sel], e[sel], c=col, s=18, label=cls, zorder=3)
    front = pareto_front(d["wall_s"], e.fillna(np.inf).where(d["status"] == "ok", np.inf))
    pf = d[front].sort_values("wall_s")
    if len(pf):
        ax.step(pf["wall_s"], pf["abs_error"], where="post", color="k", lw=0.9,
                label="Pareto front", zorder=2)
    for _, r in d[e.notna()].iterrows():
        ax.annotate(r["run"], (r["wall_s"], r["abs_error"]), fontsize=5, color="0.35",
                    xytext=(2, 2), textcoords="offset points")
    if target is not None:
        ax.axhline(target, color="C3", ls="--", lw=0.8, label=f"target {target:g}")
        best = cheapest_meeting(d, target)
        if best is not None:
            ax.scatter([best["wall_s"]], [best["abs_error"]], marker="*", s=140,
                       facecolor="none", edgecolor="C3", zorder=4, label="cheapest meeting it")
    ax.set_xscale("log")
    ax.set_yscale("log")
    plain = matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}")
    ax.xaxis.set_major_formatter(plain)
    ax.xaxis.set_minor_formatter(plain)
    ax.tick_params(axis="x", which="minor", labelsize=6)
    ax.set_xlabel("wall time per run [s]")
    ax.set_ylabel("|error|")
    ax.set_title(f"Speed vs accuracy: {study}")
    ax.legend(fontsize=6)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------- stability map
def fig_stability(df):
    """Stability map: h/Δx × Δt safety factor (1 = Eq. 10), each run coloured by its
    class and labelled with its period error."""
    fig, ax = plt.subplots(figsize=(5.0, 3.6))
    hrs = sorted(df["numerics.h_ratio"].unique())
    dts = sorted(df["numerics.dt_safety"].unique())
    for _, r in df.iterrows():
        i, j = hrs.index(r["numerics.h_ratio"]), dts.index(r["numerics.dt_safety"])
        ax.add_patch(plt.Rectangle((i - 0.45, j - 0.45), 0.9, 0.9,
                                   color=CLASS_COLOURS.get(r["class"], "0.8")))
        err = r.get("error")
        lab = f"{100 * err:+.0f}%" if err is not None and np.isfinite(err) else "no period"
        if r["class"] != "stable":
            lab = f"{r['class']}\n{lab}"
        ax.text(i, j, lab, ha="center", va="center", fontsize=7, color="white")
    ax.set_xticks(range(len(hrs)), [_fmt(h) for h in hrs])
    ax.set_yticks(range(len(dts)), [_fmt(t) for t in dts])
    ax.set_xlim(-0.6, len(hrs) - 0.4)
    ax.set_ylim(-0.6, len(dts) - 0.4)
    if 1.0 in dts:
        ax.axhline(dts.index(1.0) + 0.5, color="k", ls="--", lw=0.8)
        ax.text(len(hrs) - 0.45, dts.index(1.0) + 0.55, "above Eq. 10", fontsize=6,
                ha="right", va="bottom")
    ax.set_xlabel("h/Δx")
    ax.set_ylabel("Δt safety factor (× Eq. 10)")
    ax.grid(False)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in CLASS_COLOURS.values()]
    ax.legend(handles, list(CLASS_COLOURS), loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title("Stability map, oscillating drop (label: period error)")
    fig.tight_layout()
    return fig


# ---------------------------------------------------------- free-surface models
def fig_free_surface(ell, ell_h5, drop, drop_h5):
    """Heuristic free surface vs Nair–Tomar (Eqs. 6–7): particles coloured by pressure at
    the end of the elliptical drop and of the oscillating drop, and the metrics
    (particle-scale pressure noise, spraying, error) side by side."""
    from .kinds import FLUID
    models = ["nair_tomar", "heuristic"]
    fig, axes = plt.subplots(2, 3, figsize=(10.0, 6.0))
    for r, (df, h5, err_lab) in enumerate([(ell, ell_h5, "|p₀ error|"),
                                           (drop, drop_h5, "|period error|")]):
        if df is None or df.empty:
            for ax in axes[r]:
                _empty(ax, "no runs")
            continue
        frames = {}
        for m in models:
            sel = df[df["numerics.free_surface"] == m]
            frames[m] = _final_frame(h5[sel.iloc[0]["run"]]) if len(sel) else None
        ps = [fr.p[fr.kind == FLUID] for fr in frames.values() if fr is not None]
        vmin, vmax = (np.percentile(np.concatenate(ps), [2, 98]) if ps else (0, 1))
        for c, m in enumerate(models):
            ax = axes[r, c]
            fr = frames[m]
            if fr is None:
                _empty(ax, f"no {m} run")
                continue
            f = fr.kind == FLUID
            sc = ax.scatter(fr.x[f, 0], fr.x[f, 1], c=fr.p[f], s=_marker(f.sum()), lw=0,
                            cmap="viridis", vmin=vmin, vmax=vmax)
            ax.set_aspect("equal")
            ax.set_title(f"{df.iloc[0]['study']}: {m}, t = {fr.t:.3g}")
            fig.colorbar(sc, ax=ax, label="p", shrink=0.8)
        ax = axes[r, 2]
        metrics = [("diagnostics.pressure_noise", "pressure\nnoise"),
                   ("diagnostics.spray_fraction_max", "spray\nfraction"),
                   ("diagnostics.volume_change", "|area\nchange|"),
                   ("abs_error", err_lab.replace(" ", "\n"))]
        width = 0.38
        for c, m in enumerate(models):
            sel = df[df["numerics.free_surface"] == m]
            vals = []
            for k, _ in metrics:
                v = sel.iloc[0][k] if len(sel) and k in sel else np.nan
                vals.append(abs(float(v)) if v is not None and np.isfinite(v) else np.nan)
            xs = np.arange(len(metrics)) + (c - 0.5) * width
            ax.bar(xs, vals, width, label=m, color=f"C{c}")
            for x, v in zip(xs, vals):
                ax.text(x, v if np.isfinite(v) and v > 0 else 1e-3, f"{v:.2g}", ha="center",
                        va="bottom", fontsize=6)
        ax.set_xticks(range(len(metrics)), [lab for _, lab in metrics], fontsize=7)
        ax.set_yscale("symlog", linthresh=1e-3)
        top = np.nanmax([abs(float(v)) for v in ax.get_ylim()] + [1e-3])
        ax.set_ylim(0, 30 * top)
        ax.set_title("metrics (lower is better)")
        ax.legend(loc="upper left", ncol=2, fontsize=6.5)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------- pressure force
def _nonlinear_shift(d, dim=2):
    """Nonlinear period / Eq. 26 − 1 of the table's initial ellipse (one geometry only;
    the scene's defaults A = 2.0, B = 1.6 where the table has no geometry columns), or
    None (several geometries, outside isph.drop_reference's table)."""
    from .drop_reference import period_ratio
    ratios = set()
    majors = d["geometry.major"] if "geometry.major" in d else [2.0]
    minors = d["geometry.minor"] if "geometry.minor" in d else [1.6]
    for a, b in zip(np.broadcast_to(majors, len(d)), np.broadcast_to(minors, len(d))):
        ratios.add(round(float(b) / float(a), 12))
    if len(ratios) != 1:
        return None
    r = period_ratio(ratios.pop(), dim=dim)
    return None if r is None else r - 1.0


def fig_pressure_gradient(df):
    """Symmetric (Eq. 3) vs renormalised pressure force on the oscillating drop: (a) σ
    from the period / σ set, (b) period error, both against h/Δx, one line per form,
    resolution and σ model (solid: Kirkwood–Buff s_ll, dashed: ``fluid.sigma_model:
    slab``, s_ll from σ/χ).  Runs without a period (over-damped, unstable) are left out."""
    fig, (ax, axe) = plt.subplots(1, 2, figsize=(7.6, 3.0))
    d = df.copy()
    if "resolution" not in d:
        d["resolution"] = 0
    if "fluid.sigma_model" not in d:
        d["fluid.sigma_model"] = "kirkwood_buff"
    k = 0
    for model, ls in (("kirkwood_buff", "-"), ("slab", "--")):
        for form, marker in (("symmetric", "o"), ("renormalised", "s")):
            for res in sorted(d["resolution"].unique()):
                sel = ((d["numerics.pressure_gradient"] == form) & (d["resolution"] == res)
                       & (d["fluid.sigma_model"] == model))
                s = d[sel].sort_values("numerics.h_ratio")
                s = s[np.isfinite(_floats(s["measured"]))]
                if s.empty:
                    continue
                lab = (f"{form}" + (", σ/χ" if model == "slab" else "")
                       + (f", A/Δx = {res:g}" if res else ""))
                ax.plot(s["numerics.h_ratio"], s["measured"] / s["reference"], marker=marker,
                        color=f"C{k}", ls=ls, label=lab)
                axe.plot(s["numerics.h_ratio"], 100 * s["error"], marker=marker,
                         color=f"C{k}", ls=ls, label=lab)
                k += 1
    ax.axhline(1.0, color="k", ls="--", lw=0.8)
    ax.set_xlabel("h/Δx")
    ax.set_ylabel("σ from period / σ set")
    ax.set_ylim(0, 1.2)
    ax.set_title("(a) effective surface tension")
    ax.legend(fontsize=7)
    axe.axhline(0.0, color="k", ls="--", lw=0.8)
    nl = _nonlinear_shift(d)
    if nl is not None:  # where a converged drop of this amplitude should sit
        axe.axhline(100 * nl, color="k", ls=":", lw=0.9,
                    label=f"nonlinear period ({100 * nl:+.2f} %)")
        axe.legend(fontsize=6, loc="best")
    axe.set_xlabel("h/Δx")
    axe.set_ylabel("period error vs Eq. 26 [%]")
    axe.set_title("(b) period error")
    fig.tight_layout()
    return fig


def fig_wetting(df, calibration):
    """Wetting calibration (:mod:`isph.wetting`): (a) the tabulated macroscopic angle of
    relaxed sessile drops against s_ls/s_ll, one line per (h/Δx, pressure gradient, wall
    pressure), with Eq. 24's θ(s_ls/s_ll); (b) the study's drops: measured (macroscopic
    angle, late mean: cap fit, under gravity the Young–Laplace fit) against requested θ
    with Eq. 24's s_ls and with the calibrated one, per wall (squares: deficit wall with
    gravity; diamonds: the same with density relaxation α), and the paper's six-particle
    method for comparison (open markers)."""
    from .wetting import KEYS
    fig, (ax, axb) = plt.subplots(1, 2, figsize=(7.6, 3.2))
    r = np.linspace(0.02, 1.0, 100)
    ax.plot(r, np.degrees(np.arccos(2 * r - 1)), "k--", lw=0.9, label="Eq. 24")
    groups = {}
    for row in calibration:
        if row["status"] != "ok" or row["angle_capfit"] is None:
            continue
        key = tuple(row[k] for k in KEYS)  # dim, h/Δx, gradient, wall, α
        groups.setdefault(key, []).append((row["ratio"], row["angle_capfit"]))
    for k, (key, pts) in enumerate(sorted(groups.items())):
        pts = sorted(pts)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=_marker(k), ms=4,
                color=f"C{k}", label=f"{key[0]}D, h/Δx {key[1]:g}, {key[2][:5]}., {key[3]}"
                + (f", α {key[4]:g}" if key[4] else ""))
    if not groups:
        _empty(ax, "no calibration rows")
    ax.set_xlabel("strength ratio s_ls/s_ll")
    ax.set_ylabel("macroscopic angle [deg]")
    ax.set_ylim(0, 180)
    ax.set_title("(a) calibration (2D: R₀/Δx 20–40; 3D: 10)")
    ax.legend(fontsize=6)
    th = np.array([0.0, 180.0])
    axb.fill_between(th, th - 3, th + 3, color="0.85", label="±3°")
    axb.plot(th, th, "k--", lw=0.8)
    d = _fill(df.copy(), {"wall.wetting_model": "eq24", "numerics.wall_pressure": "mirror",
                          "numerics.density_relaxation": 0.0})
    alpha_col = _floats(d["numerics.density_relaxation"])
    alphas = sorted(set(alpha_col) - {0.0})
    k = 0
    variants = [("mirror", 0.0, "o"), ("deficit", 0.0, "s")] + [("deficit", a, "D")
                                                               for a in alphas]
    for model in ("eq24", "calibrated"):
        for wall, alpha, marker in variants:
            s = d[(d["wall.wetting_model"] == model) & (d["numerics.wall_pressure"] == wall)
                  & np.isclose(alpha_col, alpha)]
            s = s.sort_values("wall.contact_angle_deg")
            paper = (_floats(s["contact_angle.angle_paper_late_mean"])
                     if "contact_angle.angle_paper_late_mean" in s else np.full(len(s), np.nan))
            if s.empty or not (np.isfinite(_floats(s["measured"])).any()
                               or np.isfinite(paper).any()):
                continue
            # the measured column is the macroscopic angle: the cap fit, or under gravity
            # the Young–Laplace profile fit (isph measure contact_angle: angle_macro)
            tag = (f"{model}" + (", deficit wall + gravity" if wall == "deficit" else "")
                   + (f", α {alpha:g}" if alpha else ""))
            axb.plot(s["wall.contact_angle_deg"], _floats(s["measured"]), marker=marker,
                     color=f"C{k}", label=f"{tag}: macroscopic")
            if np.isfinite(paper).any():
                axb.plot(s["wall.contact_angle_deg"], paper, marker=marker,
                         mfc="none", ls=":", color=f"C{k}", label=f"{tag}: paper's method")
            k += 1
    res = sorted(d["resolution"].unique()) if "resolution" in d else []
    axb.set_xlim(0, 180)
    axb.set_ylim(0, 180)
    axb.set_xlabel("requested θ [deg]")
    axb.set_ylabel("measured angle [deg]")
    axb.set_title("(b) sessile drops" + (f", R₀/Δx = {res[0]:g}" if len(res) == 1 else ""))
    axb.legend(fontsize=5.5, loc="lower right")
    fig.tight_layout()
    return fig
