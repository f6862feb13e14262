"""The optimised kernels against slow, readable references (cf. stumpy tests/naive.py).

Neighbour search (every stencil subdivision, serial and parallel, periodic and narrow
boxes) against brute force and for symmetry; the fast pair force against
capillary.pair_force; the once-per-pair (symmetric) force and PPE kernels against
row-by-row numpy references, including wall and rigid-body (SOLID) neighbours in a
periodic box; the upper-triangle PCG against scipy and for thread-count independence;
and the numba flags of every compiled variant.
"""
import math

import numba
import numpy as np
import pytest

from isph import capillary, config, forces, kernels, neighbors, pressure
from isph._numba import FLAGS
from isph.kinds import FLUID, SOLID, WALL
from isph.neighbors import Box, NeighborSearch, brute_force_neighbors
from isph.capillary import pair_force


# ----------------------------------------------------------------------- neighbours
def _rows(ip, ind, n):
    return [set(ind[ip[i]:ip[i + 1]].tolist()) for i in range(n)]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("subdiv", [1, 2, 3])
@pytest.mark.parametrize("parallel", [False, True])
def test_neighbours_match_brute_force(dim, periodic, subdiv, parallel):
    rng = np.random.default_rng(10 * dim + subdiv)
    n = 600
    x = rng.random((n, dim))
    need = rng.random(n) < 0.7
    box = Box([0] * dim, [1] * dim, [periodic] * dim, dim)
    ip, ind = NeighborSearch(box, 0.17, subdiv=subdiv, parallel=parallel).build(x, need)
    got = _rows(ip, ind, n)
    ref = brute_force_neighbors(x, need, box, 0.17)
    assert got == ref
    assert all(len(ind[ip[i]:ip[i + 1]]) == len(got[i]) for i in range(n))  # no duplicates


@pytest.mark.parametrize("subdiv", [1, 2])
def test_neighbours_narrow_mixed_box_and_unwrapped_positions(subdiv):
    rng = np.random.default_rng(3)
    x = rng.random((500, 3)) * [0.5, 1.0, 0.7]
    x[:40, 0] += 0.5  # outside the periodic range: wrapped internally
    box = Box([0, 0, 0], [0.5, 1.0, 0.7], [True, False, True], 3)
    ip, ind = NeighborSearch(box, 0.12, subdiv=subdiv).build(x, np.ones(500, bool))
    assert _rows(ip, ind, 500) == brute_force_neighbors(x, np.ones(500, bool), box, 0.12)


def test_neighbour_list_is_symmetric_and_buffers_are_reused():
    # the once-per-pair kernels rely on j ∈ row(i) ⇔ i ∈ row(j) for rows that exist
    rng = np.random.default_rng(4)
    x = rng.random((900, 2))
    box = Box([0, 0], [1, 1], [True, True], 2)
    ns = NeighborSearch(box, 0.1)
    ip, ind = ns.build(x, np.ones(900, bool))
    rows = _rows(ip, ind, 900)
    assert all(i in rows[j] for i in range(900) for j in rows[i])
    buf = ns._indices
    ns.build(x + 1e-4, np.ones(900, bool))
    assert ns._indices is buf  # same capacity: no new allocation


# ----------------------------------------------------------------------- pair force
def test_cos_three_quarter_pi_and_pair_force_fast():
    """Against cos in extended precision (x87 long double: ~1e-19), so that the bound is
    the function's own error: < 1e-15 (4.5 ulp of 1), over [0, 2) and at the quarters'
    edges and the zero crossing q = 2/3."""
    q = np.concatenate([np.linspace(0, 2, 40001)[:-1], [0.5, 1.0, 1.5, 2 / 3, 4 / 3,
                                                        np.nextafter(2.0, 0.0)]])
    got = np.array([forces.cos_three_quarter_pi(a) for a in q])
    ref = np.cos(np.longdouble(0.75) * np.pi * q.astype(np.longdouble))
    if np.finfo(np.longdouble).eps < 1e-18:  # long double wider than double here
        assert float(np.abs(got - ref).max()) < 1e-15
    else:  # double cos: its argument 3πq/4 itself is rounded, by up to ½ ulp(3π/2) = 4.4e-16
        assert np.abs(got - np.cos(0.75 * np.pi * q)).max() < 1e-15 + 4.5e-16
    h, s = 0.013, 2.7
    r = np.linspace(0, 2.2 * h, 5001)
    fast = np.array([forces.pair_force_fast(a, h, s) for a in r])
    ref = np.array([capillary.pair_force(a, h, s) for a in r])
    assert np.abs(fast - ref).max() < 2e-15 * s
    assert np.all(fast[r >= 2 * h] == 0.0)


