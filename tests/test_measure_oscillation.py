"""isph.measure.oscillation and isph.measure.laplace on synthetic data with known answers.

References: Rayleigh mode-2 periods, paper Eqs. 26–27; Lamb weak-viscosity decay,
REFERENCES.md; Young–Laplace jump, REFERENCES.md.
"""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isph.measure.laplace import centre_pressure, far_pressure, hole_centre, laplace_jump
from isph.measure.oscillation import (OscillationNotMeasurable, damped_sine_fit, decay_rate,
                                      drop_axes, equivalent_radius, friction_fit,
                                      friction_oscillator, lamb_decay_rate, oscillation_period,
                                      overdamped, rayleigh_period, sigma_from_period)


def lattice(extent, dx, dim):
    """Cell-centred square/cubic lattice covering [-extent, extent]^dim."""
    n = int(np.ceil(extent / dx)) + 1
    g = (np.arange(-n, n) + 0.5) * dx
    return np.stack(np.meshgrid(*[g] * dim, indexing="ij"), axis=-1).reshape(-1, dim)


def lattice_ellipsoid(axes, dx):
    axes = np.asarray(axes, float)
    p = lattice(axes.max(), dx, axes.size)
    return p[np.sum((p / axes) ** 2, axis=1) < 1.0]


def damped(t, T, gamma, phase=0.0, mean=1.8, amp=0.2):
    return mean + amp * np.exp(-gamma * t) * np.cos(2 * np.pi * t / T + phase)


