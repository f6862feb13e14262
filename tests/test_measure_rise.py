"""isph.measure.rise: Jurin's law for a 2D slot and heights of a synthetic column (§3.3)."""
import numpy as np
import pytest
from scipy import integrate

from isph.measure.rise import (_tops, jurin_height, jurin_mean_height, meniscus_area,
                               meniscus_fit, outer_level_fit, rise_height)


def test_jurin_hand_computation():
    # σ = 0.072 N/m, θ = 30°, ρ = 1000 kg/m³, g = 9.81 m/s², w = 0.5 mm:
    # 2σ cos θ = 2 · 0.072 · 0.866025404 = 0.124707658 N/m;  ρ g w = 4.905 N/m²·m
    # h_b = 0.124707658 / 4.905 = 0.0254246 m
    assert jurin_height(0.072, 30.0, 1000.0, 9.81, 0.5e-3) == pytest.approx(0.0254246, rel=1e-5)
    # θ = 60°: cos θ = 1/2 → h = σ/(ρ g w) = 0.072/4.905 = 0.0146789 m
    assert jurin_height(0.072, 60.0, 1000.0, 9.81, 0.5e-3) == pytest.approx(0.0146789, rel=1e-5)
    assert jurin_height(0.072, 90.0, 1000.0, 9.81, 0.5e-3) == pytest.approx(0.0, abs=1e-15)
    assert jurin_height(0.072, 120.0, 1000.0, 9.81, 0.5e-3) == pytest.approx(-0.0146789, rel=1e-5)


def test_meniscus_area_hand_and_numeric():
    # θ = 0: R = w/2, a half disc under the rectangle w × w/2: A = w²/2 − π w²/8
    w = 1e-3
    assert meniscus_area(0.0, w) == pytest.approx(w * w / 2 - np.pi * w * w / 8, rel=1e-12)
    # θ = 30°: integrate the circular meniscus y(x) − y_b over the slot
    t = np.radians(30.0)
    R = w / (2 * np.cos(t))
    num, _ = integrate.quad(lambda s: R - np.sqrt(R * R - s * s), -w / 2, w / 2)
    assert meniscus_area(30.0, w) == pytest.approx(num, rel=1e-10)
    # antisymmetric about 90°, zero at 90°
    assert meniscus_area(150.0, w) == pytest.approx(-meniscus_area(30.0, w), rel=1e-12)
    assert meniscus_area(90.0, w) == 0.0


def test_jurin_mean_height_adds_meniscus():
    args = (0.072, 30.0, 1000.0, 9.81, 0.5e-3)
    hb = jurin_height(*args)
    assert jurin_mean_height(*args) == pytest.approx(hb + meniscus_area(30.0, 0.5e-3) / 0.5e-3, rel=1e-12)
    # the meniscus adds ≈ 0.084 w at 30°: R(1 − sinθ) − R²/w[(π/2 − θ) − sinθ cosθ]
    assert jurin_mean_height(*args) - hb == pytest.approx(0.0840 * 0.5e-3, rel=2e-3)


def rise_geometry(dx, L, H_out, x0, w, plate_t, plate_bottom, h_b, theta_deg):
    """Lattice-filled 2D reservoir of depth H_out with two plates of thickness plate_t
    (inner faces x0, x0 + w) from y = plate_bottom up, and a column with a circular
    meniscus whose bottom is h_b above H_out."""
    x1 = x0 + w
    R = w / (2 * np.cos(np.radians(theta_deg)))
    xc = 0.5 * (x0 + x1)
    gx = (np.arange(int(round(L / dx))) + 0.5) * dx
    gy = (np.arange(int(np.ceil((H_out + abs(h_b) + abs(R)) / dx)) + 2) + 0.5) * dx
    X, Y = np.meshgrid(gx, gy, indexing="ij")
    X, Y = X.ravel(), Y.ravel()
    in_plate = (Y > plate_bottom) & (((X > x0 - plate_t) & (X < x0)) | ((X > x1) & (X < x1 + plate_t)))
    in_slot = (X > x0) & (X < x1)
    # circle through the meniscus bottom/top at the slot centre; centre R above it
    # (R < 0 for θ > 90°: convex meniscus, centre below)
    y_men = H_out + h_b + R - np.sign(R) * np.sqrt(np.clip(R * R - (X - xc) ** 2, 0, None))
    liquid = np.where(in_slot, Y < y_men, Y < H_out) & ~in_plate
    return np.column_stack([X[liquid], Y[liquid]])


