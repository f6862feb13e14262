"""Drop shape and oscillation metrics (paper §3.1, Eqs. 26–27).

Pure numpy/scipy functions on plain arrays, SI units.  Positions ``x`` are ``(N, d)``
arrays with ``d = 2`` or ``3``; the last axis is vertical.

* :func:`drop_axes` — semi-axes along the coordinate axes, from second moments and from
  the extent.
* :func:`equivalent_radius` — radius of the equal-area circle / equal-volume sphere.
* :func:`rayleigh_period`, :func:`sigma_from_period` — mode-2 period of an inviscid drop
  (Rayleigh 1879; paper Eqs. 26–27) and its inverse.
* :func:`oscillation_period` — period of a time series, from the FFT peak and from zero
  crossings, each with an uncertainty; refuses records that are too short.
* :func:`decay_rate`, :func:`lamb_decay_rate` — envelope decay rate and the weak-viscosity
  Lamb reference.
* :func:`damped_sine_fit` — period and decay rate together from one damped sine fitted to
  the whole record (reads strongly damped records that the FFT peak biases).
* :func:`friction_fit`, :func:`friction_oscillator` — an oscillator with viscous and dry
  (Coulomb) friction fitted to a record: tells an exponential decay from the arithmetic
  one and the arrest of a medium with a yield stress.
* :func:`overdamped` — does the signal fail to complete one oscillation (paper Fig. 4c)?

A note on the mode-2 signal: a semi-axis a(t) of a drop oscillating in mode 2 goes through
one full cycle per period of the shape (long along x → long along y → long along x), so
the period of a(t) *is* the mode-2 period of Eqs. 26–27.

The small ``_check_*`` validators at the top are shared by the other ``isph.measure``
modules.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np
from scipy import optimize as _optimize


# --------------------------------------------------------------------------------------
# input validation shared by isph.measure.*
# --------------------------------------------------------------------------------------
def _check_dim(dim):
    if isinstance(dim, bool) or dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    return int(dim)


def _check_positions(x, name="x", min_rows=1):
    """(N, d) float array, d in {2, 3}, all finite, N >= min_rows."""
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a numeric (N, d) array: {exc}") from None
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise ValueError(f"{name} must be an (N, d) array with d = 2 or 3, got shape {a.shape}")
    if a.shape[0] < min_rows:
        raise ValueError(f"{name} needs at least {min_rows} particle(s), got {a.shape[0]}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values (NaN or inf)")
    return a


def _check_finite(value, name):
    """Finite float (or array of floats)."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numeric, got {value!r}") from None
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return a


def _check_positive(value, name):
    """Finite, strictly positive float (or array of them)."""
    a = _check_finite(value, name)
    if a.size == 0 or not np.all(a > 0):
        raise ValueError(f"{name} must be positive, got {value!r}")
    return a


def _scalar(a):
    """Return a Python float for 0-d input, the array otherwise."""
    a = np.asarray(a, dtype=float)
    return float(a) if a.ndim == 0 else a