# --------------------------------------------------------------------------------------
# Rayleigh / Lamb / equivalent radius: hand computation
# --------------------------------------------------------------------------------------
def test_rayleigh_period_hand_values():
    # 2D, Eq. 26: T = 2π √(ρR³/(6σ)); R = 2, ρ = 1000, σ = 0.5 → ρR³/(6σ) = 8000/3
    assert rayleigh_period(2.0, 1000.0, 0.5, 2) == pytest.approx(2 * np.pi * np.sqrt(8000 / 3), rel=1e-12)
    # 3D, Eq. 27: T = π √(ρR³/(2σ)); same numbers → ρR³/(2σ) = 8000
    assert rayleigh_period(2.0, 1000.0, 0.5, 3) == pytest.approx(np.pi * np.sqrt(8000.0), rel=1e-12)
    # the mode-2 frequencies: ω² = 6σ/(ρR³) (2D), 8σ/(ρR³) (3D)
    for dim, k in ((2, 6.0), (3, 8.0)):
        w = 2 * np.pi / rayleigh_period(1.3, 2.0, 0.07, dim)
        assert w**2 == pytest.approx(k * 0.07 / (2.0 * 1.3**3), rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(R=st.floats(1e-5, 1e2), rho=st.floats(1e-2, 1e4), sigma=st.floats(1e-4, 1e2),
       dim=st.sampled_from([2, 3]))
def test_sigma_from_period_inverts_rayleigh(R, rho, sigma, dim):
    T = rayleigh_period(R, rho, sigma, dim)
    assert sigma_from_period(T, R, rho, dim) == pytest.approx(sigma, rel=1e-10)


def test_lamb_decay_rate_hand_values():
    assert lamb_decay_rate(1e-6, 1e-3, 2) == pytest.approx(4.0)   # 4ν/R² = 4e-6/1e-6
    assert lamb_decay_rate(1e-6, 1e-3, 3) == pytest.approx(5.0)   # 5ν/R²


def test_equivalent_radius_hand_values():
    # 100 particles of 0.1 × 0.1: area 1 → R = 1/√π;  1000 of 0.1³: volume 1 → R = (3/(4π))^(1/3)
    assert equivalent_radius(100, 0.1, 2) == pytest.approx(1 / np.sqrt(np.pi), rel=1e-12)
    assert equivalent_radius(1000, 0.1, 3) == pytest.approx((3 / (4 * np.pi)) ** (1 / 3), rel=1e-12)
    # a lattice disc of radius 1.8 (paper's R for A = 2, B = 1.6): within dx²/R of it
    dx = 0.05
    disc = lattice_ellipsoid([1.8, 1.8], dx)
    assert equivalent_radius(len(disc), dx, 2) == pytest.approx(1.8, abs=dx * dx / 1.8 * 10)


# --------------------------------------------------------------------------------------
# drop_axes
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("axes,dx", [((2.0, 1.6), 0.05), ((2.0, 1.6), 0.1), ((1.2, 1.0, 0.8), 0.08)])
def test_drop_axes_of_lattice_ellipse(axes, dx):
    """Lattice-filled ellipse/ellipsoid: both estimates within dx of the semi-axes.

    Tolerance dx: the lattice outline deviates from the ellipse by < dx; with the cell
    corrections (dx/2, dx²/12) the moments are within a small fraction of dx.
    """
    x = lattice_ellipsoid(axes, dx) + np.array([0.3, -0.2, 0.1][: len(axes)])
    raw = drop_axes(x)
    cor = drop_axes(x, dx=dx)
    np.testing.assert_allclose(raw.centroid, [0.3, -0.2, 0.1][: len(axes)], atol=dx / 10)
    np.testing.assert_allclose(raw.moments, axes, atol=dx)
    np.testing.assert_allclose(raw.extent, axes, atol=dx)
    np.testing.assert_allclose(cor.moments, axes, atol=0.25 * dx)
    np.testing.assert_allclose(cor.extent, axes, atol=0.5 * dx)
    # raw extent is from particle centres: never beyond the outline
    assert np.all(raw.extent <= np.asarray(axes) + 1e-12)


def test_drop_axes_distinguishes_2d_and_3d_moment_factor():
    # the same points read as 2D (factor 2) and as 3D cross-section differ: √5 vs 2
    x2 = lattice_ellipsoid([1.0, 1.0], 0.05)
    x3 = lattice_ellipsoid([1.0, 1.0, 1.0], 0.05)
    assert drop_axes(x2).moments == pytest.approx([1.0, 1.0], abs=0.05)
    assert drop_axes(x3).moments == pytest.approx([1.0, 1.0, 1.0], abs=0.05)


# --------------------------------------------------------------------------------------
# oscillation_period
# --------------------------------------------------------------------------------------
T_TRUE, GAMMA = 0.73, 0.4


@pytest.mark.parametrize("phase", [0.0, 1.1])
def test_period_of_damped_cosine(phase):
    """Damped cosine, 6 periods, 50 samples/period.

    Tolerances: zero crossings 0.2 % (exact for e^{-γt}cos(ωt) up to the removed-mean
    bias, which pooling rising and falling crossings cancels to first order); FFT 2 %
    (a rectangular record of n periods has its peak pulled by the negative-frequency
    image, ~1/(π² n²)); each stated uncertainty must cover the truth.
    """
    t = np.linspace(0, 6 * T_TRUE, 301)
    r = oscillation_period(t, damped(t, T_TRUE, GAMMA, phase))
    assert r.ok and r.n_periods == pytest.approx(6, rel=0.01)
    assert r.period_zc == pytest.approx(T_TRUE, rel=2e-3)
    assert r.period_fft == pytest.approx(T_TRUE, rel=2e-2)
    assert abs(r.period_zc - T_TRUE) <= r.period_zc_err
    assert abs(r.period_fft - T_TRUE) <= r.period_fft_err
    assert abs(r.period - T_TRUE) <= r.period_err
    assert r.frequency == pytest.approx(1 / r.period)


def test_period_noisy_nonuniform_time():
    """Random sample times (resampled for the FFT) and 2 % noise: within 3 σ."""
    rng = np.random.default_rng(7)
    t = np.sort(rng.uniform(0, 5 * T_TRUE, 400))
    y = damped(t, T_TRUE, GAMMA) + 0.004 * rng.standard_normal(t.size)
    r = oscillation_period(t, y)
    assert abs(r.period_zc - T_TRUE) <= 3 * r.period_zc_err
    assert abs(r.period_fft - T_TRUE) <= 3 * r.period_fft_err
    assert r.period_zc == pytest.approx(T_TRUE, rel=0.01)
    assert r.period_fft == pytest.approx(T_TRUE, rel=0.03)


def test_period_with_reference_and_linear_detrend():
    t = np.linspace(0, 4 * T_TRUE, 400)
    y = damped(t, T_TRUE, 0.2)
    assert oscillation_period(t, y, reference=1.8).period == pytest.approx(T_TRUE, rel=2e-3)
    drift = y + 0.05 * t
    r = oscillation_period(t, drift, detrend="linear")
    assert r.period == pytest.approx(T_TRUE, rel=1e-2)


def test_mode2_axis_signal_has_the_mode_period():
    """Area-preserving mode-2 frames of a lattice disc: the measured period of the
    semi-axis a(t) is the period of the imposed shape oscillation, not half of it."""
    dx, R, T, eps = 0.05, 1.0, 0.9, 0.1
    disc = lattice_ellipsoid([R, R], dx)
    t = np.linspace(0, 3 * T, 91)
    a = []
    for ti in t:
        s = 1 + eps * np.cos(2 * np.pi * ti / T) * np.exp(-0.3 * ti)
        a.append(drop_axes(disc * [s, 1 / s]).moments[0])
    r = oscillation_period(t, np.array(a), reference=R)
    assert r.period == pytest.approx(T, rel=0.01)
    assert abs(r.period - T) <= 3 * r.period_err


def test_too_short_record_is_refused():
    t = np.linspace(0, 1.2 * T_TRUE, 100)   # 1.2 periods visible
    y = damped(t, T_TRUE, 0.0)
    with pytest.raises(OscillationNotMeasurable, match="period"):
        oscillation_period(t, y)
    r = oscillation_period(t, y, strict=False)
    assert r.status == "insufficient" and not r.ok and np.isnan(r.period)
    assert isinstance(OscillationNotMeasurable("x"), ValueError)
    # 1.7 periods is enough
    t = np.linspace(0, 1.7 * T_TRUE, 100)
    assert oscillation_period(t, damped(t, T_TRUE, 0.0)).period == pytest.approx(T_TRUE, rel=0.01)


def test_monotone_relaxation_has_no_period():
    t = np.linspace(0, 5, 200)
    r = oscillation_period(t, np.exp(-t), strict=False)
    assert r.status == "insufficient"
    with pytest.raises(ValueError):
        oscillation_period(t, np.ones_like(t))


# --------------------------------------------------------------------------------------
# decay rate and overdamping
# --------------------------------------------------------------------------------------
def test_decay_rate_of_damped_cosine():
    """Exact damped cosine: γ within 0.5 %; with the nu of a Lamb-damped drop it gives back
    the Lamb rate."""
    nu, R, dim = 0.2, 1.8, 2   # γ = 4ν/R² ≈ 0.25 /s: 65 % decay over the record
    gamma = lamb_decay_rate(nu, R, dim)
    t = np.linspace(0, 6 * T_TRUE, 600)
    d = decay_rate(t, damped(t, T_TRUE, gamma, 0.4))
    assert d.ok and d.rate == pytest.approx(gamma, rel=5e-3)
    assert d.times.size >= 10


def test_decay_rate_noisy_within_three_sigma():
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0, 6 * T_TRUE, 500))
    y = damped(t, T_TRUE, GAMMA) + 0.005 * rng.standard_normal(t.size)
    d = decay_rate(t, y)
    assert np.isfinite(d.rate_err) and d.rate_err > 0
    assert abs(d.rate - GAMMA) <= 3 * d.rate_err
    assert d.rate == pytest.approx(GAMMA, rel=0.1)