# ------------------------------------------------------------ scene for the kernels
def _scene(dim, periodic):
    """Fluid block with a wall layer below and a small SOLID cluster, jittered."""
    rng = np.random.default_rng(7 + dim)
    dx = 0.1
    side = 1.2
    g1 = np.arange(0, side, dx) + 0.5 * dx
    grids = np.meshgrid(*([g1] * dim), indexing="ij")
    pts = np.stack([g.ravel() for g in grids], 1)
    pts = pts + rng.normal(0, 0.08 * dx, pts.shape)
    low = pts[:, -1] < 0.25
    centre = np.full(dim, 0.6)
    solid = (np.linalg.norm(pts - centre, axis=1) < 0.17) & ~low
    kind = np.full(len(pts), FLUID, dtype=np.int8)
    kind[low] = WALL
    kind[solid] = SOLID
    order = np.argsort(kind != FLUID, kind="stable")
    x = np.ascontiguousarray(pts[order])
    kind = np.ascontiguousarray(kind[order])
    n = len(x)
    v = rng.normal(0, 0.3, (n, dim))
    h = 1.6 * dx
    box = Box([0] * dim, [side] * dim, [periodic] * (dim - 1) + [False], dim)
    need = (kind == FLUID) | (kind == SOLID)
    ip, ind = neighbors.build_neighbors(x, need, box, 2 * h)
    gw = rng.normal(0, 1.0, (n, dim))
    return x, v, kind, int(np.sum(kind == FLUID)), ip, ind, box.lengths, h, dx, gw


def _pairs(x, i, ip, ind, L):
    js = ind[ip[i]:ip[i + 1]].astype(np.int64)
    r = x[i] - x[js]
    d = x.shape[1]
    for a in range(d):
        if L[a] > 0:
            r[:, a] -= L[a] * np.floor(r[:, a] / L[a] + 0.5)
    return js, r, np.sqrt((r ** 2).sum(1))


def _fr(r, h, d):
    return np.array([kernels.dw_over_r(a, h, d) for a in r])


def _ref_smooth_wall(ri, h, s, m, smooth):
    """The continuum (cell-point) wall force on a fluid particle at r_i − x_j = ri (rows
    of wall neighbours): every point x_j + δ by itself, brute force."""
    off, c, amp = smooth
    d = ri.shape[1]
    pts = np.stack(np.meshgrid(*([off] * d), indexing="ij"), -1).reshape(-1, d)
    e = (ri[:, None, :] - pts[None, :, :]).reshape(-1, d)
    rr = np.linalg.norm(e, axis=1)
    F = np.array([capillary.pair_force(a, c * h, s) for a in rr])
    return (amp / len(pts) * (F / (m * rr))[:, None] * e).sum(0)


def _ref_nonpressure(x, v, kind, nf, ip, ind, L, h, m, V, rho, mu, eps2, s_ll, s_ls, g,
                     wall_visc=1.0, wall_normal=False, wall_smooth=None):
    n, d = x.shape
    out = np.zeros_like(x)
    for i in range(n):
        if kind[i] not in (FLUID, SOLID):
            continue
        js, r, rn = _pairs(x, i, ip, ind, L)
        keep = np.ones(len(js), bool) if kind[i] == FLUID else kind[js] == FLUID
        js, r, rn = js[keep], r[keep], rn[keep]
        fr = _fr(rn, h, d)
        visc = V * (2 * mu / rho) * rn ** 2 * fr / (rn ** 2 + eps2)
        visc = np.where(kind[js] == WALL, wall_visc * visc, visc)
        s = np.where((kind[i] == FLUID) & (kind[js] == FLUID), s_ll, s_ls)
        pf = np.array([capillary.pair_force(a, h, b) for a, b in zip(rn, s)]) / (m * rn)
        terms = pf[:, None] * r
        wall = kind[js] == WALL
        if wall_normal and kind[i] == FLUID and wall.any():
            gradw = (fr[wall][:, None] * r[wall]).sum(0)  # Σ_wall ∇_iW: towards the wall
            n_hat = gradw / np.linalg.norm(gradw)
            fw = terms[wall].sum(0)
            terms = np.concatenate([terms[~wall], [np.dot(fw, n_hat) * n_hat]])
        if wall_smooth is not None and kind[i] == FLUID and wall.any():
            gradw = (fr[wall][:, None] * r[wall]).sum(0)
            n_hat = gradw / np.linalg.norm(gradw)
            fw = terms[wall].sum(0)
            fs = _ref_smooth_wall(r[wall], h, s_ls, m, wall_smooth)
            terms = np.concatenate([terms[~wall], [np.dot(fw, n_hat) * n_hat
                                                   + fs - np.dot(fs, n_hat) * n_hat]])
        acc = (visc[:, None] * (v[i] - v[js])).sum(0) + terms.sum(0)
        out[i] = acc + g if kind[i] == FLUID else m * acc
    return out