def _check_series(t, y, name="signal", min_len=8):
    """1-D strictly increasing finite t and finite y of the same length."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"t must be a 1-D array, got shape {t.shape}")
    if y.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array, got shape {y.shape}")
    if t.shape != y.shape:
        raise ValueError(f"t and {name} must have the same length, got {t.size} and {y.size}")
    if t.size < min_len:
        raise ValueError(f"{name} needs at least {min_len} samples, got {t.size}")
    if not np.all(np.isfinite(t)):
        raise ValueError("t contains non-finite values (NaN or inf)")
    if not np.all(np.isfinite(y)):
        raise ValueError(f"{name} contains non-finite values (NaN or inf)")
    if not np.all(np.diff(t) > 0):
        raise ValueError("t must be strictly increasing")
    return t, y


# --------------------------------------------------------------------------------------
# drop geometry
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DropAxes:
    """Semi-axes of a drop along the coordinate axes [m].

    ``moments[k]``: from the second moment about the centroid (uniform ellipse/ellipsoid);
    ``extent[k]``: half of (max − min) along axis k; ``centroid``: mean position.
    """

    centroid: np.ndarray
    moments: np.ndarray
    extent: np.ndarray


def drop_axes(x, dx=None):
    """Semi-axes of a drop along each coordinate axis, two ways.

    From second moments about the centroid c, with ⟨·⟩ the particle average:

    * 2D, uniform ellipse:   a_k = 2 √⟨(x_k − c_k)²⟩      (⟨x²⟩ = a²/4)
    * 3D, uniform ellipsoid: a_k = √(5 ⟨(x_k − c_k)²⟩)    (⟨x²⟩ = a²/5)

    From the extent: a_k = (max x_k − min x_k) / 2.

    Parameters
    ----------
    x : (N, d) array [m]
        Particle positions, d = 2 or 3.
    dx : float, optional [m]
        Particle spacing.  If given, each particle is taken as a cell of side dx: the
        extent gains dx/2 (the outer particles' centres lie dx/2 inside the outline) and
        the second moment gains dx²/12 (the moment of a cell about its centre).  Leave it
        out for the raw particle-centre values.

    Returns
    -------
    DropAxes
        ``centroid``, ``moments`` and ``extent``, each a length-d array.

    Notes
    -----
    The axes are the *coordinate* axes, not principal axes: this is what an ellipse
    aligned with x and y oscillating in mode 2 needs.  Moments of the shrinking axis read
    a few per cent high when particles crowd at the free surface (PySPH elliptical drop,
    REFERENCES.md); the extent is sensitive to single stray particles.
    """
    x = _check_positions(x, min_rows=2)
    d = x.shape[1]
    c = x.mean(axis=0)
    m2 = ((x - c) ** 2).mean(axis=0)
    half = 0.5 * (x.max(axis=0) - x.min(axis=0))
    if dx is not None:
        dx = float(_check_positive(dx, "dx"))
        m2 = m2 + dx * dx / 12.0
        half = half + 0.5 * dx
    semi = 2.0 * np.sqrt(m2) if d == 2 else np.sqrt(5.0 * m2)
    return DropAxes(centroid=c, moments=semi, extent=half)


def equivalent_radius(n_particles, dx, dim):
    """Radius of the circle (2D) / sphere (3D) with the particles' area / volume [m].

    2D: π R² = N Δx²  →  R = Δx √(N/π);  3D: (4/3) π R³ = N Δx³  →  R = Δx (3N/(4π))^(1/3).

    Parameters
    ----------
    n_particles : int  (number of liquid particles, > 0)
    dx : float [m]     (particle spacing; each particle has volume Δx^d)
    dim : 2 or 3
    """
    dim = _check_dim(dim)
    n = _check_positive(n_particles, "n_particles")
    dx = _check_positive(dx, "dx")
    vol = n * dx**dim
    r = np.sqrt(vol / np.pi) if dim == 2 else np.cbrt(3.0 * vol / (4.0 * np.pi))
    return _scalar(r)


def rayleigh_period(R, rho, sigma, dim):
    """Mode-2 oscillation period of an inviscid drop [s].

    2D (cylinder, paper Eq. 26):  T = 2π √(ρ R³ / (6 σ))      (ω² = 6σ/(ρR³))
    3D (sphere,   paper Eq. 27):  T = π  √(ρ R³ / (2 σ))      (ω² = 8σ/(ρR³))

    Rayleigh (1879); Nugent & Posch (2000) for 2D.  R is the radius of the equal-area
    circle / equal-volume sphere (:func:`equivalent_radius`).

    Parameters
    ----------
    R : float [m];  rho : float [kg/m³];  sigma : float [N/m]
    dim : 2 or 3
    """
    dim = _check_dim(dim)
    R = _check_positive(R, "R")
    rho = _check_positive(rho, "rho")
    sigma = _check_positive(sigma, "sigma")
    if dim == 2:
        T = 2.0 * np.pi * np.sqrt(rho * R**3 / (6.0 * sigma))
    else:
        T = np.pi * np.sqrt(rho * R**3 / (2.0 * sigma))
    return _scalar(T)


def sigma_from_period(T, R, rho, dim):
    """Surface tension from a measured mode-2 period [N/m]; inverse of :func:`rayleigh_period`.

    2D: σ = 2π² ρ R³ / (3 T²)  (from Eq. 26);  3D: σ = π² ρ R³ / (2 T²)  (from Eq. 27).
    """
    dim = _check_dim(dim)
    T = _check_positive(T, "T")
    R = _check_positive(R, "R")
    rho = _check_positive(rho, "rho")
    if dim == 2:
        s = 2.0 * np.pi**2 * rho * R**3 / (3.0 * T**2)
    else:
        s = np.pi**2 * rho * R**3 / (2.0 * T**2)
    return _scalar(s)


# --------------------------------------------------------------------------------------
# time series
# --------------------------------------------------------------------------------------
class OscillationNotMeasurable(ValueError):
    """Raised when a record is too short / too damped to give a period or decay rate."""


def _centred(t, y, reference, detrend):
    """Signal about its equilibrium: y − reference, or detrended ('constant'/'linear')."""
    if reference is not None:
        return y - float(_check_finite(reference, "reference"))
    if detrend not in ("constant", "linear"):
        raise ValueError(f"detrend must be 'constant' or 'linear', got {detrend!r}")
    if detrend == "constant":
        return y - y.mean()
    # least-squares line in t (works for non-uniform t)
    A = np.vstack([t - t.mean(), np.ones_like(t)]).T
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    return y - A @ coef


def _centred_series(t, signal, reference, detrend, hysteresis):
    """(t, s, hysteresis): the checked series centred on its equilibrium (:func:`_centred`)
    and the checked Schmitt-trigger fraction — the common start of the period, decay, fit
    and over-damping functions below."""
    t, y = _check_series(t, signal)
    return t, _centred(t, y, reference, detrend), _check_fraction(hysteresis, "hysteresis")


def _check_fraction(value, name, lo=0.0, hi=1.0):
    v = float(_check_finite(value, name))
    if not lo <= v < hi:
        raise ValueError(f"{name} must be in [{lo}, {hi}), got {value!r}")
    return v


def _crossings(t, s, hysteresis):
    """Zero crossings of s with a Schmitt trigger of half-width hysteresis·max|s|.

    A crossing is counted only when s goes from below −band to above +band (rising, +1)
    or the reverse (falling, −1); its time is the mean of the linearly interpolated sign
    changes between those two samples (one for a clean signal).

    Returns (times, directions) as arrays.
    """
    band = hysteresis * np.max(np.abs(s))
    state = np.where(s > band, 1, np.where(s < -band, -1, 0))
    out = np.nonzero(state)[0]
    if out.size < 2:
        return np.empty(0), np.empty(0, dtype=int)
    st = state[out]
    k = np.nonzero(st[1:] != st[:-1])[0]
    if k.size == 0:
        return np.empty(0), np.empty(0, dtype=int)
    a, b, direction = out[k], out[k + 1], st[k + 1]
    pos = s >= 0
    raw = np.nonzero(pos[1:] != pos[:-1])[0]  # sign change between raw and raw+1
    s0, s1 = s[raw], s[raw + 1]
    tz = t[raw] + (t[raw + 1] - t[raw]) * s0 / (s0 - s1)
    cs = np.concatenate([[0.0], np.cumsum(tz)])
    lo = np.searchsorted(raw, a, side="left")
    hi = np.searchsorted(raw, b, side="left")
    times = (cs[hi] - cs[lo]) / (hi - lo)
    return times, direction.astype(int)


def _same_direction_periods(times, direction):
    up = times[direction > 0]
    dn = times[direction < 0]
    return np.concatenate([np.diff(up), np.diff(dn)])


def _uniform(t, y):
    """(t, y) on a uniform grid with the same number of samples (linear interpolation)."""
    dt = np.diff(t)
    if np.max(np.abs(dt - np.median(dt))) <= 1e-6 * np.median(dt):
        return t, y
    tu = np.linspace(t[0], t[-1], t.size)
    return tu, np.interp(tu, t, y)


class _Status:
    """``ok``: the result's ``status`` is 'ok' (shared by the result classes below)."""

    @property
    def ok(self):
        return self.status == "ok"


@dataclass(frozen=True)
class PeriodResult(_Status):
    """Oscillation period of a signal [s].

    status : 'ok' or 'insufficient' (then every period is NaN and ``message`` says why)
    period, period_err : the recommended estimate (zero crossings when at least two
        same-direction spacings exist, otherwise FFT) and its uncertainty
    period_fft, period_fft_err : FFT-peak estimate and its uncertainty
    period_zc, period_zc_err : zero-crossing estimate and its standard error
    n_crossings : zero crossings counted (Schmitt trigger)
    n_periods : duration / period, the number of periods visible in the record
    """

    status: str
    period: float
    period_err: float
    period_fft: float
    period_fft_err: float
    period_zc: float
    period_zc_err: float
    n_crossings: int
    n_periods: float
    message: str = ""

    @property
    def frequency(self):
        """1/period [Hz]."""
        return 1.0 / self.period


def _insufficient(msg, strict, n_cross=0, n_periods=np.nan):
    if strict:
        raise OscillationNotMeasurable(msg)
    nan = float("nan")
    return PeriodResult("insufficient", nan, nan, nan, nan, nan, nan, int(n_cross),
                        float(n_periods), msg)


def oscillation_period(t, signal, *, reference=None, detrend="constant", pad_factor=16,
                       min_periods=1.5, hysteresis=0.1, band=None, strict=True):
    """Period of an oscillating signal from the FFT peak and from zero crossings [s].

    1. Centre the signal: subtract ``reference`` (e.g. the equivalent radius R for a drop
       semi-axis) if given, else remove the mean (``detrend='constant'``) or a fitted line
       (``detrend='linear'``).
    2. Zero crossings (Schmitt trigger of half-width ``hysteresis``·max|s|, linear
       interpolation between samples): T_zc = mean spacing of same-direction crossings
       (rising→rising and falling→falling pooled); uncertainty = standard error of that
       mean, std/√n (n ≥ 2; floored at 1 % of the sample spacing; with a single spacing
       it is √((T_fft − T_zc)² + Δt²)).  Pooling both directions cancels, to first order, the shift
       of crossing times caused by an offset in the removed mean.
    3. FFT: resample to a uniform grid if t is non-uniform, zero-pad to ≥ ``pad_factor``×
       the record length (next power of two), take |X(f)|, find its maximum for
       f ≥ 1/duration (or inside ``band = (f_lo, f_hi)`` [Hz]) and refine it with a
       parabola through the three bins around it.  Uncertainty
       δT_fft = √(δT_bin² + (T_fft − T_zc)²), with δT_bin = T²·δf/2 half a padded bin:
       padding does not add information, so the disagreement with the independent
       zero-crossing estimate is the honest part (a short rectangular record biases the
       peak through the leakage of the negative-frequency image).

    Parameters
    ----------
    t : (n,) array [s], strictly increasing (non-uniform allowed)
    signal : (n,) array (any unit)
    reference : float, optional — equilibrium value to subtract instead of detrending
    detrend : 'constant' | 'linear'
    pad_factor : int ≥ 1 — zero padding factor for the FFT
    min_periods : float — fewer visible periods than this (duration/T), or fewer than one
        same-direction pair of crossings, means the period cannot be measured
    hysteresis : float in [0, 1) — Schmitt-trigger half-width as a fraction of max|s|
    band : (f_lo, f_hi) [Hz], optional — FFT search band
    strict : bool — raise :class:`OscillationNotMeasurable` (a ValueError) when the
        period cannot be measured (default); if False return ``status='insufficient'``
        with NaN periods instead.  Never returns a number it could not measure.

    Returns
    -------
    PeriodResult
    """
    t, s, hysteresis = _centred_series(t, signal, reference, detrend, hysteresis)
    pad_factor = int(_check_positive(pad_factor, "pad_factor"))
    min_periods = float(_check_positive(min_periods, "min_periods"))
    if not np.any(s != 0):
        return _insufficient("signal is constant after centring: no oscillation", strict)
    duration = t[-1] - t[0]

    # 2. zero crossings
    times, direction = _crossings(t, s, hysteresis)
    periods = _same_direction_periods(times, direction)
    n_cross = times.size
    if periods.size == 0:
        return _insufficient(
            f"only {n_cross} zero crossing(s) without a same-direction pair: less than one "
            "oscillation is visible, the period cannot be measured", strict, n_cross)
    T_zc = float(periods.mean())
    dt_med = float(np.median(np.diff(t)))
    if periods.size > 1:
        # standard error of the mean spacing, floored at 1 % of a sample spacing (timing
        # resolution of the interpolated crossings) so that a perfect record is not ±0
        T_zc_err = float(np.hypot(periods.std(ddof=1) / np.sqrt(periods.size), 0.01 * dt_med))
    else:
        T_zc_err = np.nan

    # 3. FFT peak
    tu, su = _uniform(t, s)
    dt = tu[1] - tu[0]
    nfft = 1 << int(np.ceil(np.log2(pad_factor * su.size)))
    spec = np.abs(np.fft.rfft(su, n=nfft))
    freq = np.fft.rfftfreq(nfft, d=dt)
    if band is None:
        f_lo, f_hi = 1.0 / duration, np.inf
    else:
        f_lo, f_hi = (float(v) for v in _check_finite(band, "band"))
        if not 0 <= f_lo < f_hi:
            raise ValueError(f"band must be (f_lo, f_hi) with 0 <= f_lo < f_hi, got {band!r}")
    sel = np.nonzero((freq >= f_lo) & (freq <= f_hi))[0]
    sel = sel[(sel > 0) & (sel < freq.size - 1)]
    if sel.size == 0:
        return _insufficient("no FFT bins inside the search band", strict, n_cross)
    k = sel[np.argmax(spec[sel])]
    a, b, c = spec[k - 1], spec[k], spec[k + 1]
    denom = a - 2.0 * b + c
    shift = 0.5 * (a - c) / denom if denom != 0 else 0.0
    df = freq[1] - freq[0]
    f_pk = freq[k] + shift * df
    T_fft = 1.0 / f_pk
    T_bin = 0.5 * df * T_fft**2
    T_fft_err = float(np.hypot(T_bin, T_fft - T_zc))
    if not np.isfinite(T_zc_err):
        # a single spacing has no spread: fall back on the FFT disagreement
        T_zc_err = float(np.hypot(T_fft - T_zc, dt_med))

    T_best, T_best_err = (T_zc, T_zc_err) if periods.size > 1 else (T_fft, T_fft_err)
    n_periods = duration / T_best
    if n_periods < min_periods:
        return _insufficient(
            f"only {n_periods:.2f} periods visible (< min_periods = {min_periods}): the "
            "period cannot be measured reliably", strict, n_cross, n_periods)
    return PeriodResult("ok", T_best, T_best_err, float(T_fft), T_fft_err, T_zc, T_zc_err,
                        int(n_cross), float(n_periods))


@dataclass(frozen=True)
class DecayResult(_Status):
    """Exponential decay rate of an oscillation envelope [1/s].

    status : 'ok' or 'insufficient' (rate NaN, ``message`` says why)
    rate, rate_err : γ in amplitude ∝ exp(−γ t), and the standard error of the fit
    times, amplitudes : the extrema that were fitted, amplitudes about the fitted offset
    """

    status: str
    rate: float
    rate_err: float
    times: np.ndarray = field(repr=False)
    amplitudes: np.ndarray = field(repr=False)
    message: str = ""


def _extremum(t, s, c0, c1):
    """Refined (time, value) of the extremum of s between crossings c0 < c1.

    Least-squares parabola through the samples in the central half of [c0, c1] (at least
    three samples; otherwise the three around the largest |s|); its vertex.  Fitting many
    samples keeps noise from biasing the peak upward the way picking the largest sample
    would; every half-cycle has the same shape, so the parabola's own shape error is a
    common factor that cancels in the decay rate.
    """
    inside = np.nonzero((t > c0) & (t < c1))[0]
    if inside.size == 0:
        return None
    q = 0.25 * (c1 - c0)
    idx = np.nonzero((t >= c0 + q) & (t <= c1 - q))[0]
    if idx.size < 3:
        i = inside[np.argmax(np.abs(s[inside]))]
        idx = np.arange(max(i - 1, 0), min(i + 2, s.size))
        if idx.size < 3:
            return t[i], s[i]
    tc = 0.5 * (c0 + c1)
    tt, ss = t[idx] - tc, s[idx]
    c2, c1_, c0_ = np.polyfit(tt, ss, 2)
    if c2 != 0:
        dt = -c1_ / (2.0 * c2)
        if tt[0] <= dt <= tt[-1]:
            return tc + dt, c0_ + c1_ * dt + c2 * dt * dt
    i = idx[np.argmax(np.abs(ss))]
    return t[i], s[i]


def decay_rate(t, signal, *, reference=None, detrend="constant", hysteresis=0.1, strict=True):
    """Exponential decay rate γ of the oscillation envelope [1/s].

    1. Centre the signal as in :func:`oscillation_period`.
    2. Between consecutive zero crossings (Schmitt trigger), the extremum e_k at t_k:
       vertex of a least-squares parabola through the samples of the central half of the
       half-cycle (robust to noise); the e_k alternate in sign.
    3. Least squares of the extrema, e_k = sgn(e_k)·A·exp(−γ (t_k − t_0)) + c, with an
       offset c so that a mean left in the centred signal does not bias γ (start: a line
       through ln of the half peak-to-peak values |e_k − e_{k+1}|/2).  Each e_k comes from
       its own half-cycle, so the points are independent and ``rate_err``, the fit's
       standard error of γ, is meaningful (NaN with fewer than five extrema).

    Compare with :func:`lamb_decay_rate`.  Needs at least three full half-cycles (two
    envelope points); otherwise raises :class:`OscillationNotMeasurable` (``strict``) or
    returns ``status='insufficient'``.

    Parameters as in :func:`oscillation_period`.
    """
    t, s, hysteresis = _centred_series(t, signal, reference, detrend, hysteresis)
    nan = float("nan")

    def fail(msg):
        if strict:
            raise OscillationNotMeasurable(msg)
        return DecayResult("insufficient", nan, nan, np.empty(0), np.empty(0), msg)

    if not np.any(s != 0):
        return fail("signal is constant after centring: no oscillation")
    times, _ = _crossings(t, s, hysteresis)
    if times.size < 4:
        return fail(f"only {times.size} zero crossing(s): need at least 4 (three full "
                    "half-cycles) to fit an envelope")
    ext_t, ext_v = [], []
    for c0, c1 in zip(times[:-1], times[1:]):
        e = _extremum(t, s, c0, c1)
        if e is not None:
            ext_t.append(e[0])
            ext_v.append(e[1])
    ext_t, ext_v = np.asarray(ext_t), np.asarray(ext_v)
    # initial guess from half peak-to-peak envelope points (offset-free)
    amp = 0.5 * np.abs(ext_v[:-1] - ext_v[1:])
    tm = 0.5 * (ext_t[:-1] + ext_t[1:])
    good = amp > 0
    if np.count_nonzero(good) < 2:
        return fail("fewer than three extrema: cannot fit a decay rate")
    g0 = -np.polyfit(tm[good], np.log(amp[good]), 1)[0]
    if ext_v.size < 4:
        return DecayResult("ok", float(g0), nan, ext_t, np.abs(ext_v), "")
    # least squares e_k = sgn_k A exp(-γ (t_k - t_0)) + c : independent points, offset c
    sgn = np.sign(ext_v)
    t0 = ext_t[0]

    def model(tk, A, g, c):
        return sgn * A * np.exp(-g * (tk - t0)) + c

    A0 = float(np.abs(ext_v[0]))
    try:
        popt, pcov = _optimize.curve_fit(model, ext_t, ext_v, p0=(A0, g0, 0.0))
    except (RuntimeError, _optimize.OptimizeWarning) as exc:  # pragma: no cover
        return fail(f"envelope fit failed: {exc}")
    err = float(np.sqrt(pcov[1, 1])) if ext_v.size > 4 and np.isfinite(pcov[1, 1]) else nan
    return DecayResult("ok", float(popt[1]), err, ext_t, np.abs(ext_v - popt[2]))


@dataclass(frozen=True)
class DampedFitResult(_Status):
    """A damped sine fitted to a whole record: s(t) = A e^(−γτ) cos(ωτ + φ) + c, τ = t − t₀.

    status : 'ok' or 'insufficient' (then every number is NaN and ``message`` says why)
    period, period_err : 2π/ω, the period of the damped oscillation [s]
    rate, rate_err : γ [1/s]
    period_undamped, period_undamped_err : 2π/√(ω² + γ²) [s], the period the same
        oscillator would have without its damping (exact for a linear dashpot,
        ẍ + 2γẋ + ω₀²x = 0, whose damped frequency is √(ω₀² − γ²))
    amplitude, phase, offset : A (≥ 0), φ [rad], c (of the centred signal: 0 when the
        ``reference`` is the signal's equilibrium);  start_time : t₀
    residual_rms : rms of the residuals over A (the fit's misfit: particle noise, higher
        modes, the nonlinearity of a large amplitude)
    error_inflation : the factor the covariance errors were multiplied by for the
        residuals' serial correlation, √((1 + ρ₁)/(1 − ρ₁)), ρ₁ their lag-1
        autocorrelation (≥ 1)
    n_periods : duration/period
    """

    status: str
    period: float
    period_err: float
    rate: float
    rate_err: float
    period_undamped: float
    period_undamped_err: float
    amplitude: float
    phase: float
    offset: float
    residual_rms: float
    error_inflation: float
    n_periods: float
    start_time: float = 0.0
    message: str = ""

    def curve(self, t):
        """The fitted damped sine at times t (same centring as the fitted signal)."""
        tau = np.asarray(t, dtype=float) - self.start_time
        return (self.amplitude * np.exp(-self.rate * tau)
                * np.cos(2.0 * np.pi * tau / self.period + self.phase) + self.offset)


def _insufficient_fit(cls, msg, strict):
    """Raise :class:`OscillationNotMeasurable` (``strict``) or return a ``cls`` fit result
    with status 'insufficient', every number NaN and ``msg``."""
    if strict:
        raise OscillationNotMeasurable(msg)
    return cls("insufficient", *([float("nan")] * (len(fields(cls)) - 2)), message=msg)


def _fit_covariance(J, res):
    """(cov, inflation) of a least-squares fit with Jacobian J (n × k) and residuals res:
    σ̂²(JᵀJ)⁺, σ̂² = |res|²/(n − k), and the factor √((1 + ρ₁)/(1 − ρ₁)) by which serially
    correlated residuals (lag-1 autocorrelation ρ₁, clipped to [0, 0.95]) widen the
    parameters' standard errors (AR(1) effective sample size)."""
    cov = float(res @ res) / (res.size - J.shape[1]) * np.linalg.pinv(J.T @ J)
    r0 = res - res.mean()
    rho1 = float(r0[1:] @ r0[:-1] / (r0 @ r0)) if np.any(r0 != 0) else 0.0
    rho1 = min(max(rho1, 0.0), 0.95)
    return cov, float(np.sqrt((1.0 + rho1) / (1.0 - rho1)))


def _damped_basis(tau, g, w):
    e = np.exp(-g * tau)
    return np.stack([e * np.cos(w * tau), e * np.sin(w * tau), np.ones_like(tau)], axis=1)


def damped_sine_fit(t, signal, *, reference=None, detrend="constant", min_periods=1.0,
                    hysteresis=0.1, strict=True):
    """Period and decay rate of a damped oscillation from one least-squares fit [s], [1/s].

    The model s(t) = e^(−γτ)(C₁ cos ωτ + C₂ sin ωτ) + c, τ = t − t[0], is fitted to every
    sample at once, by variable projection: for each (γ, ω) the coefficients (C₁, C₂, c)
    are the linear least-squares solution, and (γ, ω) minimise what is left
    (``scipy.optimize.least_squares``, started from the zero-crossing period and γ = 0
    and from the envelope rate of :func:`decay_rate` where that exists; the better fit is
    kept).  Unlike the FFT peak of a short, strongly damped record it is not biased by the
    damping (the damped sine *is* the model), and unlike the zero crossings it uses every
    sample, so it still reads a record with only two or three crossings.

    Uncertainties: the covariance of the five parameters from the Jacobian at the optimum,
    σ̂²(JᵀJ)⁺ with σ̂² the residual variance, times ``error_inflation`` =
    √((1 + ρ₁)/(1 − ρ₁)) for the residuals' lag-1 autocorrelation ρ₁ (clipped to
    [0, 0.95]): the misfit of a particle run is not white, and treating its samples as
    independent would understate the error (AR(1) effective sample size).  They are
    statistical: a systematic misfit (a mode that is not a damped sine) is in
    ``residual_rms``, not in the errors.

    Needs at least two zero crossings (Schmitt trigger, as in :func:`oscillation_period`)
    to start from, ``min_periods`` periods of the fitted ω in the record and γ < ω (an
    oscillation, not a relaxation); otherwise raises :class:`OscillationNotMeasurable`
    (``strict``) or returns ``status='insufficient'`` with NaN numbers.

    Parameters
    ----------
    t : (n,) array [s], strictly increasing (non-uniform allowed)
    signal : (n,) array (any unit)
    reference, detrend, hysteresis : as in :func:`oscillation_period` (the centring only
        seeds the fit; the fitted offset c absorbs a constant left in it)
    min_periods : float > 0 — fewest periods (duration·ω/2π) the fit may read
    strict : bool

    Returns
    -------
    DampedFitResult
    """
    t, s, hysteresis = _centred_series(t, signal, reference, detrend, hysteresis)
    min_periods = float(_check_positive(min_periods, "min_periods"))

    def fail(msg):
        return _insufficient_fit(DampedFitResult, msg, strict)

    if not np.any(s != 0):
        return fail("signal is constant after centring: no oscillation")
    times, direction = _crossings(t, s, hysteresis)
    if times.size < 2:
        return fail(f"only {times.size} zero crossing(s): need at least two to seed a "
                    "damped-sine fit")
    same = _same_direction_periods(times, direction)
    T0 = float(same.mean()) if same.size else 2.0 * float(np.mean(np.diff(times)))
    tau = t - t[0]
    duration = float(tau[-1])
    w0 = 2.0 * np.pi / T0

    def resid(q):
        B = _damped_basis(tau, q[0], q[1])
        coef, *_ = np.linalg.lstsq(B, s, rcond=None)
        return B @ coef - s

    starts = [(0.0, w0)]
    dr = decay_rate(t, s, reference=0.0, hysteresis=hysteresis, strict=False)
    if dr.ok and np.isfinite(dr.rate) and 0.0 < dr.rate < w0:
        starts.append((float(dr.rate), w0))
    best = None
    # γ may not run below −ω/2 (a growing fit to a decaying record) nor ω leave (0, 4 ω₀)
    lo, hi = (-0.5 * w0, 1e-3 * w0), (4.0 * w0, 4.0 * w0)
    for q0 in starts:
        r = _optimize.least_squares(resid, q0, bounds=(lo, hi), x_scale=(w0, w0),
                                    xtol=1e-12, ftol=1e-12, gtol=1e-12)
        if r.success and (best is None or r.cost < best.cost):
            best = r
    if best is None:
        return fail("damped-sine fit did not converge")
    g, w = (float(v) for v in best.x)
    B = _damped_basis(tau, g, w)
    (C1, C2, c), *_ = np.linalg.lstsq(B, s, rcond=None)
    A = float(np.hypot(C1, C2))
    phi = float(np.arctan2(-C2, C1))  # C1 cos + C2 sin = A cos(ωτ + φ)
    if not (w > 0 and A > 0):
        return fail("damped-sine fit found no oscillation (zero amplitude)")
    n_periods = duration * w / (2.0 * np.pi)
    if n_periods < min_periods:
        return fail(f"the fit reads only {n_periods:.2f} periods in the record "
                    f"(< min_periods = {min_periods})")
    if g >= w:
        return fail(f"damping rate {g:.4g} >= angular frequency {w:.4g}: a relaxation, "
                    "not an oscillation")
    # full five-parameter Jacobian at the optimum: p = (A, g, w, phi, c)
    e = np.exp(-g * tau)
    arg = w * tau + phi
    J = np.stack([e * np.cos(arg), -tau * A * e * np.cos(arg), -tau * A * e * np.sin(arg),
                  -A * e * np.sin(arg), np.ones_like(tau)], axis=1)
    res = (B @ np.array([C1, C2, c])) - s
    try:
        cov, infl = _fit_covariance(J, res)
    except np.linalg.LinAlgError:
        return fail("damped-sine fit is degenerate (singular Jacobian)")
    sg, sw = (infl * float(np.sqrt(max(cov[i, i], 0.0))) for i in (1, 2))
    cgw = infl * infl * float(cov[1, 2])
    T = 2.0 * np.pi / w
    w_u = float(np.hypot(w, g))
    T_u = 2.0 * np.pi / w_u
    # δT_u from δω, δγ and their covariance: ∂ω_u/∂ω = ω/ω_u, ∂ω_u/∂γ = γ/ω_u
    var_wu = ((w * sw) ** 2 + (g * sg) ** 2 + 2.0 * w * g * cgw) / w_u**2
    return DampedFitResult("ok", T, T * sw / w, g, sg, T_u,
                           T_u * float(np.sqrt(max(var_wu, 0.0))) / w_u, A, phi, float(c),
                           float(np.sqrt(np.mean(res**2))) / A, infl, float(n_periods),
                           float(t[0]))


@dataclass(frozen=True)
class FrictionFitResult(_Status):
    """An oscillator with viscous *and* dry (Coulomb) friction fitted to a record:
    x'' + 2γx' + ω²x = −ω² x_c sign(x'), s(t) = c + x(t), x(t₀) = x₀, x'(t₀) = v₀.

    status, message : as in :class:`DampedFitResult`
    period_undamped, period_undamped_err : 2π/ω [s], the period without either friction
        (dry friction does not change the half-period π/ω_d; viscous friction does)
    period, period_err : 2π/ω_d, ω_d = √(ω² − γ²) [s]
    rate, rate_err : the viscous γ [1/s]
    friction, friction_err : x_c, in the signal's units — the half-width of the band in
        which the dry friction holds the oscillator still; each half-cycle loses 2x_c of
        amplitude to it (exactly, for γ = 0).  A parameter that ends on its bound (x_c = 0,
        γ = 0) has error NaN
    arrest_time : when the model stops inside ±x_c [s] (NaN if not within the record)
    start, velocity, start_time : x₀, v₀, t₀;  offset : c (of the centred signal)
    residual_rms : rms misfit over |x₀|;  error_inflation : as in :class:`DampedFitResult`
    """

    status: str
    period_undamped: float
    period_undamped_err: float
    period: float
    period_err: float
    rate: float
    rate_err: float
    friction: float
    friction_err: float
    arrest_time: float
    start: float
    velocity: float
    start_time: float
    offset: float
    residual_rms: float
    error_inflation: float
    message: str = ""

    def curve(self, t):
        """The fitted oscillator at times t (same centring as the fitted signal)."""
        return friction_oscillator(t, self.start, 2.0 * np.pi / self.period_undamped,
                                   self.rate, self.friction, self.offset, v0=self.velocity,
                                   t0=self.start_time)[0]


def friction_oscillator(t, x0, omega, gamma, xc, offset=0.0, v0=0.0, t0=None):
    """The oscillator of :class:`FrictionFitResult` started from x₀ with velocity v₀ at t₀
    (default t[0]), evaluated at t: from one rest point to the next, each stretch a damped
    oscillation about the equilibrium shifted by x_c against the motion, until the
    oscillator comes to rest inside ±x_c, where it stays.  Returns (s(t), arrest time or
    NaN if it still moves at t[-1])."""
    t = np.asarray(t, dtype=float)
    t0 = float(t[0]) if t0 is None else float(t0)
    omega, gamma, xc, v0 = float(omega), float(gamma), float(xc), float(v0)
    if not (omega > 0 and 0 <= gamma < omega and xc >= 0):
        raise ValueError("friction_oscillator needs omega > 0, 0 <= gamma < omega, xc >= 0, "
                         f"got {omega!r}, {gamma!r}, {xc!r}")
    wd = np.sqrt(omega * omega - gamma * gamma)
    out = np.full(t.shape, float(x0))
    xk, vk, tk = float(x0), v0, t0
    while tk <= t[-1]:
        if vk == 0.0 and abs(xk) <= xc:
            out[t >= tk] = xk
            return out + offset, tk
        xeq = -np.sign(vk) * xc if vk != 0.0 else np.sign(xk) * xc
        B = (omega * omega * (xk - xeq) + gamma * vk) / wd
        # v ∝ v_k cos θ − B sin θ (θ = ω_d τ): the first θ > 0 where it vanishes
        th = (0.5 * np.pi - np.arctan2(B, vk)) % np.pi
        th = np.pi if th <= 1e-12 else th
        dur = th / wd
        sel = (t >= tk) & (t < tk + dur)
        ph = wd * (t[sel] - tk)
        A1 = (vk + gamma * (xk - xeq)) / wd
        out[sel] = xeq + np.exp(-gamma * (t[sel] - tk)) * ((xk - xeq) * np.cos(ph)
                                                          + A1 * np.sin(ph))
        xk = xeq + np.exp(-gamma * dur) * ((xk - xeq) * np.cos(th) + A1 * np.sin(th))
        vk, tk = 0.0, tk + dur
    return out + offset, float("nan")


def friction_fit(t, signal, *, reference=None, detrend="constant", min_periods=1.0,
                 hysteresis=0.1, strict=True):
    """Viscous rate γ, dry-friction band x_c and the undamped period 2π/ω of a record, from
    one least-squares fit of :func:`friction_oscillator` (six parameters: x₀, v₀, c, ω, γ,
    x_c) [s], [1/s].

    Why: a damped sine (:func:`damped_sine_fit`) assumes a viscous, exponential decay.  A
    medium with a yield stress damps like dry friction instead — the amplitude falls by
    the same 2x_c each half-cycle and the motion stops (arrests) at a finite time inside
    ±x_c, with the half-period unchanged — and a mixture of the two is told apart by the
    shape of the decay: the extrema fall geometrically (viscous) or arithmetically (dry).
    Started at rest from the first sample and from the damped-sine fit's start, each with
    six mixtures of that fit's γ (x_c = 0) and a dry-friction guess (x_c half the mean
    decrement of the extrema, γ = 0); the best of the twelve fits is kept.  Uncertainties as in
    :func:`damped_sine_fit` (covariance of all six parameters, AR(1)-inflated).  The
    model's residual is not smooth in x_c where the half-cycle of the arrest changes; the
    errors are those of the local fit.

    Needs what :func:`damped_sine_fit` needs; refuses (``strict``: raises
    :class:`OscillationNotMeasurable`) a fit that reads γ ≥ ω or fewer than
    ``min_periods`` periods before the arrest or the record's end.

    Returns
    -------
    FrictionFitResult
    """
    t, s, hysteresis = _centred_series(t, signal, reference, detrend, hysteresis)
    min_periods = float(_check_positive(min_periods, "min_periods"))

    def fail(msg):
        return _insufficient_fit(FrictionFitResult, msg, strict)

    d = damped_sine_fit(t, s, reference=0.0, min_periods=min_periods, hysteresis=hysteresis,
                        strict=False)
    if not d.ok:
        return fail(d.message)
    w_u = 2.0 * np.pi / d.period_undamped
    ex = decay_rate(t, s, reference=0.0, hysteresis=hysteresis, strict=False)
    xc0 = 0.0
    if ex.times.size >= 2:
        xc0 = max(0.0, 0.5 * float(np.mean(-np.diff(np.abs(ex.amplitudes)))))
    span = float(np.max(np.abs(s)))
    # the damped sine's own start: x(0) and x'(0) of A e^(−γτ) cos(ωτ + φ) + c
    w_d = 2.0 * np.pi / d.period
    x0_d = d.amplitude * np.cos(d.phase)
    v0_d = -d.amplitude * (d.rate * np.cos(d.phase) + w_d * np.sin(d.phase))

    def model(p):
        g = min(p[4], 0.99 * p[3])
        return friction_oscillator(t, p[0], p[3], g, p[5], p[2], v0=p[1])[0]

    vspan = span * 4.0 * w_u
    lo = (-2.0 * span, -vspan, -span, 0.25 * w_u, 0.0, 0.0)
    hi = (2.0 * span, vspan, span, 4.0 * w_u, 4.0 * w_u, span)
    best = None
    # starts: at rest from the first sample, and from the damped sine's start; each with six
    # mixtures of its viscous rate and the dry-friction guess
    for x0, v0 in ((float(s[0]) - d.offset, 0.0), (x0_d, v0_d)):
        for fg, fx in ((1.0, 0.0), (0.0, 1.0), (0.5, 0.5), (0.0, 0.5), (0.5, 0.25),
                       (0.25, 0.75)):
            p0 = np.clip((x0, v0, d.offset, w_u, fg * d.rate, fx * xc0), lo, hi)
            r = _optimize.least_squares(lambda p: model(p) - s, p0, bounds=(lo, hi),
                                        x_scale=(span, vspan / 4.0, span, w_u, w_u, span),
                                        diff_step=1e-6)
            if r.success and (best is None or r.cost < best.cost):
                best = r
    if best is None:
        return fail("friction-oscillator fit did not converge")
    x0f, v0f, c, w, g, xc = (float(v) for v in best.x)
    if g >= 0.99 * w:
        return fail(f"viscous rate {g:.4g} >= angular frequency {w:.4g}: a relaxation")
    _, t_stop = friction_oscillator(t, x0f, w, g, xc, c, v0=v0f)
    wd = float(np.sqrt(w * w - g * g))
    t_end = t[-1] if not np.isfinite(t_stop) else t_stop
    if (t_end - t[0]) * wd / (2.0 * np.pi) < min_periods:
        return fail(f"the fit oscillates for only {(t_end - t[0]) * wd / (2 * np.pi):.2f} "
                    f"periods before it stops (< min_periods = {min_periods})")
    res = best.fun
    J = best.jac
    try:
        cov, infl = _fit_covariance(J, res)
    except np.linalg.LinAlgError:
        return fail("friction-oscillator fit is degenerate (singular Jacobian)")
    sd = infl * np.sqrt(np.clip(np.diag(cov), 0.0, None))
    # a parameter that ends on a bound (x_c = 0: no dry friction; γ = 0) has no two-sided
    # error: least_squares zeroes its Jacobian column there, so it gets NaN, not 0
    sd[np.asarray(best.active_mask) != 0] = np.nan
    T_u, T = 2.0 * np.pi / w, 2.0 * np.pi / wd
    # δω_d from δω, δγ and their covariance: ∂ω_d/∂ω = ω/ω_d, ∂ω_d/∂γ = −γ/ω_d
    var_wd = (w * sd[3]) ** 2
    if np.isfinite(sd[4]):  # γ on its bound 0 adds nothing (and has no error of its own)
        var_wd += (g * sd[4]) ** 2 - 2.0 * w * g * infl**2 * cov[3, 4]
    var_wd /= wd**2
    return FrictionFitResult("ok", T_u, T_u * sd[3] / w, T,
                             T * float(np.sqrt(max(var_wd, 0.0))) / wd, g, float(sd[4]), xc,
                             float(sd[5]), float(t_stop), x0f, v0f, float(t[0]), c,
                             float(np.sqrt(np.mean(res**2))) / abs(x0f), infl)


def lamb_decay_rate(nu, R, dim):
    """Weak-viscosity decay rate of the mode-2 amplitude [1/s] (Lamb 1932, §355).

    2D (cylinder, mode n = 2):  γ = 2n(n−1) ν/R² = 4 ν/R²
    3D (sphere,   mode l = 2):  γ = (l−1)(2l+1) ν/R² = 5 ν/R²

    The amplitude decays as exp(−γ t); valid when γ ≪ ω (REFERENCES.md).

    Parameters
    ----------
    nu : float [m²/s]  kinematic viscosity;  R : float [m];  dim : 2 or 3
    """
    dim = _check_dim(dim)
    nu = _check_positive(nu, "nu")
    R = _check_positive(R, "R")
    return _scalar((4.0 if dim == 2 else 5.0) * nu / R**2)


def overdamped(t, signal, *, reference=None, detrend="constant", hysteresis=0.1):
    """True if the signal does not complete one full oscillation.

    After centring (as in :func:`oscillation_period`), the signal is overdamped when there
    is no second zero crossing in the same direction (no rising→rising and no
    falling→falling pair), with the Schmitt trigger ignoring wiggles smaller than
    ``hysteresis``·max|s|.  This is the paper's Fig. 4c criterion: for h/Δx < 2.75 the
    drop's axis "damps within the first oscillation itself".
    """
    t, s, hysteresis = _centred_series(t, signal, reference, detrend, hysteresis)
    if not np.any(s != 0):
        return True
    times, direction = _crossings(t, s, hysteresis)
    return bool(_same_direction_periods(times, direction).size == 0)
