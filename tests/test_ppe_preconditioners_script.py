"""benchmarks/ppe_preconditioners.py: its IC(0) factor against exact linear algebra, and
one small run of the script (the timings are the benchmark's, not a test's)."""
import os

import numpy as np
import pytest
import scipy.sparse as sp

from isph.bench import read_rows

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "benchmarks", "ppe_preconditioners.py")


def _laplacian_2d(n):
    """5-point Dirichlet Laplacian on an n × n grid: an SPD M-matrix."""
    T = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
    I = sp.identity(n)
    return (sp.kron(I, T) + sp.kron(T, I)).tocsr()


def test_ic0_of_a_tridiagonal_matrix_is_its_exact_cholesky(script):
    # no fill exists for a tridiagonal matrix: IC(0) = Cholesky, the apply solves exactly
    n = 40
    rng = np.random.default_rng(3)
    off = -rng.uniform(0.2, 1.0, n - 1)
    A = sp.diags([off, 2.5 + rng.uniform(0, 1, n), off], [-1, 0, 1]).tocsr()
    M = script.IC0(A)
    assert M.fixed_pivots == 0
    r = rng.standard_normal(n)
    z = M(r)
    np.testing.assert_allclose(A @ z, r, rtol=0, atol=1e-12 * np.abs(r).max())
    L = np.linalg.cholesky(A.toarray())
    Lic = sp.csr_matrix((M.lv, M.li, M.lp), shape=(n, n)).toarray()
    np.testing.assert_allclose(Lic, L, atol=1e-13)


def test_ic0_matches_the_matrix_on_its_pattern_and_only_there(script):
    A = _laplacian_2d(9)
    M = script.IC0(A)
    n = A.shape[0]
    L = sp.csr_matrix((M.lv, M.li, M.lp), shape=(n, n))
    LLt = (L @ L.T).toarray()
    Ad = A.toarray()
    on = Ad != 0.0
    np.testing.assert_allclose(LLt[on], Ad[on], atol=1e-12)
    # the dropped fill: L Lᵀ has entries where A has none (an incomplete factor)
    assert np.abs(LLt[~on]).max() > 1e-3
    # symmetric positive definite as a preconditioner: z·r > 0
    rng = np.random.default_rng(0)
    for _ in range(5):
        r = rng.standard_normal(n)
        assert r @ M(r) > 0.0


def test_ic0_rejects_a_row_without_its_diagonal(script):
    A = sp.csr_matrix(np.array([[0.0, 1.0], [1.0, 2.0]]))
    A.eliminate_zeros()
    with pytest.raises(ValueError, match="diagonal"):
        script.IC0(A)


def test_radii_are_checked(script, capsys):
    assert script.parse_radii("1.5,2.5") == [1.5, 2.5]
    for bad in ("0", "-1", "abc", "1.5,,2", "nan"):
        with pytest.raises(ValueError, match="--radii"):
            script.parse_radii(bad)
    with pytest.raises(SystemExit):
        script.main(["--cases", "nodrop:100"])
    assert "nodrop" in capsys.readouterr().err


def test_every_preconditioner_solves_the_same_system(script, tmp_path):
    out = tmp_path / "pc.csv"
    assert script.main(["--cases", "drop2d:400", "--radii", "1.5,7.6", "--reps", "1",
                     "--warm", "2", "--out", str(out)]) == 0
    assert (tmp_path / "pc.png").stat().st_size > 10_000  # the figure beside --out
    rows = {r["variant"]: r for r in read_rows(out)}
    assert set(rows) >= {"jacobi", "ic0_r1.5", "ic0_r7.6"}
    for name, r in rows.items():
        assert r["converged"] == "True", name
        # the same solution to the solver tolerance (1e-8 relative residual)
        assert float(r["dp_over_range"]) < 1e-6, name
    for name in ("ic0_r1.5", "ic0_r7.6"):
        assert float(rows[name]["fixed_pivots"]) == 0
    # P at 7.6 dx keeps every pair of this h/dx 3.75 drop: its IC(0) factors the PPE
    # matrix itself, a closer approximation of A⁻¹ than the diagonal
    assert float(rows["ic0_r7.6"]["aux_nnz_per_row"]) > 100
    assert int(rows["ic0_r7.6"]["iterations"]) < int(rows["jacobi"]["iterations"])