def test_decay_rate_refuses_too_few_halfcycles():
    t = np.linspace(0, 1.0 * T_TRUE, 100)
    with pytest.raises(OscillationNotMeasurable):
        decay_rate(t, damped(t, T_TRUE, GAMMA))
    assert np.isnan(decay_rate(t, damped(t, T_TRUE, GAMMA), strict=False).rate)


def oscillator(t, zeta, omega=2 * np.pi):
    """Unit step response (x(0) = 1, x'(0) = 0) of x'' + 2ζω x' + ω² x = 0."""
    if zeta < 1:
        wd = omega * np.sqrt(1 - zeta**2)
        return np.exp(-zeta * omega * t) * (np.cos(wd * t) + zeta * omega / wd * np.sin(wd * t))
    if zeta == 1:
        return (1 + omega * t) * np.exp(-omega * t)
    s = omega * np.sqrt(zeta**2 - 1)
    l1, l2 = -zeta * omega + s, -zeta * omega - s
    return (l2 * np.exp(l1 * t) - l1 * np.exp(l2 * t)) / (l2 - l1)


@pytest.mark.parametrize("zeta,expected", [(0.05, False), (0.15, False), (1.0, True), (3.0, True)])
def test_overdamped_classifier(zeta, expected):
    t = np.linspace(0, 5, 500)
    assert overdamped(t, 1.8 + 0.2 * oscillator(t, zeta)) is expected
    assert overdamped(t, 1.8 + 0.2 * oscillator(t, zeta), reference=1.8) is expected


