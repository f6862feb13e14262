"""isph.measure.rise: Jurin's law for a 2D slot and heights of a synthetic column (§3.3)."""
import numpy as np
import pytest
from scipy import integrate

from isph.measure.rise import jurin_height, jurin_mean_height, meniscus_area, rise_height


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
