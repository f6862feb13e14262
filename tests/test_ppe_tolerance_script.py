"""benchmarks/ppe_tolerance.py: its argument checks and the --merge of earlier outputs
(the runs themselves are the benchmark's, not a test's)."""
import csv
import importlib.util
import os

import pytest

from isph.bench import write_rows

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "benchmarks", "ppe_tolerance.py")


@pytest.fixture(scope="module")
def mod():
    spec = importlib.util.spec_from_file_location("ppe_tolerance", SCRIPT)
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


def test_tolerances_are_checked(mod):
    assert mod.parse_tols("1e-8,1e-6") == [1e-8, 1e-6]
    for bad in ("2", "0", "-1e-6", "abc", "1e-8,,1e-6"):
        with pytest.raises(ValueError, match="--tols"):
            mod.parse_tols(bad)


def test_unknown_case_and_part_are_named(mod, capsys):
    with pytest.raises(SystemExit):
        mod.main(["--cases", "nodrop", "--parts", "validation"])
    assert "nodrop" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        mod.main(["--parts", "validation,speed"])
    assert "speed" in capsys.readouterr().err


def test_merge_lets_a_later_file_replace_a_row(mod, tmp_path):
    a, b, out = tmp_path / "a.csv", tmp_path / "b.csv", tmp_path / "m.csv"
    row = {"part": "validation", "case": "laplace2d", "status": "ok", "error": 0.03}
    write_rows(a, [dict(row, ppe_tol=1e-8), dict(row, ppe_tol=1e-6, error=0.04)])
    write_rows(b, [dict(row, ppe_tol=1e-6, error=0.05)])
    assert mod.main(["--merge", str(a), str(b), "--out", str(out)]) == 0
    got = {float(r["ppe_tol"]): float(r["error"]) for r in csv.DictReader(open(out))}
    assert got == {1e-8: 0.03, 1e-6: 0.05}
    assert (tmp_path / "m.png").exists()