def _ref_deficit(x, kind, nf, ip, ind, L, h, m, s):
    """Σ over wall/solid neighbours of F_s(r)/m r̂ (Eq. 12), s = s_ls − s_ll."""
    out = np.zeros((nf, x.shape[1]))
    for i in range(nf):
        js, r, rn = _pairs(x, i, ip, ind, L)
        keep = kind[js] != FLUID
        F = np.array([pair_force(a, h, s) for a in rn[keep]])
        out[i] = ((F / (m * rn[keep]))[:, None] * r[keep]).sum(0)
    return out


def _ref_pressure_acc(x, p, kind, nf, ip, ind, L, h, m, rho, p_o, gw, fdef=None):
    """The symmetric pressure force; a wall's pressure is the PPE's Neumann value
    p_b = p_a + ρ (g − a_b + f_a)·(r_b − r_a) for any sign of either pressure."""
    n, d = x.shape
    out = np.zeros_like(x)
    if fdef is None:
        fdef = np.zeros((nf, 3))
    for i in range(n):
        if kind[i] not in (FLUID, SOLID):
            continue
        js, r, rn = _pairs(x, i, ip, ind, L)
        if kind[i] == SOLID:
            keep = kind[js] == FLUID
            js, r, rn = js[keep], r[keep], rn[keep]
            pj = p[js] - p_o
            mir = pj + rho * (gw[i][None, :] * r).sum(1)
            pi = mir + rho * (fdef[js, :d] * r).sum(1)
        else:
            pi = np.full(len(js), p[i] - p_o)
            mir = pi - rho * (gw[js] * r).sum(1)
            pw = mir - rho * (fdef[i, :d][None, :] * r).sum(1)  # the PPE's wall pressure
            pj = np.where(kind[js] == FLUID, p[js] - p_o, pw)
        coef = -m * (pi + pj) / rho ** 2 * _fr(rn, h, d)
        acc = (coef[:, None] * r).sum(0)
        out[i] = acc if kind[i] == FLUID else m * acc
    return out


@pytest.mark.parametrize("dim", [2, 3])
def test_free_slip_walls_drop_only_the_wall_viscous_term(dim):
    """wall.slip: free_slip — the viscous term of fluid–wall pairs goes, nothing else:
    the kernel matches the row reference with a zero wall viscosity, and differs from
    the no-slip one only in rows with wall neighbours."""
    x, v, kind, nf, ip, ind, L, h, dx, _ = _scene(dim, False)
    V, rho, mu = dx ** dim, 1000.0, 0.3
    m = rho * V
    g = np.array([0.0] * (dim - 1) + [-9.81])
    args = (x, v, kind, nf, ip, ind, L, h, m, V, rho, mu, (0.01 * h) ** 2, 0.7, 0.4, g)
    ref_free = _ref_nonpressure(*args, wall_visc=0.0)
    ref_noslip = _ref_nonpressure(*args)
    free = np.empty_like(x)
    forces._nonpressure(*args, free, wall_slip=True)
    noslip = np.empty_like(x)
    forces._nonpressure(*args, noslip)
    assert np.abs(free - ref_free).max() < 1e-12 * np.abs(ref_free).max()
    assert np.abs(noslip - ref_noslip).max() < 1e-12 * np.abs(ref_noslip).max()
    touches = np.array([np.any(kind[ind[ip[i]:ip[i + 1]]] == WALL) for i in range(nf)])
    differ = np.any(free[:nf] != noslip[:nf], axis=1)
    assert touches.any() and np.array_equal(differ, touches)
    assert np.array_equal(free[nf:], noslip[nf:])   # solids: fluid pairs only, unchanged


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("mode", ["normal", "smooth"])
def test_wall_adhesion_kernels_match_their_row_references(dim, mode):
    """wall.adhesion: normal — the wall pair force on a fluid row is replaced by its part
    along n = −Σ_wall ∇W/|·|; smooth — that part plus the tangential part of the force
    of the wall neighbours' cell points (brute force).  The kernel matches the row
    reference; rows without wall neighbours and the solids' reactions are bitwise those
    of the lattice wall."""
    x, v, kind, nf, ip, ind, L, h, dx, _ = _scene(dim, False)
    V, rho, mu = dx ** dim, 1000.0, 0.3
    m = rho * V
    g = np.array([0.0] * (dim - 1) + [-9.81])
    args = (x, v, kind, nf, ip, ind, L, h, m, V, rho, mu, (0.01 * h) ** 2, 0.7, 0.4, g)
    kw = ({"wall_normal": True} if mode == "normal"
          else {"wall_smooth": forces.smooth_wall(3, dx, h, dim)})
    ref = _ref_nonpressure(*args, **kw)
    got = np.empty_like(x)
    forces._nonpressure(*args, got, **kw)
    lat = np.empty_like(x)
    forces._nonpressure(*args, lat)
    assert np.abs(got - ref).max() < 1e-12 * np.abs(ref).max()
    touches = np.array([np.any(kind[ind[ip[i]:ip[i + 1]]] == WALL) for i in range(nf)])
    differ = np.any(got[:nf] != lat[:nf], axis=1)
    assert touches.any() and differ.any() and not np.any(differ & ~touches)
    assert np.array_equal(got[nf:], lat[nf:])


