"""Run-file structure, XDMF sidecar, interrupted runs, and bitwise restart."""
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

from isph.io import FORMAT_VERSION, read_frames, read_meta

ROOT = Path(__file__).resolve().parents[1]
SCENE = str(ROOT / "config/scenes/elliptical_drop.yaml")
SETS = ["--set", "numerics.dx=0.1", "--set", "numerics.h_ratio=2.0", "--set",
        "output.every=0.0015"]


def _isph(args, env=None):
    e = dict(os.environ, NUMBA_NUM_THREADS="1", HDF5_USE_FILE_LOCKING="FALSE")
    e.update(env or {})
    return subprocess.run([sys.executable, "-m", "isph.cli", *args], capture_output=True,
                          text=True, env=e, timeout=600)


def test_structure_and_xdmf(tmp_path):
    out = tmp_path / "r.h5"
    r = _isph(["run", SCENE, *SETS, "-o", str(out), "-q"])
    assert r.returncode == 0, r.stderr
    meta = read_meta(out)
    assert meta["status"] == "ok" and meta["format"] == "isph-run"
    assert meta["format_version"] == FORMAT_VERSION
    assert "numerics" in meta["config_yaml"] and meta["git_revision"]
    frames = list(read_frames(out))
    assert len(frames) == meta["n_frames"] == 6  # t = 0, 0.0015, …, 0.0075
    for fr in frames:
        n = len(fr.p)
        assert fr.x.shape == (n, 2) and fr.v.shape == (n, 2) and fr.kind.shape == (n,)
    assert [fr.t for fr in frames] == pytest.approx([0, 0.0015, 0.003, 0.0045, 0.006, 0.0075])
    assert len(meta["log"]["ppe_iterations"]) == frames[-1].step
    root = ET.parse(out.with_suffix(".xdmf")).getroot()
    grids = root.findall(".//Grid[@GridType='Uniform']")
    assert len(grids) == 6
    ref = grids[-1].find("Geometry/DataItem").text
    fname, path = ref.split(":")
    assert fname == out.name
    with h5py.File(out) as f:
        assert f[path].shape == frames[-1].x.shape


def test_killed_run_does_not_look_complete_and_resumes_bitwise(tmp_path):
    full = tmp_path / "full.h5"
    part = tmp_path / "part.h5"
    r = _isph(["run", SCENE, *SETS, "-o", str(full), "-q"])
    assert r.returncode == 0, r.stderr
    r = _isph(["run", SCENE, *SETS, "-o", str(part), "-q"],
              env={"ISPH_FAULT_KILL_AFTER_FRAME": "3"})
    assert r.returncode == -9  # SIGKILL
    meta = read_meta(part)
    assert meta["status"] == "running" and meta["n_frames"] == 3
    r = _isph(["run", SCENE, *SETS, "-o", str(part), "-q", "--resume"])
    assert r.returncode == 0, r.stderr
    a = list(read_frames(full))
    b = list(read_frames(part))
    assert len(a) == len(b)
    for fa, fb in zip(a, b):
        assert fa.step == fb.step and fa.t == fb.t
        for k in ("x", "v", "p", "a"):
            assert np.array_equal(getattr(fa, k), getattr(fb, k)), k  # bitwise
    la, lb = read_meta(full)["log"], read_meta(part)["log"]
    assert np.array_equal(la["step"], lb["step"]) and np.array_equal(la["t"], lb["t"])


def test_resume_refuses_other_config(tmp_path):
    out = tmp_path / "r.h5"
    assert _isph(["run", SCENE, *SETS, "-o", str(out), "-q"]).returncode == 0
    r = _isph(["run", SCENE, *SETS, "--set", "numerics.h_ratio=2.5", "-o", str(out), "-q",
               "--resume"])
    assert r.returncode == 5 and "different config" in r.stderr
    hs = str(ROOT / "config/scenes/hydrostatic_tank.yaml")
    r = _isph(["run", hs, "-o", str(out), "-q", "--resume"])
    assert r.returncode == 5 and "scene" in r.stderr


def resume_from_second_frame(cfg, a, b):
    """Copy run file ``a`` to ``b``, keep its first two frames, resume ``b`` to the end;
    the last frames of both."""
    import shutil

    from isph.run import run
    shutil.copy(a, b)
    with h5py.File(b, "r+") as f:
        for n in sorted(f["frames"])[2:]:
            del f["frames"][n]
    assert run(cfg, out=str(b), resume=True, progress=False)[0] == "ok"
    return list(read_frames(a))[-1], list(read_frames(b))[-1]


def test_resume_keeps_the_auto_preconditioner(tmp_path, monkeypatch):
    """numerics.preconditioner auto: a run that has moved to the deflated solve resumes
    deflated (the frame records it), so the resumed run stays bitwise identical.  The
    switch threshold is lowered so that this small drop (~15 Jacobi iterations) switches
    after its first solve; resuming on Jacobi would change the last bits of the next
    pressure."""
    from isph import config, pressure
    from isph.run import run
    monkeypatch.setitem(pressure.AUTO_SWITCH_ITERATIONS, 2, 3)
    raw = {"scene": "oscillating_drop", "dim": 2,
           "numerics": {"dx": 0.2, "h_ratio": 3.0, "t_end": 0.6},
           "output": {"every": 0.15, "progress": False}}
    cfg = config.resolve(raw)
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    assert run(cfg, out=str(a), progress=False)[0] == "ok"
    assert read_meta(a)["log"]["ppe_deflated"][-1] == 1.0
    fa, fb = resume_from_second_frame(cfg, a, b)
    assert fa.step == fb.step
    for k in ("x", "v", "p", "a"):
        assert np.array_equal(getattr(fa, k), getattr(fb, k)), k