@pytest.mark.parametrize("theta,w_cells", [(30.0, 16), (30.0, 24), (60.0, 32)])
def test_rise_height_of_synthetic_column(theta, w_cells):
    """Constructed heights are recovered within one dx (lattice quantisation: a top is
    the highest cell edge, ≤ dx/2 from the true surface; the outer level's own ≤ dx/2
    error shifts every relative height)."""
    dx = 3.125e-5                       # the paper's spacing, 0.03125 mm
    w = w_cells * dx
    x0 = 80.3 * dx                      # plate faces off the lattice lines
    L = x0 + w + 80 * dx
    H_out, h_b = 30.4 * dx, 97.3 * dx
    x = rise_geometry(dx, L, H_out, x0, w, 4 * dx, 20 * dx, h_b, theta)
    res = rise_height(x, x0, x0 + w, dx, outside=[(0, x0 - 12 * dx), (x0 + w + 12 * dx, L)])
    assert res["width"] == pytest.approx(w)
    assert res["outer_level"] == pytest.approx(H_out, abs=0.5 * dx)
    assert res["outer_level_std"] < 1e-3 * dx
    assert res["meniscus_bottom"] == pytest.approx(h_b, abs=dx)
    mean_expected = h_b + meniscus_area(theta, w) / w
    assert res["mean_column"] == pytest.approx(mean_expected, abs=dx)
    assert res["area_height"] == pytest.approx(mean_expected, abs=dx)
    assert res["slot_fill"] == pytest.approx(1.0, abs=0.02)      # one particle per dx²
    t = np.radians(theta)
    R = w / (2 * np.cos(t))
    assert res["contact_line"] == pytest.approx(h_b + R * (1 - np.sin(t)), abs=1.5 * dx)
    # the default "outside" (beyond max(2w, 8dx) from the slot) gives the same level here
    assert rise_height(x, x0, x0 + w, dx)["outer_level"] == pytest.approx(res["outer_level"])


def test_rise_height_of_depression():
    """θ = 120°: the column stands below the outer level."""
    dx = 1e-4
    w = 20 * dx
    x = rise_geometry(dx, 120 * dx, 60.2 * dx, 50 * dx, w, 3 * dx, 10 * dx, -20.6 * dx, 120.0)
    res = rise_height(x, 50 * dx, 50 * dx + w, dx)
    assert res["meniscus_bottom"] == pytest.approx(-20.6 * dx, abs=dx)   # here: the meniscus top
    assert res["mean_column"] == pytest.approx(-20.6 * dx + meniscus_area(120.0, w) / w, abs=dx)


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="theta_deg"):
        jurin_height(0.072, 200.0, 1000.0, 9.81, 1e-3)
    with pytest.raises(ValueError, match="theta_deg"):
        jurin_mean_height(0.072, np.nan, 1000.0, 9.81, 1e-3)
    with pytest.raises(ValueError, match="width"):
        jurin_height(0.072, 30.0, 1000.0, 9.81, -1e-3)
    with pytest.raises(ValueError, match="sigma"):
        jurin_height(-0.072, 30.0, 1000.0, 9.81, 1e-3)
    with pytest.raises(ValueError, match="g"):
        jurin_height(0.072, 30.0, 1000.0, 0.0, 1e-3)
    with pytest.raises(ValueError, match="width"):
        meniscus_area(30.0, 0.0)
    x = np.random.default_rng(0).random((100, 2))
    with pytest.raises(ValueError, match="slot_x1"):
        rise_height(x, 0.6, 0.4, 0.01)
    with pytest.raises(ValueError, match="x_liquid"):
        rise_height(np.random.default_rng(0).random((100, 3)), 0.4, 0.6, 0.01)
    with pytest.raises(ValueError, match="x_liquid"):
        rise_height(np.where(x > 0.9, np.nan, x), 0.4, 0.6, 0.01)
    with pytest.raises(ValueError, match="dx"):
        rise_height(x, 0.4, 0.6, -0.01)
    with pytest.raises(ValueError, match="outside"):
        rise_height(x, 0.4, 0.6, 0.01, outside=[(0.3, 0.1)])
    with pytest.raises(ValueError, match="outside"):
        rise_height(x, 0.4, 0.6, 0.01, outside=[(2.0, 3.0)])