def test_normal_wall_adhesion_on_a_flat_wall_removes_only_the_tangential_grip():
    """A liquid particle above a flat square-lattice wall, displaced along it: the lattice
    wall's pair force has a tangential part that pulls it into the wall's hollows
    (the grip); with normal adhesion the tangential part is zero and the normal part
    is the lattice's own."""
    h = 3.5  # Δx = 1
    wall = np.array([[i + 0.5, -j - 0.5] for i in range(-12, 12) for j in range(8)], float)
    out = []
    for shift in (0.0, 0.25):
        xf = np.array([[shift, 0.6]])
        x = np.concatenate([xf, wall])
        kind = np.concatenate([[FLUID], np.full(len(wall), WALL)]).astype(np.int8)
        box = Box([-40, -40], [40, 40], [False, False], 2)
        ip, ind = neighbors.build_neighbors(x, kind == FLUID, box, 2 * h)
        v = np.zeros_like(x)
        res = []
        for normal in (False, True):
            a = np.empty_like(x)
            forces._nonpressure(x, v, kind, 1, ip, ind, box.lengths, h, 1.0, 1.0, 1.0, 0.0,
                                1e-4, 1.0, 1.0, np.zeros(2), a, wall_normal=normal)
            res.append(a[0].copy())
        out.append(res)
    (lat0, nor0), (lat1, nor1) = out
    assert abs(lat1[0]) > 1e-3 * abs(lat1[1])      # the grip: a tangential force off-site
    # left with normal adhesion: the normal's own tilt (the kernel sum's corrugation),
    # measured 227× smaller than the lattice's grip (0.00039 against 0.0885 s/m)
    assert abs(nor1[0]) < 1e-2 * abs(lat1[0])
    assert abs(nor1[1] - lat1[1]) < 1e-3 * abs(lat1[1])
    assert abs(lat0[0]) < 1e-12 and abs(nor0[0]) < 1e-12   # on the symmetry line: none


def _one_particle_wall_force(xf, wall, h, **kw):
    x = np.concatenate([[xf], wall])
    kind = np.concatenate([[FLUID], np.full(len(wall), WALL)]).astype(np.int8)
    box = Box([-60, -60], [60, 60], [False, False], 2)
    ip, ind = neighbors.build_neighbors(x, kind == FLUID, box, 2 * h)
    a = np.empty_like(x)
    forces._nonpressure(x, np.zeros_like(x), kind, 1, ip, ind, box.lengths, h, 1.0, 1.0, 1.0,
                        0.0, 1e-4, 1.0, 1.0, np.zeros(2), a, **kw)
    return a[0]