@pytest.mark.parametrize("zeta", [0.05, 0.2, 0.3])
@pytest.mark.parametrize("periods", [2, 4])
def test_damped_sine_fit_is_exact_on_a_damped_oscillator(zeta, periods):
    """x'' + 2ζωx' + ω²x = 0 (ω = 2π) is the fit's model: damped period 1/√(1 − ζ²),
    undamped period 1 and γ = ζω come back to round-off, also at ζ = 0.3 where the zero
    crossings no longer give a period (no same-direction pair)."""
    t = np.linspace(0, periods, 30 * periods + 1)
    f = damped_sine_fit(t, 1.8 + 0.2 * oscillator(t, zeta), reference=1.8)
    assert f.ok
    assert f.period == pytest.approx(1 / np.sqrt(1 - zeta**2), rel=1e-9)
    assert f.period_undamped == pytest.approx(1.0, rel=1e-9)
    assert f.rate == pytest.approx(2 * np.pi * zeta, rel=1e-9)
    assert f.offset == pytest.approx(0.0, abs=1e-9)
    assert f.residual_rms < 1e-9 and f.period_err < 1e-9
    assert np.allclose(f.curve(t), 0.2 * oscillator(t, zeta), atol=1e-9)
    if zeta > 0.2:
        return  # the mean of a strongly damped record leaves too few crossings to seed
    g = damped_sine_fit(t, 1.8 + 0.2 * oscillator(t, zeta))  # mean removed: c takes the rest
    assert g.period == pytest.approx(f.period, rel=1e-9)
    assert g.offset == pytest.approx(1.8 - (1.8 + 0.2 * oscillator(t, zeta)).mean(), abs=1e-9)


def test_damped_sine_fit_beats_the_fft_on_a_short_damped_record():
    """Two periods at ζ = 0.2: the FFT peak reads ≥ 2 % short, the fit is exact."""
    t = np.linspace(0, 2, 61)
    y = oscillator(t, 0.2)
    Td = 1 / np.sqrt(1 - 0.04)
    fft = oscillation_period(t, y, reference=0.0).period_fft
    assert fft / Td - 1 < -0.02
    assert damped_sine_fit(t, y, reference=0.0).period == pytest.approx(Td, rel=1e-9)