def _cfg(**over):
    from isph import config
    base = {"numerics.dx": 0.1, "numerics.h_ratio": 2.0, "output.every": 0.0015}
    return config.load(SCENE, dict(base, **over))


def test_resume_extends_t_end_bitwise(tmp_path):
    """A finished run resumed with a larger numerics.t_end (on the output grid) ends
    bitwise where one run to that t_end ends; the file then carries the new config and
    says what changed."""
    from isph.run import run
    full, ext = tmp_path / "full.h5", tmp_path / "ext.h5"
    assert run(_cfg(), out=str(full), progress=False)[0] == "ok"
    assert run(_cfg(**{"numerics.t_end": 0.0045}), out=str(ext), progress=False)[0] == "ok"
    assert read_meta(ext)["n_frames"] == 4
    assert run(_cfg(), out=str(ext), resume=True, progress=False)[0] == "ok"
    a, b = list(read_frames(full)), list(read_frames(ext))
    assert [f.step for f in a] == [f.step for f in b]
    for k in ("x", "v", "p", "a"):
        assert np.array_equal(getattr(a[-1], k), getattr(b[-1], k)), k
    meta = read_meta(ext)
    assert meta["config_digest"] == _cfg().digest()
    with h5py.File(ext) as f:
        hist = str(f.attrs["resume_history"])
    assert "numerics.t_end 0.0045 -> 0.0075" in hist
    assert meta["status"] == "ok"
    assert np.array_equal(read_meta(full)["log"]["t"], meta["log"]["t"])


def test_t_end_off_the_frame_grid_is_the_last_frame_and_resumes_on_the_grid(tmp_path):
    """t_end not a whole number of output.every: the state at t_end is written as the
    last frame (it used to be dropped), and a run resumed from it to a longer t_end
    writes its next frame on the grid, not one frame late."""
    from isph.run import run
    out = tmp_path / "r.h5"
    assert run(_cfg(**{"numerics.t_end": 0.0036}), out=str(out), progress=False)[0] == "ok"
    t = [f.t for f in read_frames(out)]
    assert np.allclose(t, [0.0, 0.0015, 0.003, 0.0036], rtol=0, atol=1e-12), t
    assert read_meta(out)["log"]["t"][-1] == pytest.approx(0.0036, abs=1e-12)
    assert run(_cfg(), out=str(out), resume=True, progress=False)[0] == "ok"
    t = [f.t for f in read_frames(out)]
    assert np.allclose(t, [0.0, 0.0015, 0.003, 0.0036, 0.0045, 0.006, 0.0075], rtol=0,
                       atol=1e-12), t


def test_t_end_a_hair_past_a_frame_takes_its_place_without_a_sliver_step(tmp_path):
    """t_end 1e-8 s past the frame at 0.0075 s (steps ≈ 1e-4 s): the run ends at t_end in
    whole steps and writes it in the frame's place.  It used to land on the frame and then
    take a 1e-8 s step, which the time-step collapse guard stopped as 'unstable' (and a
    1e-6 s sliver gave a last frame with 150x the pressure range)."""
    from isph.run import run
    out = tmp_path / "r.h5"
    t_end = 0.0075 + 1e-8
    assert run(_cfg(**{"numerics.t_end": t_end}), out=str(out), progress=False)[0] == "ok"
    t = [f.t for f in read_frames(out)]
    assert np.allclose(t, [0.0, 0.0015, 0.003, 0.0045, 0.006, t_end], rtol=0, atol=1e-15), t
    meta = read_meta(out)
    assert meta["status"] == "ok"
    assert np.min(meta["log"]["dt"]) > 0.1 * np.median(meta["log"]["dt"])


def test_resume_refuses_a_lower_t_end_and_names_changed_keys(tmp_path):
    from isph.io import ResumeError
    from isph.run import run
    out = tmp_path / "r.h5"
    assert run(_cfg(**{"numerics.t_end": 0.003}), out=str(out), progress=False)[0] == "ok"
    with pytest.raises(ResumeError, match="numerics.t_end"):
        run(_cfg(**{"numerics.t_end": 0.0015}), out=str(out), resume=True, progress=False)
    with pytest.raises(ResumeError, match=r"keys numerics\.h_ratio;"):
        run(_cfg(**{"numerics.h_ratio": 2.5, "numerics.t_end": 0.003}), out=str(out),
            resume=True, progress=False)


def test_resume_of_a_file_older_than_a_config_key(tmp_path):
    """A file written before a key existed (its stored config lacks it) resumes with the
    key at its default, and says so; the same file with that key set otherwise is
    refused."""
    import yaml

    from isph.io import ResumeError
    from isph.run import run
    out = tmp_path / "old.h5"
    cfg = _cfg(**{"numerics.t_end": 0.003})
    assert run(cfg, out=str(out), progress=False)[0] == "ok"
    with h5py.File(out, "r+") as f:  # make it look written before wall.adhesion_points
        c = yaml.safe_load(f.attrs["config_yaml"])
        del c["wall"]["adhesion_points"]
        f.attrs["config_yaml"] = yaml.safe_dump(c)
        f.attrs["config_digest"] = "0123456789abcdef"
    with pytest.raises(ResumeError, match="wall.adhesion_points"):
        run(_cfg(**{"numerics.t_end": 0.003, "wall.adhesion_points": 4}), out=str(out),
            resume=True, progress=False)
    assert run(cfg, out=str(out), resume=True, progress=False)[0] == "ok"
    with h5py.File(out) as f:
        assert "took their defaults: wall.adhesion_points" in str(f.attrs["resume_history"])
        assert f.attrs["config_digest"] == cfg.digest()