def test_smooth_wall_adhesion_removes_the_grip_and_keeps_the_edge_pull():
    """Flat square-lattice wall: the tangential force on a liquid particle displaced
    along it (the grip) falls ≥ 8× with the 3 × 3 cell points and ≥ 30× with 4 × 4
    (measured 9.8× / 43× at 0.6 Δx above the top row; lattice 0.094 s/m), the force
    normal to it stays the lattice's.  The end of a plate 7 Δx thick (a capillary plate's bottom):
    the force along the plate, integrated over a line of liquid beside its end, stays
    within 3 % of the lattice wall's (measured −1.3 %), where wall.adhesion: normal loses
    a quarter of it (−25 %, the capillary column falls: README)."""
    dx, h = 1.0, 3.5
    flat = np.array([[i + 0.5, -j - 0.5] for i in range(-14, 14) for j in range(8)], float)
    sm3 = forces.smooth_wall(3, dx, h, 2)
    sm4 = forces.smooth_wall(4, dx, h, 2)
    grip = {}
    for name, kw in (("lattice", {}), ("k3", {"wall_smooth": sm3}), ("k4", {"wall_smooth": sm4})):
        a = np.array([_one_particle_wall_force(np.array([s, 0.6]), flat, h, **kw)
                      for s in np.linspace(0.0, 1.0, 21)])
        grip[name] = np.abs(a[:, 0]).max()
        if name == "lattice":
            normal = a[:, 1]
        else:
            # along n the lattice's to round-off; n tilts off the y axis by the kernel
            # sum's corrugation, so y differs by that tilt × the tangential part (5e-8)
            assert np.abs(a[:, 1] - normal).max() < 1e-5 * np.abs(normal).max()
    assert grip["lattice"] > 0.05
    assert grip["k3"] < grip["lattice"] / 8
    assert grip["k4"] < grip["lattice"] / 30
    plate = np.array([[i + 0.5, j + 0.5] for i in range(7) for j in range(40)], float)
    ys = np.arange(-8.0, 12.0, 0.05)
    pull = {}
    for name, kw in (("lattice", {}), ("normal", {"wall_normal": True}),
                     ("smooth", {"wall_smooth": sm3})):
        pull[name] = sum(_one_particle_wall_force(np.array([-1.0, y]), plate, h, **kw)[1]
                         for y in ys)
    assert pull["lattice"] > 0
    assert abs(pull["smooth"] / pull["lattice"] - 1) < 0.03
    assert pull["normal"] / pull["lattice"] < 0.9


def test_smooth_wall_parameters():
    off, c, amp = forces.smooth_wall(3, 0.1, 0.35, 2)
    np.testing.assert_allclose(off, [-1 / 30, 0.0, 1 / 30], atol=1e-15)
    # the farthest cell point, (1/3)·Δx·√2 from the centre, stays inside 2h: 2ch + δ = 2h
    assert 2 * c * 0.35 + (1 / 3) * 0.1 * math.sqrt(2) == pytest.approx(2 * 0.35)
    assert amp == pytest.approx(c ** -4)
    off1, c1, a1 = forces.smooth_wall(1, 0.1, 0.35, 3)
    assert len(off1) == 1 and c1 == 1.0 and a1 == 1.0
    with pytest.raises(ValueError, match="too small"):
        forces.smooth_wall(6, 1.0, 0.6, 3)   # range factor 0.40