@pytest.mark.parametrize("corr", [0.0, 0.8])
def test_damped_sine_fit_errors_cover_the_truth(corr):
    """Noisy records, white and serially correlated (AR(1), ρ = 0.8): the period lies within
    two reported standard errors in 90–99 % of 200 records (95 % for a Gaussian error).
    The correlated noise needs the inflation factor, ≈ √((1 + ρ)/(1 − ρ)) = 3."""
    rng = np.random.default_rng(0)
    Td = 1 / np.sqrt(1 - 0.05**2)
    t = np.linspace(0, 4, 161)
    hits, infl = 0, []
    for _ in range(200):
        e = rng.standard_normal(t.size)
        for i in range(1, e.size):
            e[i] = corr * e[i - 1] + np.sqrt(1 - corr**2) * e[i]
        f = damped_sine_fit(t, 0.1 * oscillator(t, 0.05) + 0.003 * e, reference=0.0)
        hits += abs(f.period - Td) < 2 * f.period_err
        infl.append(f.error_inflation)
    assert 0.90 <= hits / 200 <= 0.99
    if corr:
        assert 2.0 < np.mean(infl) < 3.5
    else:
        assert np.mean(infl) < 1.1


@pytest.mark.parametrize("zeta", [0.5, 1.0, 3.0])
def test_damped_sine_fit_refuses_a_relaxation(zeta):
    t = np.linspace(0, 5, 500)
    y = 1.8 + 0.2 * oscillator(t, zeta)
    with pytest.raises(OscillationNotMeasurable):
        damped_sine_fit(t, y)
    f = damped_sine_fit(t, y, strict=False)
    assert f.status == "insufficient" and np.isnan(f.period) and f.message


def test_damped_sine_fit_refuses_too_short_a_record_and_bad_input():
    t = np.linspace(0, 0.8, 50)
    with pytest.raises(OscillationNotMeasurable, match="min_periods"):
        damped_sine_fit(t, np.cos(2 * np.pi * t), reference=0.0)
    assert damped_sine_fit(t, np.cos(2 * np.pi * t), reference=0.0, min_periods=0.5).ok
    with pytest.raises(ValueError, match="min_periods"):
        damped_sine_fit(t, np.cos(t), min_periods=-1)
    with pytest.raises(ValueError, match="non-finite"):
        damped_sine_fit(t, np.where(t > 0.5, np.nan, 1.0))
    with pytest.raises(OscillationNotMeasurable, match="constant"):
        damped_sine_fit(t, np.ones_like(t))


W_F = 2 * np.pi / 2.17  # the 2D drop's Eq. 26 period


@pytest.mark.parametrize("gamma,xc,v0", [(0.2, 0.0, 0.0), (0.0, 0.02, 0.0), (0.1, 0.015, 0.0),
                                         (0.3, 0.005, 0.0), (0.1, 0.015, 0.1),
                                         (0.3, 0.005, -0.2)])
def test_friction_fit_is_exact_on_its_model(gamma, xc, v0):
    """Records of x'' + 2γx' + ω²x = −ω²x_c sign(x') from rest and from a moving start:
    viscous only, dry only (it arrests at 5.4), mixed — ω, γ, x_c, v₀ and the arrest time
    come back to 1e-8.  (The piecewise solution itself agrees with an RK4 integration of
    the ODE to 2e-6, the integration's rest-point resolution; session 21, not kept.)"""
    t = np.linspace(0, 8, 241)
    y, stop = friction_oscillator(t, 0.2, W_F, gamma, xc, offset=1.8, v0=v0)
    f = friction_fit(t, y, reference=1.8)
    assert f.ok
    assert f.period_undamped == pytest.approx(2 * np.pi / W_F, rel=1e-8)
    assert f.rate == pytest.approx(gamma, abs=1e-8)
    assert f.friction == pytest.approx(xc, abs=1e-8)
    assert f.velocity == pytest.approx(v0, abs=1e-8)
    assert f.start == pytest.approx(0.2, rel=1e-8) and f.residual_rms < 1e-6
    assert np.allclose(f.curve(t), y - 1.8, atol=1e-8)
    if np.isfinite(stop):
        assert f.arrest_time == pytest.approx(stop, rel=1e-8)
    else:
        assert np.isnan(f.arrest_time)
    # a parameter on its bound (no dry friction, no viscosity) has no error, not a zero one
    assert np.isnan(f.friction_err) == (xc == 0) and np.isnan(f.rate_err) == (gamma == 0)
    assert np.isfinite(f.period_undamped_err) and np.isfinite(f.period_err)


