"""Figure functions of isph.plots that hold logic beyond drawing."""
import numpy as np
import pandas as pd

from isph import plots


def _drop3d_table():
    return pd.DataFrame({
        "run": ["a", "b", "c", "sym", "e"], "dim": [3] * 5,
        "resolution": [20, 30, 40, 20, 20], "numerics.h_ratio": [3.0, 3.0, 3.0, 3.0, 3.75],
        "numerics.pressure_gradient": ["renormalised"] * 3 + ["symmetric", "renormalised"],
        "error": [0.06, 0.04, np.nan, 0.8, 0.05],
        "oscillation.period_error": [0.06, 0.04, np.nan, 0.8, 0.05],
        "oscillation.period_error_nonlinear": [0.05, 0.03, np.nan, 0.78, 0.04],
        "oscillation.period_err": [0.018, 0.018, np.nan, 0.036, 0.009],
        "oscillation.period_exact": [1.78] * 5,
        "class": ["stable", "stable", "over-damped", "stable", "stable"]})


def test_period_convergence_keeps_the_renormalised_runs_on_scale():
    fig = plots.fig_period_convergence(_drop3d_table())
    ax, axn = fig.axes[:2]
    lo, hi = ax.get_ylim()
    # every renormalised point with its error bar (±1 %) and the ±3 % band inside ...
    assert lo < -3.0 and hi > 7.0
    # ... the symmetric +80 % off it, and named
    assert hi < 80.0
    texts = " ".join(t.get_text() for t in ax.texts)
    assert "symmetric A/Δx 20 h/Δx 3: +80 %" in texts
    # the run without a period is named, not drawn
    assert "no period: c (over-damped)" in axn.get_title()
    plots.plt.close(fig)


def test_period_convergence_target_band_by_dimension():
    d2 = _drop3d_table().assign(dim=2)
    fig = plots.fig_period_convergence(d2)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "target ±2 %" in labels
    assert "Eq. 26" in fig.axes[0].get_title()
    plots.plt.close(fig)


def test_period_convergence_draws_the_slab_sigma_model_apart():
    d = _drop3d_table()
    d = pd.concat([d, d.iloc[[2]].assign(run="slab", **{"oscillation.period_error": 0.01,
                                                        "error": 0.01})], ignore_index=True)
    d["fluid.sigma_model"] = ["kirkwood_buff"] * 5 + ["slab"]
    fig = plots.fig_period_convergence(d)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "renormalised, h/Δx = 3, s_ll from σ/χ" in labels
    assert "renormalised, h/Δx = 3" in labels
    plots.plt.close(fig)


def test_wetting_figure_draws_each_wall_and_skips_runs_without_an_angle():
    from isph import wetting
    df = pd.DataFrame({
        "wall.wetting_model": ["eq24", "calibrated", "eq24", "calibrated"],
        "wall.contact_angle_deg": [120.0] * 4,
        "numerics.wall_pressure": [np.nan, np.nan, "deficit", "deficit"],
        "measured": [np.nan, 121.5, np.nan, 117.1],
        "contact_angle.angle_paper_late_mean": [np.nan, 92.0, np.nan, 82.0],
        "resolution": [10] * 4})
    fig = plots.fig_wetting(df, wetting.read_table())
    labels = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert "calibrated: macroscopic" in labels
    assert "calibrated, deficit wall + gravity: macroscopic" in labels
    assert not any(lab.startswith("eq24") for lab in labels)  # both eq24 runs lost the wall
    # the shipped table's deficit rows are drawn in (a)
    assert any("deficit" in t.get_text() for t in fig.axes[0].get_legend().get_texts())
    plots.plt.close(fig)


def test_period_convergence_draws_the_fit_and_a_run_only_the_fit_reads():
    """The friction-oscillator fit's undamped periods are drawn as crosses; a run whose
    zero crossings give no period but the fit does (an over-damped record with two
    crossings) is drawn, not listed among the runs without a period."""
    d = _drop3d_table().assign(**{
        "oscillation.period_friction_fit_error": [0.055, 0.045, 0.02, 0.8, 0.05],
        "oscillation.period_friction_fit_error_nonlinear": [0.045, 0.035, 0.01, 0.78, 0.04],
        "oscillation.period_friction_fit_err": [0.009, 0.009, 0.036, 0.02, 0.009]})
    fig = plots.fig_period_convergence(d)
    ax, axn = fig.axes[:2]
    assert "no period" not in axn.get_title()
    assert "fit only (no zero-crossing period): A/Δx 40" in axn.get_title()
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "friction-oscillator fit, undamped (×)" in labels
    # run c's cross (+2 ± 2 %) sits beside A/Δx 40 on scale
    xs = np.concatenate([ln.get_xdata() for ln in ax.get_lines() if ln.get_marker() == "x"])
    assert np.any(np.isclose(xs, 1.04 * 40))
    assert ax.get_ylim()[0] < -0.0 and ax.get_ylim()[1] > 7.0
    plots.plt.close(fig)


def test_drop_decay_figure_fits_each_record_and_names_what_it_cannot_fit():
    """One panel per resolution: a damped record gets its fits' periods and rate in the
    title (here T = 2.2 against Eq. 26's 2.0: +10 %, γ = 0.4 = 80× Lamb's 0.005; the
    friction fit's undamped 2π/√(ω² + γ²) +8.9 % with no dry friction); a record that only
    relaxes says so; symmetric and σ/χ runs are not drawn."""
    t = np.linspace(0, 8, 241)
    sig = 0.2 * np.exp(-0.4 * t) * np.cos(2 * np.pi * t / 2.2)
    rec = {"t": list(t), "signal": list(sig), "R": 0.9, "period_exact": 2.0,
           "decay_rate_exact": 0.005}
    flat = dict(rec, signal=list(0.2 * np.exp(-t)))
    df = pd.DataFrame({"run": ["a", "b", "sym", "slab"], "resolution": [40, 80, 40, 40],
                       "numerics.h_ratio": [3.75] * 4, "dim": [2] * 4,
                       "numerics.pressure_gradient": ["renormalised"] * 2
                       + ["symmetric", "renormalised"],
                       "fluid.sigma_model": ["kirkwood_buff"] * 3 + ["slab"]})
    fig = plots.fig_drop_decay(df, {"a": {"oscillation": rec}, "b": {"oscillation": flat},
                                    "sym": {"oscillation": rec}, "slab": {"oscillation": rec}})
    titles = [ax.get_title() for ax in fig.axes]
    assert len(titles) == 2
    assert "damped sine T +10.0 ± 0.0 %" in titles[0] and "(80× Lamb)" in titles[0]
    assert "friction fit T₀ +8.9 ± 0.0 %" in titles[0] and "x_c/R 0.000" in titles[0]
    assert "A/Δx 80" in titles[1] and "no damped-sine fit" in titles[1]
    plots.plt.close(fig)


def test_drop_decay_figure_draws_every_run_where_none_is_renormalised():
    t = np.linspace(0, 8, 241)
    rec = {"t": list(t), "signal": list(0.2 * np.exp(-0.4 * t) * np.cos(2 * np.pi * t / 2.2)),
           "R": 0.9, "period_exact": 2.0, "decay_rate_exact": 0.005}
    df = pd.DataFrame({"run": ["sym"], "resolution": [16], "numerics.h_ratio": [2.5],
                       "dim": [3]})
    fig = plots.fig_drop_decay(df, {"sym": {"oscillation": rec}})
    assert "(symmetric)" in fig.axes[0].get_title() and "damped sine T" in fig.axes[0].get_title()
    plots.plt.close(fig)