@pytest.mark.parametrize("k", [1, 7, 2.5, "x"])
def test_bad_adhesion_points_names_the_key(k):
    with pytest.raises(config.ConfigError, match="wall.adhesion_points"):
        config.resolve({"scene": "sessile_drop", "wall": {"adhesion": "smooth",
                                                          "adhesion_points": k}})


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("periodic", [False, True])
def test_symmetric_force_kernels_match_row_references(dim, periodic):
    x, v, kind, nf, ip, ind, L, h, dx, gw = _scene(dim, periodic)
    V, rho, mu = dx ** dim, 1000.0, 0.3
    m = rho * V
    g = np.array([0.0] * (dim - 1) + [-9.81])
    eps2 = (0.01 * h) ** 2
    s_ll, s_ls = 0.7, 0.4
    ref = _ref_nonpressure(x, v, kind, nf, ip, ind, L, h, m, V, rho, mu, eps2, s_ll, s_ls, g)
    p = np.random.default_rng(1).normal(0, 50.0, len(x))
    refp = _ref_pressure_acc(x, p, kind, nf, ip, ind, L, h, m, rho, 3.0, gw)
    refd = _ref_deficit(x, kind, nf, ip, ind, L, h, m, s_ls - s_ll)
    fd3 = np.zeros((nf, 3))
    fd3[:, :dim] = refd
    refpd = _ref_pressure_acc(x, p, kind, nf, ip, ind, L, h, m, rho, 3.0, gw, fd3)
    assert np.abs(refd).max() > 0 and np.abs(refpd - refp).max() > 0
    Lm = forces.identity_correction(nf)
    # the renormalisation and the deficit's fill weight, from their own row passes
    ksum = pressure.lattice_kernel_sum(dim, dx, h)
    refL = forces.renormalisation(x, nf, ip, ind, L, h, V)
    refw = np.zeros((nf, 3))
    refw[:, :dim] = refd
    forces.deficit_fill_weight(x, nf, ip, ind, L, h, V, ksum, refw)
    assert np.any(refw != fd3)  # some deficit rows are partly filled (weight < 1)
    assert np.abs(refL - Lm).max() > 0.1
    for variant in (0, 1):  # serial, parallel, each with 1 and CHUNKS buffers
        for nchunk in (1, forces.CHUNKS):
            out = np.empty_like(x)
            buf = np.empty((nchunk, len(x), 3))
            fdef = np.full((nf, 3), np.nan)
            forces._NONPRESSURE[variant](x, v, kind, nf, ip, ind, L, h, m, V, rho, mu, eps2,
                                         s_ll, s_ls, g, out, buf, fdef, forces._NO_RENORM,
                                         0.05, True, 0.0, 0.85, 0.95, 1.0, False,
                                         forces._LATTICE_WALL, 1.0, 1.0, forces._NO_FILL)
            assert np.abs(out - ref).max() < 1e-12 * np.abs(ref).max()
            assert np.abs(fdef[:, :dim] - refd).max() < 1e-12 * np.abs(refd).max()
            assert np.all(fdef[:, dim:] == 0.0)
            # the same pass with L, the fill weight and the fill itself (10-column
            # buffer): a* unchanged bitwise, L, the weighted deficit and the fill as from
            # their own passes
            out2 = np.empty_like(x)
            Lf = np.full((nf, 3, 3), np.nan)
            fdw = np.full((nf, 3), np.nan)
            fill = np.full(nf, np.nan)
            forces._NONPRESSURE[variant](x, v, kind, nf, ip, ind, L, h, m, V, rho, mu, eps2,
                                         s_ll, s_ls, g, out2, np.empty((nchunk, len(x), 10)),
                                         fdw, Lf, 0.05, True, ksum, 0.85, 0.95, 1.0, False,
                                         forces._LATTICE_WALL, 1.0, 1.0, fill)
            assert np.array_equal(out2, out)
            assert np.abs(Lf - refL).max() < 1e-12 * np.abs(refL).max()
            assert np.abs(fdw - refw).max() < 1e-12 * np.abs(refd).max()
            assert np.abs(fill - forces.kernel_fill(x, nf, ip, ind, L, h, V, ksum)).max() < 1e-13
            forces._PRESSURE_ACC[variant](x, p, kind, nf, ip, ind, L, h, m, rho, 3.0, gw,
                                          forces._NO_DEFICIT, Lm, False, out, buf)
            assert np.abs(out - refp).max() < 1e-12 * np.abs(refp).max()
            # the deficit enters the wall pressure as an extra hydrostatic-like gradient
            forces._PRESSURE_ACC[variant](x, p, kind, nf, ip, ind, L, h, m, rho, 3.0, gw,
                                          np.ascontiguousarray(fdef), Lm, False, out, buf)
            assert np.abs(out - refpd).max() < 1e-12 * np.abs(refpd).max()


def _ref_matrix(x, v, kind, nf, ip, ind, L, h, V, rho, eps2, kap, gw, dt_half, p_o,
                fdef=None):
    d = x.shape[1]
    if fdef is None:
        fdef = np.zeros((nf, d))
    A = np.zeros((nf, nf))
    b = np.zeros(nf)
    for i in range(nf):
        js, r, rn = _pairs(x, i, ip, ind, L)
        fr = _fr(rn, h, d)
        c = V * (2 / rho) * rn ** 2 * fr / (rn ** 2 + eps2)
        div = -V * (((v[i] - v[js]) * r).sum(1) * fr).sum()
        fl = js < nf
        wall_rhs = (c[~fl] * rho * ((gw[js[~fl]] + fdef[i, :d]) * r[~fl]).sum(1)).sum()
        D = min(kap - c.sum(), 0.0)
        A[i, js[fl]] = c[fl]
        A[i, i] = -(c[fl].sum() + D)
        b[i] = -div / dt_half + wall_rhs - D * p_o
    return A, b


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("partitioned", [False, True])
def test_upper_triangle_ppe_matches_dense_reference(dim, partitioned):
    x, v, kind, nf, ip, ind, L, h, dx, gw = _scene(dim, True)
    if partitioned:  # rows split at nf: the PPE reads its columns from the list itself
        box = Box([0] * dim, [1.2] * dim, [True] * (dim - 1) + [False], dim)
        ip, ind = NeighborSearch(box, 2 * h, nsplit=nf).build(x, (kind == FLUID) | (kind == SOLID))
    ppe = pressure.PPE(dim, dx, h, 1000.0, 0.01 * h, p_o=2.0, tol=1e-11)
    ppe.assemble(x, v, kind, nf, ip, ind, L, gw, 1e-3)
    assert (ppe.hidx.size == 0) == partitioned
    A, b = _ref_matrix(x, v, kind, nf, ip, ind, L, h, ppe.V, 1000.0, ppe.eps ** 2,
                       ppe.kappa, gw, 1e-3, 2.0)
    M = ppe.matrix().toarray()
    assert np.abs(M - A).max() < 1e-12 * np.abs(A).max()
    assert np.abs(ppe.rhs - b).max() < 1e-12 * np.abs(b).max()
    p = ppe.solve(np.zeros(nf))
    assert np.abs(A @ p - b).max() < 1e-9 * np.abs(b).max()
    # numerics.wall_pressure: deficit — the wetting deficit joins g − a_w in the wall rhs
    fdef = np.zeros((nf, 3))
    fdef[:, :dim] = np.random.default_rng(5).normal(0.0, 3.0, (nf, dim))
    ppe.assemble(x, v, kind, nf, ip, ind, L, gw, 1e-3, fdef=fdef)
    A2, b2 = _ref_matrix(x, v, kind, nf, ip, ind, L, h, ppe.V, 1000.0, ppe.eps ** 2,
                         ppe.kappa, gw, 1e-3, 2.0, fdef=fdef)
    assert np.array_equal(ppe.matrix().toarray(), M)  # the matrix does not change
    assert np.abs(ppe.rhs - b2).max() < 1e-12 * np.abs(b2).max()
    assert np.abs(b2 - b).max() > 1e-6 * np.abs(b).max()