def test_a_damped_sine_misreads_a_dry_friction_decay():
    """Pure dry friction (the extrema fall by 2x_c a half-cycle, the half-period stays π/ω):
    the damped sine's undamped period reads 2.5 % long and misfits by 5 % of the amplitude;
    the friction fit is exact."""
    t = np.linspace(0, 8, 241)
    y, _ = friction_oscillator(t, 0.2, W_F, 0.0, 0.02)
    d = damped_sine_fit(t, y, reference=0.0)
    assert d.period_undamped * W_F / (2 * np.pi) - 1 > 0.02 and d.residual_rms > 0.04
    f = friction_fit(t, y, reference=0.0)
    assert f.period_undamped == pytest.approx(2 * np.pi / W_F, rel=1e-8)


@pytest.mark.parametrize("gamma,xc", [(0.1, 0.01), (0.0, 0.02)])
def test_friction_fit_errors_cover_the_truth(gamma, xc):
    """White noise of 1.5 % of the amplitude, 40 records: the undamped period and x_c within
    two reported standard errors in ≥ 85 % of them (95 % for a Gaussian error; measured
    92–97 % over 60)."""
    rng = np.random.default_rng(0)
    t = np.linspace(0, 8, 241)
    clean, _ = friction_oscillator(t, 0.2, W_F, gamma, xc)
    hit_T = hit_x = 0
    for _ in range(40):
        f = friction_fit(t, clean + 0.003 * rng.standard_normal(t.size), reference=0.0)
        hit_T += abs(f.period_undamped - 2 * np.pi / W_F) < 2 * f.period_undamped_err
        hit_x += abs(f.friction - xc) < 2 * f.friction_err
    assert hit_T >= 34 and hit_x >= 34


def test_friction_fit_refusals_and_bad_input():
    t = np.linspace(0, 8, 241)
    with pytest.raises(ValueError, match="gamma < omega"):
        friction_oscillator(t, 0.2, 1.0, 1.5, 0.0)
    with pytest.raises(ValueError, match="xc >= 0"):
        friction_oscillator(t, 0.2, 1.0, 0.1, -0.01)
    # dry friction that stops the drop after one half-cycle: too little to read
    y, stop = friction_oscillator(t, 0.2, W_F, 0.0, 0.07)
    assert stop < 2.17
    f = friction_fit(t, y, reference=0.0, strict=False)
    assert f.status == "insufficient" and np.isnan(f.period_undamped) and f.message
    with pytest.raises(OscillationNotMeasurable):
        friction_fit(t, 1.8 + 0.2 * oscillator(t, 3.0))


def test_overdamped_ignores_small_noise_in_the_tail():
    rng = np.random.default_rng(0)
    t = np.linspace(0, 5, 500)
    y = oscillator(t, 2.0) + 0.01 * rng.standard_normal(t.size)
    assert overdamped(t, y)


# --------------------------------------------------------------------------------------
# Laplace
# --------------------------------------------------------------------------------------
def test_laplace_jump_hand_values():
    assert laplace_jump(0.072, 1e-3, 2) == pytest.approx(72.0)    # σ/R
    assert laplace_jump(0.072, 1e-3, 3) == pytest.approx(144.0)   # 2σ/R


@pytest.mark.parametrize("dim,R,dx", [(2, 1.0, 0.02), (3, 1.0, 0.05)])
def test_centre_pressure_of_parabolic_field(dim, R, dx):
    """p = p0 − k r²: the mean inside r < fR is p0 − k ⟨r²⟩, ⟨r²⟩ = (fR)²/2 (2D), 3(fR)²/5 (3D)."""
    x = lattice_ellipsoid([R] * dim, dx)
    p0, k, f = 500.0, 40.0, 0.5
    p = p0 - k * np.sum(x**2, axis=1)
    c = centre_pressure(x, p, f)
    assert c.radius == pytest.approx(R, abs=dx)
    mean_r2 = (f * R) ** 2 / 2 if dim == 2 else 3 * (f * R) ** 2 / 5
    assert c.mean == pytest.approx(p0 - k * mean_r2, abs=k * 2 * f * R * dx)
    assert c.stderr == pytest.approx(np.std(p[np.sum(x**2, 1) < (f * c.radius) ** 2], ddof=1) / np.sqrt(c.n))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("centre", [(0.3, -0.2, 0.1), (1.9, -1.95, 1.8)])   # the second wraps