def _reservoir_with_outer_menisci(dx, L, face_lo, face_hi, z_inf, A, lc):
    """Lattice liquid under z∞ + A[exp(−d₁/l_c) + exp(−d₂/l_c)] between two plates'
    outer faces (periodic in x, period L), plus a flat slot column between the faces."""
    gx = (np.arange(int(round(L / dx))) + 0.5) * dx
    gy = (np.arange(int(np.ceil((z_inf + 2 * A) / dx)) + 2) + 0.5) * dx
    X, Y = (a.ravel() for a in np.meshgrid(gx, gy, indexing="ij"))
    span = L - (face_hi - face_lo)
    d1 = np.mod(X - face_hi, L)
    d2 = span - d1
    z = z_inf + A * (np.exp(-d1 / lc) + np.exp(-d2 / lc))
    outside = d1 < span
    liquid = np.where(outside, Y < z, Y < z_inf + 40 * dx)
    return np.column_stack([X[liquid], Y[liquid]])


def test_outer_level_fit_removes_the_outer_menisci():
    """A reservoir surface with the linearised outer menisci of amplitude A = l_c
    (θ ≈ 30° on the outer faces): the plain mean over the middle half of the reservoir
    stands ≈ 0.033 A above z∞ (the tails there); the fit recovers z∞ to the lattice's
    quantisation (tops are cell edges: ≤ dx/2 each, averaging down over ~300 strips)."""
    dx, lc = 3.125e-5, 1.2e-3
    w, t = 32 * dx, 7 * dx
    L = w + 2 * t + 10 * lc
    face_lo, face_hi = L / 2 - w / 2 - t, L / 2 + w / 2 + t
    z_inf, A = 30.3 * dx, lc
    x = _reservoir_with_outer_menisci(dx, L, face_lo, face_hi, z_inf, A, lc)
    xs, top = _tops(x, dx)
    fit = outer_level_fit(xs, top, face_lo, face_hi, L, lc)
    assert fit["level"] == pytest.approx(z_inf, abs=0.1 * dx)
    assert fit["amplitude"] == pytest.approx(A, rel=0.05)
    assert fit["min_distance"] == pytest.approx(2 * lc)
    span = L - (face_hi - face_lo)
    mid = np.mod(xs - face_hi, L)
    mid = (mid >= 0.25 * span) & (mid <= 0.75 * span)
    bias = top[mid].mean() - z_inf
    assert bias == pytest.approx(0.033 * A, rel=0.15)          # what the plain mean reads
    res = rise_height(x, face_lo + t, face_hi - t, dx,
                      outside=[(face_hi + 0.25 * span, face_hi + 0.75 * span)],
                      tail={"face_lo": face_lo, "face_hi": face_hi, "period": L,
                            "capillary_length": lc})
    assert res["outer_level"] == pytest.approx(fit["level"])
    assert res["outer_level_mean"] == pytest.approx(top[mid].mean(), abs=1e-12)
    assert res["mean_column"] == pytest.approx(z_inf + 40 * dx - fit["level"], abs=0.6 * dx)
    with pytest.raises(ValueError, match="outer level"):
        outer_level_fit(xs, top, face_lo, face_hi, L, lc, min_distance=0.6 * span)
    with pytest.raises(ValueError, match="cannot be fitted"):    # a 3 l_c reservoir
        outer_level_fit(xs, top, face_lo, face_hi, (face_hi - face_lo) + 3 * lc, lc)
    with pytest.raises(ValueError, match="capillary_length"):
        outer_level_fit(xs, top, face_lo, face_hi, L, -lc)
    with pytest.raises(ValueError, match="face_lo"):
        outer_level_fit(xs, top, face_hi, face_lo, L, lc)