def test_pcg_does_not_depend_on_thread_count():
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs NUMBA_NUM_THREADS ≥ 2")
    x, v, kind, nf, ip, ind, L, h, dx, gw = _scene(2, True)
    ppe = pressure.PPE(2, dx, h, 1000.0, 0.01 * h, tol=1e-10)
    ppe.assemble(x, v, kind, nf, ip, ind, L, gw, 1e-3)
    qbuf = np.empty((pressure.CHUNKS, nf))
    res = []
    old = numba.get_num_threads()
    try:
        for nt in (1, 2):
            numba.set_num_threads(nt)
            xv = np.zeros(nf)
            it = pressure._PCG[1](ppe.diag, ppe.hptr, ppe.iarr, ppe.ibase, ppe.hcoef, nf,
                                  ppe.rhs.copy(), xv, 1e-10, 5000, False, qbuf)
            res.append((it, xv))
    finally:
        numba.set_num_threads(old)
    assert res[0][0] == res[1][0]
    assert np.array_equal(res[0][1], res[1][1])
    xs = np.zeros(nf)
    pressure._PCG[0](ppe.diag, ppe.hptr, ppe.iarr, ppe.ibase, ppe.hcoef, nf, ppe.rhs.copy(),
                     xs, 1e-10, 5000, False, qbuf)
    assert np.array_equal(xs, res[0][1])  # serial = parallel with the same chunks


# -------------------------------------------------------------------------- flags
def test_every_compiled_variant_uses_the_project_flags():
    variants = [neighbors._pass_serial, neighbors._pass_parallel, *forces._NONPRESSURE,
                *forces._PRESSURE_ACC, *pressure._ASSEMBLE, *pressure._PCG, *pressure._UPPER]
    for k, disp in enumerate(variants):
        opts = disp.targetoptions
        for key in ("fastmath", "nogil", "error_model"):
            assert opts.get(key) == FLAGS[key], (k, key)
        assert (type(disp._cache).__name__ != "NullCache") == FLAGS["cache"], k
    assert forces._NONPRESSURE[1].targetoptions.get("parallel") is True
    assert forces._NONPRESSURE[0].targetoptions.get("parallel") in (None, False)
    assert math.isfinite(forces.cos_three_quarter_pi(1.99))


@pytest.mark.parametrize("pg", ["symmetric", "renormalised"])
def test_serial_and_parallel_steps_are_bitwise_equal(monkeypatch, pg):
    """The adaptive serial/parallel choice (isph._numba.Dual) must not change results:
    whole steps with every kernel forced serial, then forced parallel (2 threads), with
    the chunked sums active (thresholds 0), give the same bits."""
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs NUMBA_NUM_THREADS ≥ 2")
    from isph import _numba, config
    from isph.integrator import Simulation
    from isph.run import build
    monkeypatch.setattr(_numba, "PARALLEL_MIN_WORK", 0)
    monkeypatch.setattr(pressure, "SERIAL_NNZ", 0)
    monkeypatch.setattr(neighbors, "SERIAL_PAIRS", 0)
    cfg = config.resolve({"scene": "oscillating_drop"}, {
        "numerics.dx": 0.1, "numerics.h_ratio": 3.0, "numerics.t_end": 1.0,
        "output.every": 1.0, "output.progress": False, "numerics.pressure_gradient": pg})
    states = []
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(2)
        for force in ("serial", "parallel"):
            monkeypatch.setattr(_numba, "FORCE", force)
            der, setup = build(cfg)
            sim = Simulation(cfg, der, setup)
            for _ in range(3):
                sim.step(sim.time_step())
            states.append((sim.state.x.copy(), sim.state.v.copy(), sim.state.p.copy()))
    finally:
        numba.set_num_threads(old)
    for a, b in zip(*states):
        assert np.array_equal(a, b)