def test_hole_centre_and_far_pressure(dim, centre):
    """A ball-shaped hole at c in a periodic lattice box of side 4 (the second c puts it
    across the box's faces): the hole centre comes back to within a lattice cell's
    asymmetry, and far_pressure averages exactly the particles beyond R + margin."""
    L, dx, R = 4.0, 0.1 if dim == 2 else 0.2, 0.7
    g = (np.arange(int(L / dx)) + 0.5) * dx - 0.5 * L
    x = np.stack([a.ravel() for a in np.meshgrid(*([g] * dim), indexing="ij")], axis=1)
    c = np.array(centre[:dim])
    d = x - c
    d -= L * np.round(d / L)
    r = np.sqrt(np.sum(d * d, axis=1))
    x, r = x[r > R], r[r > R]
    assert hole_centre(x, L) == pytest.approx(c, abs=0.5 * dx)
    p = np.where(r > 1.2, -2.0, 5.0)      # liquid far from the hole at −2
    fp = far_pressure(x, p, L, R, 0.55)
    assert fp.mean == pytest.approx(-2.0)
    # the same particles up to the shell that the centre's ≤ 0.5 dx offset moves
    assert abs(fp.n - np.count_nonzero(r > R + 0.55)) < 0.02 * fp.n
    with pytest.raises(ValueError, match="margin"):
        far_pressure(x, p, L, R, -1.0)
    with pytest.raises(ValueError, match="enlarge"):
        far_pressure(x, p, L, R, 3.0)
    with pytest.raises(ValueError, match="period"):
        hole_centre(x, 0.0)
    with pytest.raises(ValueError, match="no hole"):
        hole_centre(np.stack([a.ravel() for a in np.meshgrid(*([g] * dim), indexing="ij")],
                             axis=1), L)


# --------------------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------------------
def test_bad_input_names_the_argument():
    t = np.linspace(0, 1, 50)
    with pytest.raises(ValueError, match="x"):
        drop_axes(np.array([[0.0, np.nan], [1.0, 1.0]]))
    with pytest.raises(ValueError, match="shape"):
        drop_axes(np.zeros((5, 4)))
    with pytest.raises(ValueError, match="dim"):
        rayleigh_period(1.0, 1.0, 1.0, 4)
    with pytest.raises(ValueError, match="sigma"):
        rayleigh_period(1.0, 1.0, -1.0, 2)
    with pytest.raises(ValueError, match="R"):
        rayleigh_period(np.nan, 1.0, 1.0, 2)
    with pytest.raises(ValueError, match="T"):
        sigma_from_period(0.0, 1.0, 1.0, 2)
    with pytest.raises(ValueError, match="dx"):
        equivalent_radius(10, -0.1, 2)
    with pytest.raises(ValueError, match="nu"):
        lamb_decay_rate(-1.0, 1.0, 2)
    with pytest.raises(ValueError, match="signal"):
        oscillation_period(t, np.where(t > 0.5, np.nan, 1.0))
    with pytest.raises(ValueError, match="same length"):
        oscillation_period(t, t[:-1])
    with pytest.raises(ValueError, match="increasing"):
        oscillation_period(t[::-1], t)
    with pytest.raises(ValueError, match="detrend"):
        oscillation_period(t, np.sin(20 * t), detrend="cubic")
    with pytest.raises(ValueError, match="p"):
        centre_pressure(np.zeros((5, 2)), np.zeros(4))
    with pytest.raises(ValueError, match="radius_fraction"):
        centre_pressure(np.random.default_rng(0).random((50, 2)), np.zeros(50), 1.5)
    with pytest.raises(ValueError, match="dim"):
        laplace_jump(1.0, 1.0, 1)