def test_crowded_column_reads_high_by_area_not_by_surface():
    """A slot column packed 6 % denser than one particle per dx² (as the calibrated wall
    packs it, measured slot_fill 1.05–1.07): the surface height is unchanged, the area
    height reads ≈ 6 % high and slot_fill reports the packing."""
    dx = 1e-4
    w, x0, L = 16 * dx, 40 * dx, 96 * dx
    H_out, h_col = 20 * dx, 60 * dx
    x = rise_geometry(dx, L, H_out, x0, w, 2 * dx, 5 * dx, h_col, 60.0)
    inside = (x[:, 0] > x0) & (x[:, 0] < x0 + w)
    col = x[inside]
    # each particle column of the slot re-spaced by dx/1.06 below its own top particle
    # (tops unchanged): 6 % more particles per area
    dense = [(a, b) for a in np.unique(col[:, 0])
             for b in np.arange(col[col[:, 0] == a, 1].max(), 0, -dx / 1.06)]
    x2 = np.concatenate([x[~inside], np.array(dense)])
    plain, crowded = rise_height(x, x0, x0 + w, dx), rise_height(x2, x0, x0 + w, dx)
    assert crowded["mean_column"] == pytest.approx(plain["mean_column"], abs=1e-12)
    assert crowded["slot_fill"] == pytest.approx(1.06, abs=0.01)
    assert crowded["area_height"] > plain["area_height"] + 0.05 * h_col