def test_deficit_fill_weight_fades_at_free_surfaces():
    """Full kernel (lattice interior, walls counted as neighbours): weight 1, the deficit
    is kept; a corner particle of the block (kernel about a quarter full): weight 0."""
    x, v, kind, nf, ip, ind, L, h, dx, gw = _scene(2, False)
    V = dx ** 2
    ksum = pressure.lattice_kernel_sum(2, dx, h)
    fdef = np.ones((nf, 3))
    forces.deficit_fill_weight(x, nf, ip, ind, L, h, V, ksum, fdef)
    assert np.all((fdef >= 0.0) & (fdef <= 1.0))
    assert np.all(fdef[:, 0] == fdef[:, 1])
    corner = np.argmin(np.linalg.norm(x[:nf] - x[:nf].max(0), axis=1))
    centre = np.argmin(np.linalg.norm(x[:nf] - np.array([0.6, 0.45]), axis=1))
    assert fdef[corner, 0] == 0.0
    assert fdef[centre, 0] == 1.0
    with pytest.raises(ValueError, match="fill"):
        forces.deficit_fill_weight(x, nf, ip, ind, L, h, V, ksum, fdef, fill=(0.9, 0.8))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("periodic", [False, True])
def test_a_star_pass_hands_out_the_kernel_fill(dim, periodic):
    """fill_out: the a* pass's kernel fill (the PPE's density relaxation and the shifting
    read it, session 17) equals forces.kernel_fill's row sums to rounding (the half-pair
    loop adds the same kernel values in another order), with and without the
    renormalisation in the same pass; asking for it leaves a*, L and the deficit
    bitwise as they were."""
    x, v, kind, nf, ip, ind, L, h, dx, _ = _scene(dim, periodic)
    V, rho, mu = dx ** dim, 1000.0, 0.3
    m = rho * V
    g = np.array([0.0] * (dim - 1) + [-9.81])
    ks = pressure.lattice_kernel_sum(dim, dx, h)
    args = (x, v, kind, nf, ip, ind, L, h, m, V, rho, mu, (0.01 * h) ** 2, 0.7, 0.4, g)
    ref = forces.kernel_fill(x, nf, ip, ind, L, h, V, ks)
    assert ref.min() < 0.9 and ref.max() > 0.95  # a cut kernel (the free top) and a bulk
    for renorm in (False, True):
        out_a, out_b = np.empty_like(x), np.empty_like(x)
        L_a, L_b = np.empty((nf, 3, 3)), np.empty((nf, 3, 3))
        f_a, f_b = np.ones((nf, 3)), np.ones((nf, 3))
        fill = np.full(nf, np.nan)
        kw_a = {"Lm": L_a} if renorm else {}
        kw_b = {"Lm": L_b} if renorm else {}
        forces._nonpressure(*args, out_a, fdef=f_a, ksum_full=ks, **kw_a)
        forces._nonpressure(*args, out_b, fdef=f_b, ksum_full=ks, fill_out=fill, **kw_b)
        assert np.abs(fill - ref).max() < 1e-13
        assert np.array_equal(out_a, out_b) and np.array_equal(f_a, f_b)
        if renorm:
            assert np.array_equal(L_a, L_b)
        # without the deficit (fdef None): the fill alone, a* unchanged
        out_c, out_d = np.empty_like(x), np.empty_like(x)
        fill2 = np.full(nf, np.nan)
        forces._nonpressure(*args, out_c, ksum_full=ks, **kw_a)
        forces._nonpressure(*args, out_d, ksum_full=ks, fill_out=fill2, **kw_a)
        assert np.array_equal(out_c, out_d)
        assert np.abs(fill2 - ref).max() < 1e-13


def test_a_star_fill_out_rejects_bad_input():
    x, v, kind, nf, ip, ind, L, h, dx, _ = _scene(2, False)
    V = dx ** 2
    args = (x, v, kind, nf, ip, ind, L, h, 1000.0 * V, V, 1000.0, 0.3, (0.01 * h) ** 2,
            0.7, 0.4, np.array([0.0, -9.81]), np.empty_like(x))
    with pytest.raises(ValueError, match="fill_out must be"):
        forces._nonpressure(*args, ksum_full=1.0, fill_out=np.empty(nf + 1))
    with pytest.raises(ValueError, match="ksum_full"):
        forces._nonpressure(*args, fill_out=np.empty(nf))
