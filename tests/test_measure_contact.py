"""isph.measure.contact_angle on synthetic drops with known contact angles (paper §3.2).

Geometry: a circular cap cut by the wall plane z = wall_level has its centre at
z_c = wall_level − R cos θ (cos θ = −(z_c − wall)/R).  Drops are filled with a
cell-centred lattice (the first particle row dx/2 above the wall, as on an SPH wall), at
equal area (2D) / volume (3D) for every θ, as a sessile drop of given volume would be.
"""
import numpy as np
import pytest

from isph.measure.contact_angle import (contact_angle_capfit, contact_angle_paper,
                                        default_surface_threshold, fit_sphere, kernel_sum,
                                        surface_particles, wall_kernel_sum)

ANGLES = (30, 60, 90, 120, 150)
WALL = 0.3   # wall plane not at 0, to catch a forgotten offset


def cap_radius(theta_deg, dim, R90):
    """Radius of the cap with contact angle θ and the area/volume of the θ = 90° cap of R90."""
    t = np.radians(theta_deg)
    if dim == 2:   # segment area R²(θ − sinθ cosθ); half disc: πR²/2
        return R90 * np.sqrt((np.pi / 2) / (t - np.sin(t) * np.cos(t)))
    # cap volume πR³(2 − 3cosθ + cos³θ)/3; hemisphere 2πR³/3
    return R90 * (2.0 / (2 - 3 * np.cos(t) + np.cos(t) ** 3)) ** (1 / 3)


def lattice_cap(theta_deg, dim, R, dx=1.0, wall=WALL):
    t = np.radians(theta_deg)
    zc = -R * np.cos(t)
    n = int(np.ceil(R / dx)) + 2
    g = (np.arange(-n, n) + 0.5) * dx
    gz = (np.arange(0, 2 * n + 2) + 0.5) * dx
    grids = [g] * (dim - 1) + [gz]
    p = np.stack(np.meshgrid(*grids, indexing="ij"), axis=-1).reshape(-1, dim)
    c = np.zeros(dim)
    c[-1] = zc
    p = p[np.linalg.norm(p - c, axis=1) < R]
    p[:, -1] += wall
    return p


def straight_wedge(theta_deg, dx=1.0, L=25.0, x0=0.37, wall=WALL):
    """Liquid sector of angle θ at a contact point (x0, wall), liquid on the +x side,
    on a lattice aligned with the straight free surface: its outer row is collinear."""
    t = np.radians(theta_deg)
    u = np.array([np.cos(t), np.sin(t)])     # along the free surface, away from the wall
    nrm = np.array([np.sin(t), -np.cos(t)])  # into the liquid
    m = int(2 * L / dx) + 2
    a = (np.arange(-m, m) + 0.5) * dx
    k = (np.arange(0, 2 * m) + 0.5) * dx
    A, K = np.meshgrid(a, k, indexing="ij")
    p = A.reshape(-1, 1) * u + K.reshape(-1, 1) * nrm
    p = p[(p[:, 1] >= 0) & (np.linalg.norm(p, axis=1) < L)]
    return p + [x0, wall]


# --------------------------------------------------------------------------------------
# surface particles
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("hr", [1.25, 2.0, 3.75])
def test_surface_of_a_flat_block_is_one_row(hr):
    """A 40 × 30 lattice block: the top row is surface, the second row is not (away from
    the side walls, > 2h); with the wall term, the bottom row is not surface either."""
    dx = 0.01
    gx, gy = (np.arange(40) + 0.5) * dx, (np.arange(30) + 0.5) * dx
    x = np.stack(np.meshgrid(gx, gy, indexing="ij"), -1).reshape(-1, 2)
    h = hr * dx
    mid = np.abs(x[:, 0] - 0.2) < 0.2 - 2 * h - dx
    top, second, bottom = (np.isclose(x[:, 1], y) & mid for y in (gy[-1], gy[-2], gy[0]))
    s = surface_particles(x, dx, h)
    assert s[top].all() and not s[second].any()
    assert s[bottom].all()                   # no wall given: the bottom row is a surface
    sw = surface_particles(x, dx, h, wall_level=0.0)
    assert sw[top].all() and not sw[bottom].any() and not sw[second].any()
    interior = mid & (x[:, 1] > 2 * h) & (x[:, 1] < 0.3 - 2 * h)
    assert not s[interior].any()


