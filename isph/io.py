"""Run files: one HDF5 file per run, plus an XDMF sidecar that ParaView opens.

Layout (format ``isph-run``, version :data:`FORMAT_VERSION`)::

    /                       attrs: format, format_version, isph_version, git_revision,
                            scene, config_yaml (fully resolved), config_digest, dim,
                            status ('running' | 'ok' | 'unstable' | 'failed'), message,
                            resume_history (only when a resume changed the config)
    /frames/000000/         attrs: t [s], step, dt [s], complete (set last)
        x (N,d) [m]  v (N,d) [m/s]  p (N,) [Pa, virial-corrected]  p_raw (N,) [Pa]
        kind (N,) int8  id (N,) int64  a, a_star (N,d) [m/s²] (total and non-pressure accelerations, for restart)
        bodies/...          rigid-body state (when the scene has free solids)
    /log/<column>           one row per time step (t, dt, ppe_iterations, ppe_residual, …)

A frame is valid only when its ``complete`` attribute is set; the file is valid only
when ``status`` is not ``running``.  The file is flushed after every frame, so a run
killed at any moment leaves every complete frame readable and a status of
``running`` — it never looks finished.  ``--resume`` continues from the last complete
frame and refuses a file written by another scene, config or format version — except a
raised ``numerics.t_end`` (extend a run) and keys added to isph since the file was written
(they take their defaults), both recorded in ``resume_history`` (and in ``message`` while
the resumed run goes; :func:`resume_config_notes`).
"""
from __future__ import annotations

import json
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from . import __version__

FORMAT = "isph-run"
FORMAT_VERSION = 1
FRAME_FIELDS = ("x", "v", "p", "p_raw", "kind", "id", "a", "a_star")


class ResumeError(RuntimeError):
    """--resume refused: the file does not belong to this scene/config/format."""


def resume_config_notes(attrs, cfg, path="run file"):
    """What differs between a run file's config and ``cfg`` that --resume accepts, as a list
    of notes (empty: the same config); :class:`ResumeError` for anything else.

    Accepted: (a) ``numerics.t_end`` raised (the run is extended; frames and the last step
    land on multiples of ``output.every``, so a run extended from a t_end on that grid steps
    exactly as one run to the new t_end would); (b) keys added to isph after the file was
    written, which the file's config therefore lacks: its config is resolved again under
    today's schema, so they take their defaults — the notes name them.  Any other
    difference, a lowered t_end, or a file config that no longer resolves is refused."""
    import yaml

    from .config import Config, ConfigError, _flatten, resolve

    if attrs.get("config_digest") == cfg.digest():
        return []
    try:
        raw = yaml.safe_load(str(attrs["config_yaml"]))
        stored = resolve(raw)
    except (KeyError, yaml.YAMLError, ConfigError) as e:
        raise ResumeError(f"--resume: {path} was written with a config that does not resolve "
                          f"under this isph ({e})") from None
    notes = []
    t_old, t_new = stored["numerics.t_end"], cfg["numerics.t_end"]
    if t_new < t_old:
        raise ResumeError(f"--resume: numerics.t_end {t_new!r} is below the file's {t_old!r} "
                          f"(a resume can only extend a run)")
    values = dict(stored.values, **{"numerics.t_end": t_new})
    if Config(values).digest() != cfg.digest():
        def same(k):
            return (json.dumps(values.get(k), sort_keys=True, default=str)
                    == json.dumps(cfg.get(k), sort_keys=True, default=str))
        keys = sorted(k for k in set(values) | set(cfg.values) if not same(k))
        raise ResumeError(f"--resume: {path} was written with a different config "
                          f"(keys {', '.join(keys)}; digest {attrs.get('config_digest')} != "
                          f"{cfg.digest()})")
    if t_new != t_old:
        notes.append(f"numerics.t_end {t_old!r} -> {t_new!r} s")
    new_keys = sorted(set(cfg.values) - set(_flatten(raw or {})))
    if new_keys:
        notes.append("keys newer than the file took their defaults: " + ", ".join(new_keys))
    return notes


def git_revision():
    try:
        here = Path(__file__).resolve().parent
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here,
                             capture_output=True, text=True, timeout=5)
        rev = out.stdout.strip() or "unknown"
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=here, capture_output=True, text=True, timeout=5).stdout.strip()
        return rev + ("+dirty" if dirty else "")
    except Exception:
        return "unknown"


@dataclass
class Frame:
    t: float
    step: int
    dt: float
    x: np.ndarray
    v: np.ndarray
    p: np.ndarray
    kind: np.ndarray
    id: np.ndarray
    a: np.ndarray | None = None
    a_star: np.ndarray | None = None
    p_raw: np.ndarray | None = None
    bodies: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)  # scalar attrs (restart bookkeeping)


