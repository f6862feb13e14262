"""benchmarks/pysph_compare.py: the PySPH environment it installs for itself (no PySPH
is installed here: the installer's commands are checked, not run)."""
import os
from types import SimpleNamespace

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "benchmarks", "pysph_compare.py")


class FakeRun:
    """subprocess.run stand-in: ``import pysph`` succeeds once ``installed``."""

    def __init__(self, installed=False, fail=None):
        self.calls, self.installed, self.fail = [], installed, fail

    def __call__(self, cmd, **kw):
        self.calls.append(cmd)
        if cmd[-2:] == ["-c", "import pysph"]:
            return SimpleNamespace(returncode=0 if self.installed else 1)
        if self.fail and self.fail in cmd:
            return SimpleNamespace(returncode=3)
        if "install" in cmd:
            self.installed = True
        return SimpleNamespace(returncode=0)


def test_an_environment_inside_the_repository_is_refused(script):
    with pytest.raises(ValueError, match="inside the repository"):
        script.pysph_python(script.ROOT / "pysph_env", run=FakeRun())
    with pytest.raises(SystemExit):
        script.main(["--pysph-venv", str(script.ROOT / "x"), "--isph-dx", "0.1"])


def test_an_existing_environment_is_used_as_it_is(script, tmp_path):
    (tmp_path / "bin").mkdir()
    (tmp_path / "bin" / "python").write_text("")
    run = FakeRun(installed=True)
    assert script.pysph_python(tmp_path, run=run) == str(tmp_path / "bin" / "python")
    assert len(run.calls) == 1  # the import check only: nothing installed


def test_a_missing_environment_is_created_and_pinned(script, tmp_path):
    run = FakeRun()
    py = script.pysph_python(tmp_path / "env", run=run)
    assert py == str(tmp_path / "env" / "bin" / "python")
    venv, pip, check = run.calls
    assert venv[1:] == ["-m", "venv", str(tmp_path / "env")]
    assert pip[0] == py and "install" in pip and script.PYSPH_REQUIREMENT in pip
    assert script.PYSPH_REQUIREMENT == "pysph==1.0b2"
    assert check[-1] == "import pysph"


def test_a_failed_install_raises(script, tmp_path):
    with pytest.raises(RuntimeError, match="install failed"):
        script.pysph_python(tmp_path / "env", run=FakeRun(fail="install"))


def test_python_and_venv_together_are_refused(script, tmp_path):
    with pytest.raises(SystemExit):
        script.main(["--pysph-python", "/usr/bin/python3", "--pysph-venv", str(tmp_path)])