@pytest.mark.parametrize("dim", [2, 3])
def test_wall_kernel_sum_completes_a_half_lattice(dim):
    """Lattice half-space z > 0 plus the tabulated wall below gives the full-lattice sum."""
    dx, h = 1.0, 2.5
    g = np.arange(-6, 6) + 0.5
    gz = np.arange(0, 12) + 0.5
    x = np.stack(np.meshgrid(*([g] * (dim - 1) + [gz]), indexing="ij"), -1).reshape(-1, dim)
    S = kernel_sum(x, dx, h)
    column = np.all(np.abs(x[:, :-1]) < 1.0, axis=1)     # > 2h from the side faces
    full = S[column & np.isclose(x[:, -1], 5.5)]          # > 2h from top and bottom
    near_wall = column & (x[:, -1] < 2 * h - dx)           # rows that see the wall
    total = S[near_wall] + wall_kernel_sum(x[near_wall, -1], dx, h, dim)
    assert np.all(S[near_wall] < full[0] - 1e-5)          # the wall is missing ...
    np.testing.assert_allclose(total, full[0], rtol=1e-10)  # ... and the table restores it


def test_default_threshold_values():
    # midway between first and second flat-surface rows (documented values)
    assert default_surface_threshold(2, 1.0, 3.75) == pytest.approx(0.686, abs=2e-3)
    assert default_surface_threshold(2, 1.0, 2.0) == pytest.approx(0.807, abs=2e-3)


# --------------------------------------------------------------------------------------
# the paper's method on a straight surface: exact
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("theta", ANGLES)
@pytest.mark.parametrize("hr", [2.0, 3.75])
def test_paper_method_exact_on_a_straight_wedge(theta, hr):
    """Collinear surface particles: the line fit is exact (tolerance 0.5°), left and
    right (mirror image) contact points alike."""
    x = straight_wedge(theta)
    left = contact_angle_paper(x, WALL, 1.0, hr, side="left")
    assert left.angles[0] == pytest.approx(theta, abs=0.5)
    xm = x * [-1, 1]
    right = contact_angle_paper(xm, WALL, 1.0, hr, side="right")
    assert right.angle == pytest.approx(theta, abs=0.5)
    assert right.contact_points[0, 1] == WALL


# --------------------------------------------------------------------------------------
# lattice-filled caps, both methods
# --------------------------------------------------------------------------------------
N_FIT = 6


def tol_paper(R, dx=1.0):
    """Paper method on a lattice cap [deg]: staircase + curvature.

    The six particles span ≈ (N_FIT − 1)Δx; a one-Δx step of the lattice staircase tilts
    the line by up to atan(1/(N_FIT − 1)) ≈ 11.3°, whatever the drop size.  The line
    follows the tangent ≈ 3.5Δx from the contact line, which on a cap of radius R has
    turned by 3.5Δx/R rad toward smaller θ.
    """
    return np.degrees(np.arctan(1.0 / (N_FIT - 1))) + np.degrees(3.5 * dx / R)


def tol_capfit(theta, R, dx=1.0):
    """Cap fit [deg]: the surface layer sits ≈ dx/2 ± dx/4 inside the outline; a δ ≈ dx/2
    error in the centre height moves cos θ by δ/R, i.e. θ by δ/(R sin θ); at least 0.5°."""
    return max(0.5, np.degrees(0.5 * dx / (R * np.sin(np.radians(theta)))))


@pytest.mark.parametrize("theta", ANGLES)
def test_contact_angle_2d_lattice_cap(theta):
    dx, hr, R90 = 1.0, 3.75, 60.0
    R = cap_radius(theta, 2, R90)
    x = lattice_cap(theta, 2, R, dx)
    surf = surface_particles(x, dx, hr * dx, wall_level=WALL)
    cf = contact_angle_capfit(x, WALL, dx, hr * dx, surface=surf)
    assert cf.angle == pytest.approx(theta, abs=tol_capfit(theta, R))
    # a flat cap's arc (θ = 30°: height 0.13 R) pins R less well than its angle
    assert cf.radius == pytest.approx(R, abs=max(0.5 * dx, 0.01 * R))
    assert cf.residual < 0.5 * dx
    pm = contact_angle_paper(x, WALL, dx, hr * dx, surface=surf)
    assert len(pm.angles) == 2
    assert pm.angles[0] == pytest.approx(pm.angles[1], abs=1e-6)   # symmetric drop
    assert pm.angle == pytest.approx(theta, abs=tol_paper(R))
    # contact points at x = ±R sin θ on the wall, within dx
    np.testing.assert_allclose(pm.contact_points[:, 0], [-R * np.sin(np.radians(theta)),
                                                         R * np.sin(np.radians(theta))], atol=dx)