def _arc_tops(theta_deg, w, dx, y_b):
    """Strip centres (on the dx grid, slot -w/2..w/2) and the exact tops of a circular
    meniscus of contact angle θ with its bottom at y_b."""
    xs = (np.arange(-int(round(w / dx)) // 2, int(round(w / dx)) // 2) + 0.5) * dx
    k = 2.0 * np.cos(np.radians(theta_deg)) / w
    top = y_b + k * xs ** 2 / (1.0 + np.sqrt(1.0 - (k * xs) ** 2))
    return xs, top, k


@pytest.mark.parametrize("theta", [10.0, 30.0, 60.0, 90.0, 120.0, 150.0])
def test_meniscus_fit_recovers_the_arc(theta):
    """Exact tops of an arc, 16 strips: angle, curvature and bottom come back to the
    least-squares tolerance; margins only drop strips."""
    dx = 3.125e-5
    w = 16 * dx
    xs, top, k = _arc_tops(theta, w, dx, 5e-3)
    for margin in (0.0, 1.0, 2.0):
        f = meniscus_fit(xs, top, -0.5 * w, 0.5 * w, dx, margin)
        assert f["theta_deg"] == pytest.approx(theta, abs=1e-3)
        assert f["curvature"] == pytest.approx(k, rel=1e-5, abs=1e-3)
        assert f["bottom"] == pytest.approx(5e-3, abs=1e-4 * dx)
        assert f["rms"] < 1e-4 * dx
        assert f["n"] == 16 - 2 * int(margin)
    assert meniscus_fit(xs, top, -0.5 * w, 0.5 * w, dx)["radius"] == (
        pytest.approx(1.0 / k) if theta != 90.0 else float("inf"))


def test_meniscus_fit_ignores_strips_outside_the_slot_and_checks_input():
    dx = 1e-4
    w = 12 * dx
    xs, top, _ = _arc_tops(40.0, w, dx, 1e-3)
    wide = np.r_[xs - 20 * dx, xs, xs + 20 * dx]   # strips beyond both plates
    f = meniscus_fit(wide, np.r_[top + 1, top, top - 1], -0.5 * w, 0.5 * w, dx)
    assert f["theta_deg"] == pytest.approx(40.0, abs=1e-3)
    assert not f["at_bound"]
    # a U deeper than a semicircle (walls of liquid at the plates) is no arc across the slot
    u = wide[np.abs(wide) < 0.5 * w]
    f = meniscus_fit(u, 1e-3 + 50.0 * u ** 4 / w ** 3, -0.5 * w, 0.5 * w, dx)
    assert f["at_bound"] and f["theta_deg"] == pytest.approx(0.0, abs=0.1)
    with pytest.raises(ValueError, match="need 4"):
        meniscus_fit(xs, top, -0.5 * w, 0.5 * w, dx, margin=4.5)
    with pytest.raises(ValueError, match="margin"):
        meniscus_fit(xs, top, -0.5 * w, 0.5 * w, dx, margin=-1)
    with pytest.raises(ValueError, match="same length"):
        meniscus_fit(xs, top[:-1], -0.5 * w, 0.5 * w, dx)
    with pytest.raises(ValueError, match="slot_x1"):
        meniscus_fit(xs, top, 0.5 * w, -0.5 * w, dx)
    with pytest.raises(ValueError, match="top"):
        meniscus_fit(xs, np.where(xs > 0, np.nan, top), -0.5 * w, 0.5 * w, dx)


def test_relaxation_fit_recovers_a_common_equilibrium_and_time():
    """Two columns relaxing from either side towards e_eq = −0.07 with τ = 0.12 s (and a
    small oscillation on top): the joint fit recovers both within its standard errors."""
    from isph.measure.rise import relaxation_fit
    t = np.arange(0.0, 0.2, 0.005)
    wob = 0.003 * np.sin(2 * np.pi * t / 0.03)
    runs = [(t, -0.07 - 0.12 * np.exp(-t / 0.12) + wob),
            (t, -0.07 + 0.09 * np.exp(-t / 0.12) - wob)]
    f = relaxation_fit(runs, t0=0.03)
    assert abs(f["e_eq"] + 0.07) < max(3 * f["e_eq_se"], 2e-3)
    assert abs(f["tau_s"] - 0.12) < max(3 * f["tau_se_s"], 0.01)
    assert f["rms_residual"] < 0.004
    # exact data: exact answer
    g = relaxation_fit([(t, -0.07 - 0.12 * np.exp(-t / 0.12))], t0=0.0)
    assert g["e_eq"] == pytest.approx(-0.07, abs=1e-8)
    assert g["tau_s"] == pytest.approx(0.12, rel=1e-6)


@pytest.mark.parametrize("bad", ["short", "nan", "shape"])
def test_relaxation_fit_refuses_bad_series(bad):
    from isph.measure.rise import relaxation_fit
    t = np.arange(0.0, 0.1, 0.01)
    e = -0.1 * np.exp(-t / 0.05)
    if bad == "short":
        runs, msg = [(t, e)], "fewer than 3 frames"
        t0 = 0.085
    elif bad == "nan":
        e = e.copy()
        e[3] = np.nan
        runs, msg, t0 = [(t, e)], "e", 0.0
    else:
        runs, msg, t0 = [(t, e[:-1])], "equal length", 0.0
    with pytest.raises(ValueError, match=msg):
        relaxation_fit(runs, t0=t0)


def test_outer_contact_reads_the_single_plate_meniscus_angle():
    """h_c = l_c √(2(1 − sin θ)) (Landau & Lifshitz §61): liquid whose top beside both
    outer faces stands at that height above the level gives θ back; a depression gives
    θ > 90°; a contact line above √2 l_c has no angle."""
    from isph.measure.rise import outer_contact
    dx, lc, level = 1e-5, 1.2e-3, 0.8e-3
    for theta in (30.0, 60.0, 120.0):
        hc = np.sign(90.0 - theta) * lc * np.sqrt(2 * (1 - np.sin(np.radians(theta))))
        top = level + hc - 0.5 * dx  # highest particle centre
        x = np.array([[-2.0e-3 - 0.5 * dx, top], [-2.0e-3 - 0.5 * dx, top - dx],
                      [2.0e-3 + 0.5 * dx, top], [2.0e-3 + 0.5 * dx, top - 3 * dx],
                      [0.0, level]])
        h, th = outer_contact(x, -2.0e-3, 2.0e-3, dx, level, lc)
        assert h == pytest.approx(hc, abs=1e-12)
        assert th == pytest.approx(theta, abs=1e-9)
    x = np.array([[-2.0e-3 - 0.5 * dx, level + 2 * lc], [2.0e-3 + 0.5 * dx, level + 2 * lc]])
    assert outer_contact(x, -2.0e-3, 2.0e-3, dx, level, lc)[1] is None
    assert outer_contact(x[:1].repeat(2, 0), -2.0e-3, 2.0e-3, dx, level, lc) == (None, None)