def _frame_names(f):
    if "frames" not in f:
        return []
    names = sorted(f["frames"].keys())
    return [n for n in names if f["frames"][n].attrs.get("complete", False)]


def _last_frame(f):
    """The last complete frame of an open run file, or None."""
    names = _frame_names(f)
    return _read_frame(f["frames"][names[-1]]) if names else None


class RunFile:
    """Writer for one run (create new, or reopen for --resume)."""

    def __init__(self, path, cfg, scene, dim, resume=False):
        self.path = Path(path)
        self.cfg = cfg
        if resume:
            if not self.path.exists():
                raise ResumeError(f"--resume: {self.path} does not exist")
            self.f = h5py.File(self.path, "r+")
            a = self.f.attrs
            if a.get("format") != FORMAT or int(a.get("format_version", -1)) != FORMAT_VERSION:
                raise ResumeError(f"--resume: {self.path} is not an isph run file of format "
                                  f"version {FORMAT_VERSION}")
            if a.get("scene") != scene:
                raise ResumeError(f"--resume: {self.path} was written by scene "
                                  f"{a.get('scene')!r}, not {scene!r}")
            notes = resume_config_notes(a, cfg, self.path)
            # drop incomplete frames (a kill during a write)
            for n in list(self.f["frames"].keys()):
                if not self.f["frames"][n].attrs.get("complete", False):
                    del self.f["frames"][n]
            a["status"] = "running"
            a["message"] = "resumed" + (f" ({'; '.join(notes)})" if notes else "")
            if notes:
                # the file now belongs to the config it is continued with; the history says
                # what changed on the way
                hist = str(a.get("resume_history", ""))
                a["resume_history"] = (hist + "\n" if hist else "") + "; ".join(notes)
                a["config_yaml"] = cfg.to_yaml()
                a["config_digest"] = cfg.digest()
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            tmp = self.path.with_suffix(self.path.suffix + ".part")
            self.f = h5py.File(tmp, "w")
            self.f.close()
            tmp.replace(self.path)
            self.f = h5py.File(self.path, "r+")
            a = self.f.attrs
            a["format"] = FORMAT
            a["format_version"] = FORMAT_VERSION
            a["isph_version"] = __version__
            a["git_revision"] = git_revision()
            a["scene"] = scene
            a["config_yaml"] = cfg.to_yaml()
            a["config_digest"] = cfg.digest()
            a["dim"] = int(dim)
            a["status"] = "running"
            a["message"] = ""
            self.f.create_group("frames")
            self.f.create_group("log")
        self.f.flush()

    # --- frames -----------------------------------------------------------------
    def n_frames(self):
        # counted once from the file, then kept: scanning every frame's attributes on
        # each call made writing n frames cost O(n²)
        if getattr(self, "_n_frames", None) is None:
            self._n_frames = len(_frame_names(self.f))
        return self._n_frames

    def last_frame(self):
        return _last_frame(self.f)

    def write_frame(self, fr: Frame):
        name = f"{self.n_frames():06d}"
        g = self.f["frames"].create_group(name)
        g.attrs["t"] = float(fr.t)
        g.attrs["step"] = int(fr.step)
        g.attrs["dt"] = float(fr.dt)
        for k, val in fr.extra.items():
            g.attrs["x_" + k] = val
        for k in FRAME_FIELDS:
            val = getattr(fr, k)
            if val is not None:
                g.create_dataset(k, data=val)
        if fr.bodies:
            b = g.create_group("bodies")
            for k, val in fr.bodies.items():
                b.create_dataset(k, data=np.asarray(val))
        g.attrs["complete"] = True
        self._n_frames = self.n_frames() + 1
        self.f.flush()
        self.write_xdmf(name)

    # --- per-step log --------------------------------------------------------------
    def append_log(self, rows: dict):
        """Append columns (equal-length 1-D arrays) to /log."""
        lg = self.f["log"]
        for k, vals in rows.items():
            vals = np.asarray(vals, dtype=np.float64)
            if k not in lg:
                lg.create_dataset(k, data=vals, maxshape=(None,), chunks=True)
            else:
                ds = lg[k]
                n0 = ds.shape[0]
                ds.resize((n0 + len(vals),))
                ds[n0:] = vals
        self.f.flush()

    def truncate_log(self, last_step):
        """On resume: drop log rows beyond ``last_step`` (written after the last frame)."""
        lg = self.f["log"]
        if "step" not in lg:
            return
        steps = lg["step"][:]
        keep = int(np.searchsorted(steps, last_step, side="right"))
        for k in lg:
            lg[k].resize((keep,))

    def finish(self, status, message=""):
        self.f.attrs["status"] = status
        self.f.attrs["message"] = message
        self.f.flush()
        self.f.close()

    def close(self):
        try:
            self.f.close()
        except Exception:
            pass

    def write_xdmf(self, new_frame=None):
        # the <Grid> of every frame is cached: rebuilding them all from the file after
        # each frame made writing n frames cost O(n²) (10 s of a 13 s run at 165 frames)
        if getattr(self, "_grids", None) is None or new_frame is None:
            self._grids = _xdmf_grids(self.path, self.f)
        else:
            g = self.f["frames"][new_frame]
            self._grids.append(_xdmf_grid(self.path.name, new_frame, g["x"].shape[0],
                                          g.attrs["t"], int(self.f.attrs["dim"])))
        _xdmf_write(self.path, self._grids)