@pytest.mark.parametrize("theta", ANGLES)
def test_contact_angle_3d_lattice_cap(theta):
    dx, hr, R90 = 1.0, 2.0, 16.0
    R = cap_radius(theta, 3, R90)
    x = lattice_cap(theta, 3, R, dx)
    surf = surface_particles(x, dx, hr * dx, wall_level=WALL)
    cf = contact_angle_capfit(x, WALL, dx, hr * dx, surface=surf)
    assert cf.angle == pytest.approx(theta, abs=tol_capfit(theta, R))
    pm = contact_angle_paper(x, WALL, dx, hr * dx, surface=surf)
    assert len(pm.angles) == 1
    # the curvature bias is one-sided (toward smaller θ): allow the staircase both ways
    stair = np.degrees(np.arctan(1.0 / (N_FIT - 1)))
    assert theta - tol_paper(R) <= pm.angle <= theta + stair
    assert pm.contact_points[0, 0] == pytest.approx(R * np.sin(np.radians(theta)), abs=dx)


def test_capfit_distinguishes_supplementary_angles():
    # 60° and 120° share |cos θ|: the sign of the centre height must decide
    x60 = lattice_cap(60, 2, 40.0)
    x120 = lattice_cap(120, 2, 40.0)
    a60 = contact_angle_capfit(x60, WALL, 1.0, 2.0).angle
    a120 = contact_angle_capfit(x120, WALL, 1.0, 2.0).angle
    assert a60 < 90 < a120


