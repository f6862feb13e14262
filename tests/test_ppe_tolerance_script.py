"""benchmarks/ppe_tolerance.py: its argument checks and the --merge of earlier outputs
(the runs themselves are the benchmark's, not a test's)."""
import csv
import os

import pytest

from isph.bench import write_rows

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "benchmarks", "ppe_tolerance.py")


def test_tolerances_are_checked(script):
    assert script.parse_tols("1e-8,1e-6") == [1e-8, 1e-6]
    for bad in ("2", "0", "-1e-6", "abc", "1e-8,,1e-6"):
        with pytest.raises(ValueError, match="--tols"):
            script.parse_tols(bad)


def test_unknown_case_and_part_are_named(script, capsys):
    with pytest.raises(SystemExit):
        script.main(["--cases", "nodrop", "--parts", "validation"])
    assert "nodrop" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        script.main(["--parts", "validation,speed"])
    assert "speed" in capsys.readouterr().err


def test_merge_lets_a_later_file_replace_a_row(script, tmp_path):
    a, b, out = tmp_path / "a.csv", tmp_path / "b.csv", tmp_path / "m.csv"
    row = {"part": "validation", "case": "laplace2d", "status": "ok", "error": 0.03}
    write_rows(a, [dict(row, ppe_tol=1e-8), dict(row, ppe_tol=1e-6, error=0.04)])
    write_rows(b, [dict(row, ppe_tol=1e-6, error=0.05)])
    assert script.main(["--merge", str(a), str(b), "--out", str(out)]) == 0
    got = {float(r["ppe_tol"]): float(r["error"]) for r in csv.DictReader(open(out))}
    assert got == {1e-8: 0.03, 1e-6: 0.05}
    assert (tmp_path / "m.png").exists()