def _read_frame(g):
    kw = {k: g[k][()] for k in FRAME_FIELDS if k in g}
    bodies = {k: g["bodies"][k][()] for k in g["bodies"]} if "bodies" in g else {}
    extra = {k[2:]: g.attrs[k] for k in g.attrs if k.startswith("x_")}
    return Frame(t=float(g.attrs["t"]), step=int(g.attrs["step"]), dt=float(g.attrs["dt"]),
                 bodies=bodies, extra=extra, **kw)


def read_frames(path, every=1):
    """Yield the complete frames of a run file (attributes t, x, v, p, kind, id, …)."""
    with h5py.File(path, "r") as f:
        for n in _frame_names(f)[::every]:
            yield _read_frame(f["frames"][n])


def read_last_frame(path):
    """The last complete frame of a run file (None if it has none)."""
    with h5py.File(path, "r") as f:
        return _last_frame(f)


def read_meta(path):
    """Root attributes and the per-step log of a run file."""
    with h5py.File(path, "r") as f:
        meta = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
        meta["log"] = {k: f["log"][k][()] for k in f["log"]} if "log" in f else {}
        meta["n_frames"] = len(_frame_names(f))
    return meta


def read_config(path):
    import yaml
    with h5py.File(path, "r") as f:
        return yaml.safe_load(f.attrs["config_yaml"])


def _xdmf_grid(h5name, n, N, t, dim):
    """The XDMF <Grid> of frame ``n`` (N particles at time t)."""
    base = f"{h5name}:/frames/{n}"
    geom = "XY" if dim == 2 else "XYZ"
    return "\n".join([
        f'<Grid Name="frame{n}" GridType="Uniform">',
        f'<Time Value="{t:.12g}"/>',
        f'<Topology TopologyType="Polyvertex" NumberOfElements="{N}"/>',
        f'<Geometry GeometryType="{geom}"><DataItem Dimensions="{N} {dim}" '
        f'NumberType="Float" Precision="8" Format="HDF">{base}/x</DataItem></Geometry>',
        f'<Attribute Name="velocity" AttributeType="Vector" Center="Node">'
        f'<DataItem Dimensions="{N} {dim}" NumberType="Float" Precision="8" '
        f'Format="HDF">{base}/v</DataItem></Attribute>',
        f'<Attribute Name="pressure" AttributeType="Scalar" Center="Node">'
        f'<DataItem Dimensions="{N}" NumberType="Float" Precision="8" '
        f'Format="HDF">{base}/p</DataItem></Attribute>',
        f'<Attribute Name="kind" AttributeType="Scalar" Center="Node">'
        f'<DataItem Dimensions="{N}" NumberType="Int" Precision="1" '
        f'Format="HDF">{base}/kind</DataItem></Attribute>',
        f'<Attribute Name="id" AttributeType="Scalar" Center="Node">'
        f'<DataItem Dimensions="{N}" NumberType="Int" Precision="8" '
        f'Format="HDF">{base}/id</DataItem></Attribute>',
        "</Grid>"])


def _xdmf_write(h5path, grids):
    parts = ['<?xml version="1.0" ?>', '<Xdmf Version="3.0">', "<Domain>",
             '<Grid Name="particles" GridType="Collection" CollectionType="Temporal">']
    parts += grids
    parts += ["</Grid>", "</Domain>", "</Xdmf>"]
    Path(h5path).with_suffix(".xdmf").write_text("\n".join(parts) + "\n")


def _xdmf_grids(h5path, f):
    h5name = Path(h5path).name
    dim = int(f.attrs["dim"])
    return [_xdmf_grid(h5name, n, f["frames"][n]["x"].shape[0], f["frames"][n].attrs["t"], dim)
            for n in _frame_names(f)]


def write_xdmf(h5path, f):
    """XDMF 3 sidecar: a temporal collection of Polyvertex grids, one per frame."""
    _xdmf_write(h5path, _xdmf_grids(h5path, f))