def test_fit_sphere_exact_points():
    rng = np.random.default_rng(2)
    u = rng.standard_normal((200, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    c, R, rms = fit_sphere(3.0 * u + [1.0, -2.0, 0.5])
    np.testing.assert_allclose(c, [1.0, -2.0, 0.5], atol=1e-9)
    assert R == pytest.approx(3.0) and rms < 1e-9


# --------------------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------------------
def test_bad_input_names_the_argument():
    x = lattice_cap(90, 2, 15.0)
    with pytest.raises(ValueError, match="x_liquid"):
        contact_angle_paper(np.where(x == x[0], np.nan, x), WALL, 1.0, 2.0)
    with pytest.raises(ValueError, match="x_liquid"):
        contact_angle_capfit(x[:, :1], WALL, 1.0, 2.0)
    with pytest.raises(ValueError, match="dx"):
        contact_angle_paper(x, WALL, -1.0, 2.0)
    with pytest.raises(ValueError, match="h"):
        contact_angle_capfit(x, WALL, 1.0, 0.0)
    with pytest.raises(ValueError, match="wall_level"):
        contact_angle_paper(x, WALL + 5.0, 1.0, 2.0)     # particles below the wall
    with pytest.raises(ValueError, match="wall_level"):
        contact_angle_paper(x, np.nan, 1.0, 2.0)
    with pytest.raises(ValueError, match="side"):
        contact_angle_paper(x, WALL, 1.0, 2.0, side="up")
    with pytest.raises(ValueError, match="side"):
        contact_angle_paper(lattice_cap(90, 3, 6.0), WALL, 1.0, 2.0, side="left")
    with pytest.raises(ValueError, match="threshold"):
        surface_particles(x, 1.0, 2.0, threshold=1.5)
    with pytest.raises(ValueError, match="surface"):
        contact_angle_capfit(x, WALL, 1.0, 2.0, surface=np.ones(3, bool))
    with pytest.raises(ValueError, match="touch"):
        contact_angle_paper(x + [0, 5.0], WALL, 1.0, 2.0)  # drop floating above the wall


# ------------------------------------------------------------ drops under gravity
def lattice_profile(theta_deg, dim, bond, dx, wall=WALL, shift=0.013):
    """Cell-centred lattice inside the Young–Laplace outline of a sessile drop of the
    θ = 90° cap's area / volume for R = 1 (ρ = σ = 1, g = Bo), axis at x = ``shift``."""
    from matplotlib.path import Path
    from scipy.optimize import brentq
    from isph.measure.contact_angle import sessile_profile
    lc = np.inf if bond == 0 else 1.0 / np.sqrt(bond)
    want = np.pi / 2 if dim == 2 else 2 * np.pi / 3

    def size(k0):
        r, y, _ = sessile_profile(theta_deg, k0, lc, dim)
        rm, dy = 0.5 * (r[1:] + r[:-1]), -np.diff(y)
        return (2 * np.sum(rm * dy) if dim == 2 else np.sum(np.pi * rm ** 2 * dy)) - want
    r, y, _ = sessile_profile(theta_deg, brentq(size, 0.1, 20.0), lc, dim)
    g = np.arange(-3.0, 3.0, dx) + 0.5 * dx
    gz = np.arange(0.0, 3.0, dx) + 0.5 * dx
    p = np.stack(np.meshgrid(*([g] * (dim - 1) + [gz]), indexing="ij"), -1).reshape(-1, dim)
    p[:, 0] += shift
    rad = np.linalg.norm(p[:, :-1] - np.r_[shift, np.zeros(dim - 2)], axis=1)
    outline = Path(np.r_[np.c_[r, y], np.c_[-r[::-1], y[::-1]]])
    p = p[outline.contains_points(np.c_[rad, p[:, -1]])]
    p[:, -1] += wall
    return p


def test_sessile_profile_without_gravity_is_the_cap():
    from isph.measure.contact_angle import sessile_profile
    for dim, k0 in ((2, 1 / 0.8), (3, 2 / 0.8)):
        for theta in (30.0, 90.0, 150.0):
            r, y, psi = sessile_profile(theta, k0, np.inf, dim)
            R = 0.8
            zc = -R * np.cos(np.radians(theta))      # centre height above the wall
            assert np.allclose(np.hypot(r, y - zc), R, atol=1e-7)
            assert psi[-1] == pytest.approx(np.radians(theta), abs=1e-9)
            assert y[-1] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("dim,theta,bond,tol", [(2, 150.0, 0.5, 1.0), (2, 120.0, 0.1, 1.0),
                                                (2, 60.0, 0.5, 1.0), (3, 150.0, 0.5, 2.5),
                                                (3, 60.0, 0.5, 1.0)])
def test_gravity_fit_reads_the_angle_the_cap_fit_misses(dim, theta, bond, tol):
    """Lattice-filled Young–Laplace drops (R₀/Δx 20 in 2D, 10 in 3D): the profile fit
    reads θ within ``tol`` (the lattice staircase: ≈ 0.5° / 2° measured), the circle fit
    is several degrees off (under gravity the drop is no cap)."""
    from isph.measure.contact_angle import contact_angle_gravity_fit
    dx = 0.05 if dim == 2 else 0.1
    p = lattice_profile(theta, dim, bond, dx)
    gf = contact_angle_gravity_fit(p, WALL, dx, 3.0 * dx, 1.0 / np.sqrt(bond))
    cap = contact_angle_capfit(p, WALL, dx, 3.0 * dx)
    assert gf.angle == pytest.approx(theta, abs=tol)
    assert abs(cap.angle - theta) > 2.5 * tol
    assert gf.axis[0] == pytest.approx(0.013, abs=0.1 * dx)
    assert gf.residual < 0.5 * dx


@pytest.mark.parametrize("theta", [60.0, 150.0])
def test_gravity_fit_without_gravity_equals_the_cap_fit(theta):
    from isph.measure.contact_angle import contact_angle_gravity_fit
    p = lattice_profile(theta, 2, 0.0, 0.05)
    gf = contact_angle_gravity_fit(p, WALL, 0.05, 0.15, np.inf)
    cap = contact_angle_capfit(p, WALL, 0.05, 0.15)
    assert gf.angle == pytest.approx(cap.angle, abs=0.3)


def test_gravity_fit_bad_input():
    from isph.measure.contact_angle import contact_angle_gravity_fit, sessile_profile
    p = lattice_profile(90.0, 2, 0.1, 0.05)
    for lc in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="capillary_length"):
            contact_angle_gravity_fit(p, WALL, 0.05, 0.15, lc)
    with pytest.raises(ValueError, match="theta_deg"):
        sessile_profile(200.0, 1.0, 1.0, 2)
    with pytest.raises(ValueError, match="apex_curvature"):
        sessile_profile(90.0, -1.0, 1.0, 2)


def test_capillary_length_of_a_config():
    from isph.measure.capillary import capillary_length
    cfg = {"gravity": [0.0, -0.5], "fluid.sigma": 2.0, "fluid.rho": 1.0}
    assert capillary_length(cfg) == pytest.approx(2.0)
    assert capillary_length(dict(cfg, gravity=[0.0, 0.0, 0.0])) == np.inf
    for g in ([0.1, -0.5], [0.0, 0.5]):
        with pytest.raises(ValueError, match="gravity"):
            capillary_length(dict(cfg, gravity=g))
