"""Performance figures of a run: settling time, overshoot, RMSE, IAE, ITAE, swing figures.

Every function takes NumPy arrays, time first, and returns plain Python floats
(or dicts of them), so the results can go straight into JSON. All quantities
are SI: seconds, metres, radians, newtons.

* ``t`` has shape ``(N,)``, ``N >= 2``, finite and strictly increasing, in s.
* The elementary figures (:func:`settling_time`, :func:`rmse`, ...) take one
  signal of shape ``(N,)``; the aggregates (:func:`position_metrics`,
  :func:`swing_metrics`, :func:`all_metrics`) take ``(N, k)`` arrays, one column
  per axis or angle.
* Times returned are measured from ``t[0]``. A figure that does not exist is
  ``float('inf')`` (a signal that never settles) or ``float('nan')`` (an
  overshoot percentage with a zero initial error); Python's :mod:`json` writes
  them as ``Infinity`` and ``NaN``.
* Integrals use the trapezoid rule on the samples as given, so non-uniform
  steps (adaptive integrators) are weighted correctly; mean values over a time
  span are time-weighted means (integral divided by the span).

Bad input (wrong shape, fewer than two samples, a non-increasing ``t``, NaN or
inf, a negative band) raises :class:`slungload.errors.SlungloadError`, a
``ValueError`` whose message names the argument. ``docs/metrics.md`` gives the
definitions and why they were chosen.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from slungload.conventions import POSITION_CHANNELS, SWING_CHANNELS
from slungload.errors import SlungloadError

__all__ = [
    "DEFAULT_BAND_ABS",
    "DEFAULT_BAND_REL",
    "DEFAULT_SWING_BAND_ABS",
    "DEFAULT_SWING_BAND_REL",
    "DEFAULT_WINDOW",
    "all_metrics",
    "cable_tilt",
    "control_effort",
    "format_value",
    "iae",
    "itae",
    "metric_unit",
    "overshoot",
    "overshoot_percent",
    "peak_abs",
    "position_metrics",
    "rms",
    "rmse",
    "settling_time",
    "steady_state_error",
    "steady_swing",
    "steady_swing_peak",
    "swing_metrics",
    "swing_response_time",
    "tidy",
    "to_display",
    "unit_suffix",
]

DEFAULT_BAND_REL: float = 0.02
"""Relative settling band, as a fraction of the initial ``|error|`` (the 2 % criterion)."""

DEFAULT_BAND_ABS: float = 0.02
"""Absolute floor of the position settling band, m (2 cm)."""

DEFAULT_WINDOW: float = 10.0
"""Length of the final window over which steady values are averaged, s."""

DEFAULT_SWING_BAND_REL: float = 0.02
"""Relative swing band, as a fraction of the record's peak ``|angle|``."""

DEFAULT_SWING_BAND_ABS: float = math.radians(0.5)
"""Absolute floor of the swing band, rad (0.5 deg, about 0.00873 rad)."""

# A sample within this fraction of the smallest sample spacing of a window edge
# counts as inside the window, so that ``t = arange(N) * dt`` and a window that
# is a multiple of dt select the samples one expects despite round-off.
_EDGE_SLACK = 1e-6

FloatArray = NDArray[np.float64]


# --------------------------------------------------------------------------- #
# Validation
# --------------------------------------------------------------------------- #


def _as_time(t: ArrayLike) -> FloatArray:
    """Return ``t`` as a validated float array of shape ``(N,)``."""
    try:
        arr = np.asarray(t, dtype=float)
    except (TypeError, ValueError) as exc:
        raise SlungloadError(f"t must be an array of real numbers (s): {exc}") from None
    if arr.ndim != 1:
        raise SlungloadError(f"t must have shape (N,), got shape {arr.shape}")
    if arr.shape[0] < 2:
        raise SlungloadError(f"t must have at least 2 samples, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise SlungloadError(
            f"t must be finite; sample {_first_bad(arr)} is {arr[_first_bad(arr)]}"
        )
    steps = np.diff(arr)
    if not np.all(steps > 0):
        i = int(np.flatnonzero(steps <= 0)[0])
        raise SlungloadError(
            f"t must be strictly increasing; t[{i + 1}] = {arr[i + 1]!r} <= t[{i}] = {arr[i]!r}"
        )
    return arr


def _first_bad(arr: FloatArray) -> int:
    """Index (in the flattened array) of the first non-finite element."""
    return int(np.flatnonzero(~np.isfinite(arr.ravel()))[0])


def _as_signal(x: ArrayLike, name: str, n: int, *, ndim: int = 1) -> FloatArray:
    """Return signal ``x`` as a validated float array with ``n`` rows.

    ``ndim`` is 1 for a single signal ``(N,)``; 2 accepts ``(N,)`` (as one
    column) or ``(N, k)`` and always returns ``(N, k)``.
    """
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise SlungloadError(f"{name} must be an array of real numbers: {exc}") from None
    if ndim == 2 and arr.ndim == 1:
        arr = arr[:, np.newaxis]
    if arr.ndim != ndim:
        expected = "(N,)" if ndim == 1 else "(N,) or (N, k)"
        raise SlungloadError(f"{name} must have shape {expected}, got shape {arr.shape}")
    if arr.shape[0] != n:
        raise SlungloadError(
            f"{name} must have one row per time sample: len(t) = {n}, "
            f"but {name} has shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        flat = _first_bad(arr)
        where = np.unravel_index(flat, arr.shape)
        index = ", ".join(str(int(i)) for i in where)
        raise SlungloadError(f"{name} must be finite; {name}[{index}] is {arr.ravel()[flat]}")
    return arr


def _check_nonneg(value: float, name: str) -> float:
    """Return ``value`` as float, or raise if it is not finite and >= 0."""
    v = float(value)
    if not math.isfinite(v) or v < 0:
        raise SlungloadError(f"{name} must be finite and >= 0, got {value!r}")
    return v


def _check_window(t: FloatArray, window: float) -> float:
    """Return ``window`` (s) after checking it is positive and fits in the record."""
    w = float(window)
    if not math.isfinite(w) or w <= 0:
        raise SlungloadError(f"window must be finite and > 0 (s), got {window!r}")
    duration = float(t[-1] - t[0])
    if w > duration + _EDGE_SLACK * float(np.min(np.diff(t))):
        raise SlungloadError(
            f"window = {w!r} s is longer than the record (t[-1] - t[0] = {duration!r} s)"
        )
    return w


def _check_names(names: Sequence[str], k: int, arg: str, array_name: str) -> tuple[str, ...]:
    """Return ``names`` as a tuple after checking there is one per column."""
    if isinstance(names, str):
        raise SlungloadError(f"{arg} must be a sequence of names, not the string {names!r}")
    out = tuple(names)
    if len(out) != k:
        raise SlungloadError(
            f"{arg} has {len(out)} names {out!r} but {array_name} has {k} column(s)"
        )
    if len(set(out)) != len(out):
        raise SlungloadError(f"{arg} must not repeat a name, got {out!r}")
    return out


# --------------------------------------------------------------------------- #
# Small helpers
# --------------------------------------------------------------------------- #


def _trapezoid(y: FloatArray, t: FloatArray) -> float:
    """Trapezoid-rule integral of samples ``y`` over ``t`` (works on NumPy 1 and 2)."""
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def _rms(t: FloatArray, x: FloatArray) -> float:
    """Time-weighted RMS of ``x``, scaled by ``max |x|`` so squares do not over/underflow."""
    scale = float(np.max(np.abs(x)))
    if scale == 0.0:
        return 0.0
    y = x / scale
    return scale * math.sqrt(_trapezoid(y * y, t) / float(t[-1] - t[0]))


def _window_start(t: FloatArray, window: float) -> int:
    """Index of the first sample with ``t >= t[-1] - window`` (up to edge slack)."""
    slack = _EDGE_SLACK * float(np.min(np.diff(t)))
    return int(np.searchsorted(t, t[-1] - window - slack, side="left"))


def _final_window_mean_abs(t: FloatArray, x: FloatArray, window: float) -> float:
    """Time-weighted mean of ``|x|`` over the samples of the final ``window`` s."""
    i0 = _window_start(t, window)
    if i0 > len(t) - 2:
        raise SlungloadError(
            f"window = {window!r} s holds fewer than 2 samples; the last sample spacing "
            f"is {float(t[-1] - t[-2])!r} s"
        )
    ts, xs = t[i0:], np.abs(x[i0:])
    return _trapezoid(xs, ts) / float(ts[-1] - ts[0])


def _settled_time(t: FloatArray, inside: NDArray[np.bool_], offset: int = 0) -> float:
    """Time (from ``t[0]``) of the first sample of the final all-inside run of ``inside``.

    ``inside`` covers the samples ``t[offset:]``; ``inf`` if its last sample is outside.
    """
    if not inside[-1]:
        return math.inf
    outside = np.flatnonzero(~inside)
    first = 0 if outside.size == 0 else int(outside[-1]) + 1
    return float(t[offset + first] - t[0])


# --------------------------------------------------------------------------- #
# Tracking-error figures
# --------------------------------------------------------------------------- #


def settling_time(
    t: ArrayLike,
    error: ArrayLike,
    band_rel: float = DEFAULT_BAND_REL,
    band_abs: float = DEFAULT_BAND_ABS,
    t_start: float | None = None,
    first_entry: bool = False,
) -> float:
    """Response (settling) time of a tracking error, s from ``t[0]``.

    The first sample time after which ``|error|`` stays inside the band
    ``max(band_rel * |e0|, band_abs)`` until the end of the record, where ``e0``
    is the error at the start of the analysis. The reference may move: only the
    error is used, so a ramp or a circle is settled once the error is.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing.
    error : array_like, shape (N,)
        Tracking error (reference minus measurement, or the reverse: the sign
        does not matter), in the signal's unit (m for positions).
    band_rel : float, optional
        Band as a fraction of ``|e0|``, dimensionless, >= 0. Default 0.02 (2 %).
    band_abs : float, optional
        Lower bound on the band, in the signal's unit, >= 0. Default 0.02 (m).
        It keeps the band finite when ``e0`` is zero or tiny.
    t_start : float or None, optional
        Start of the analysis, s (on the clock of ``t``). ``e0`` is the error at
        the first sample with ``t >= t_start``, and only later samples are
        searched. ``None`` (default) starts at ``t[0]``.
    first_entry : bool, optional
        ``False`` (default): the settling time, as above. ``True``: the first
        sample time at which ``|error|`` is inside the band, whether or not it
        stays there: a rise time, from the start to ``1 - band_rel`` of the way
        (``band_rel = 0.1``: the 0-90 % rise time). ``inf`` if never inside.

    Returns
    -------
    float
        Settling time in s, measured from ``t[0]`` (not from ``t_start``). It is
        a sample time: the first sample of the final inside-band run, so the
        resolution is the sample spacing. ``0.0`` if the error is inside the
        band throughout (and ``t_start`` is ``None``); ``inf`` if the last
        sample is outside the band (never settled).

    Raises
    ------
    SlungloadError
        If the arrays are malformed, a band is negative or not finite, or
        ``t_start`` lies outside ``[t[0], t[-1]]``.

    Notes
    -----
    The inside test is inclusive, ``|e| <= band``. With ``band_abs = 0`` this
    is the textbook 2 % settling time of a step; the absolute floor is needed
    for a moving reference whose initial error may be zero (the paper's
    ``y_d = sin(0.3 t)`` starts at the UAV's position).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 10.0, 10001)
    >>> round(settling_time(t, np.exp(-t), band_abs=0.0), 3)  # first sample after ln(50)
    3.913

    """
    tt = _as_time(t)
    e = _as_signal(error, "error", tt.shape[0])
    rel = _check_nonneg(band_rel, "band_rel")
    absolute = _check_nonneg(band_abs, "band_abs")
    i0 = 0
    if t_start is not None:
        ts = float(t_start)
        if not math.isfinite(ts) or ts < tt[0] or ts > tt[-1]:
            raise SlungloadError(
                f"t_start must lie in [t[0], t[-1]] = [{tt[0]!r}, {tt[-1]!r}] s, got {t_start!r}"
            )
        slack = _EDGE_SLACK * float(np.min(np.diff(tt)))
        i0 = int(np.searchsorted(tt, ts - slack, side="left"))
    mag = np.abs(e[i0:])
    band = max(rel * float(mag[0]), absolute)
    if first_entry:
        inside = np.flatnonzero(mag <= band)
        return float(tt[i0 + inside[0]] - tt[0]) if inside.size else math.inf
    return _settled_time(tt, mag <= band, offset=i0)


def _initial_side(e: FloatArray) -> float:
    """Sign of the initial error; if ``e[0] == 0``, of the first nonzero sample (0 if none)."""
    nonzero = np.flatnonzero(e != 0.0)
    if nonzero.size == 0:
        return 0.0
    return float(np.sign(e[nonzero[0]]))


def overshoot(t: ArrayLike, error: ArrayLike) -> float:
    """Largest excursion of the error past zero, opposite to its initial side.

    ``max(0, max_t(-s * error(t)))`` with ``s = sign(error[0])``: how far the
    measurement went beyond the (possibly moving) reference after first
    reaching it, in the signal's unit (m for positions).

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing (checked, otherwise unused).
    error : array_like, shape (N,)
        Tracking error, in the signal's unit. The figure is the same for
        ``error`` and ``-error``.

    Returns
    -------
    float
        Overshoot, >= 0, in the signal's unit. ``0.0`` if the error never
        crosses to the other side of zero.

    Notes
    -----
    If ``error[0] == 0`` exactly (a reference that starts at the vehicle), the
    initial side is that of the first nonzero sample: the error the moving
    reference opens up before the controller catches it. An all-zero error
    has overshoot 0. The figure is a sample maximum, so it is resolved to the
    sample spacing (error ``O(dt^2)`` at a smooth extremum).

    """
    tt = _as_time(t)
    e = _as_signal(error, "error", tt.shape[0])
    side = _initial_side(e)
    if side == 0.0:
        return 0.0
    return max(0.0, float(np.max(-side * e)))


def overshoot_percent(t: ArrayLike, error: ArrayLike) -> float:
    """Overshoot as a percentage of the initial ``|error|``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing.
    error : array_like, shape (N,)
        Tracking error, in the signal's unit.

    Returns
    -------
    float
        ``100 * overshoot(t, error) / |error[0]|``, percent; ``nan`` if
        ``error[0] == 0`` (no step to compare against).

    """
    tt = _as_time(t)
    e = _as_signal(error, "error", tt.shape[0])
    e0 = abs(float(e[0]))
    if e0 == 0.0:
        return math.nan
    return 100.0 * overshoot(tt, e) / e0


def rmse(t: ArrayLike, error: ArrayLike) -> float:
    """Root-mean-square error over the record, time-weighted.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing.
    error : array_like, shape (N,)
        Error signal, any unit.

    Returns
    -------
    float
        ``sqrt(integral(e^2 dt) / (t[-1] - t[0]))`` (trapezoid rule), in the
        signal's unit. On a uniform grid this differs from the sample RMS only
        by the half weight of the two end samples.

    """
    tt = _as_time(t)
    e = _as_signal(error, "error", tt.shape[0])
    return _rms(tt, e)


def rms(t: ArrayLike, signal: ArrayLike) -> float:
    """Root-mean-square value of a signal over the record, time-weighted.

    The same figure as :func:`rmse`, named for signals that are not errors
    (swing angles). ``signal`` has shape ``(N,)``; the result is in its unit.
    """
    tt = _as_time(t)
    x = _as_signal(signal, "signal", tt.shape[0])
    return _rms(tt, x)


def iae(t: ArrayLike, error: ArrayLike) -> float:
    """Integral of the absolute error, ``integral(|e| dt)``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing.
    error : array_like, shape (N,)
        Error signal, any unit.

    Returns
    -------
    float
        IAE, in the signal's unit times s (m s for positions); trapezoid rule
        on ``|e|`` at the samples.

    """
    tt = _as_time(t)
    e = _as_signal(error, "error", tt.shape[0])
    return _trapezoid(np.abs(e), tt)


def itae(t: ArrayLike, error: ArrayLike) -> float:
    """Integral of time-weighted absolute error, ``integral((t - t[0]) |e| dt)``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing. The weight is measured from
        ``t[0]``, so the figure does not depend on the clock's origin.
    error : array_like, shape (N,)
        Error signal, any unit.

    Returns
    -------
    float
        ITAE, in the signal's unit times s^2 (m s^2 for positions); trapezoid
        rule.

    """
    tt = _as_time(t)
    e = _as_signal(error, "error", tt.shape[0])
    return _trapezoid((tt - tt[0]) * np.abs(e), tt)


def steady_state_error(t: ArrayLike, error: ArrayLike, window: float = DEFAULT_WINDOW) -> float:
    """Mean ``|error|`` over the final ``window`` seconds of the record.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing.
    error : array_like, shape (N,)
        Error signal, any unit.
    window : float, optional
        Length of the final window, s, > 0 and at most ``t[-1] - t[0]``.
        Default 10 s.

    Returns
    -------
    float
        Time-weighted mean of ``|e|`` over the samples with
        ``t >= t[-1] - window``, in the signal's unit.

    Raises
    ------
    SlungloadError
        If the window is longer than the record or holds fewer than 2 samples.

    """
    tt = _as_time(t)
    e = _as_signal(error, "error", tt.shape[0])
    w = _check_window(tt, window)
    return _final_window_mean_abs(tt, e, w)


# --------------------------------------------------------------------------- #
# Swing figures
# --------------------------------------------------------------------------- #


def peak_abs(t: ArrayLike, angle: ArrayLike) -> float:
    """Largest ``|angle|`` over the record, rad: for the swing, the start-up peak.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing.
    angle : array_like, shape (N,)
        Swing angle, rad (any unit works; the result has the same one).

    Returns
    -------
    float
        ``max |angle|``, rad. This is the figure that matches the swing
        "errors" the paper reports (1.2 to 5.7 deg); see ``docs/metrics.md``.

    """
    tt = _as_time(t)
    a = _as_signal(angle, "angle", tt.shape[0])
    return float(np.max(np.abs(a)))


def steady_swing(t: ArrayLike, angle: ArrayLike, window: float = DEFAULT_WINDOW) -> float:
    """Mean ``|angle|`` over the final ``window`` seconds, rad.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing.
    angle : array_like, shape (N,)
        Swing angle, rad.
    window : float, optional
        Length of the final window, s. Default 10 s.

    Returns
    -------
    float
        Time-weighted mean of ``|angle|`` over the final window, rad.

    Notes
    -----
    On the paper's helix the cable rides a steady cone of about 0.53 deg
    (centripetal acceleration ``r w^2 = 0.09 m/s^2`` against g), whose
    direction turns with the circle, so each of alpha and beta is a sinusoid
    of amplitude about 0.53 deg and this mean is about ``2/pi`` of it,
    0.34 deg. :func:`steady_swing_peak` gives the amplitude and
    :func:`cable_tilt` the cone angle itself.

    """
    tt = _as_time(t)
    a = _as_signal(angle, "angle", tt.shape[0])
    w = _check_window(tt, window)
    return _final_window_mean_abs(tt, a, w)


def steady_swing_peak(t: ArrayLike, angle: ArrayLike, window: float = DEFAULT_WINDOW) -> float:
    """Largest ``|angle|`` over the final ``window`` seconds, rad: the steady amplitude.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing.
    angle : array_like, shape (N,)
        Swing angle, rad.
    window : float, optional
        Length of the final window, s. Default 10 s. For a steady oscillation
        of period ``P`` the window should be at least ``P / 2`` (the helix:
        ``P = 2 pi / 0.3 = 20.9 s``, so 10 s sees 96 % of a half period and the
        result is within 0.3 % of the amplitude).

    Returns
    -------
    float
        ``max |angle|`` over the samples with ``t >= t[-1] - window``, rad.

    """
    tt = _as_time(t)
    a = _as_signal(angle, "angle", tt.shape[0])
    w = _check_window(tt, window)
    return float(np.max(np.abs(a[_window_start(tt, w) :])))


def swing_response_time(
    t: ArrayLike,
    angle: ArrayLike,
    window: float = DEFAULT_WINDOW,
    band_rel: float = DEFAULT_SWING_BAND_REL,
    band_abs: float = DEFAULT_SWING_BAND_ABS,
) -> float:
    """Time after which the swing magnitude stays down at its steady level, s from ``t[0]``.

    The first sample time after which ``|angle|`` stays at or below
    ``A_ss + max(band_rel * peak, band_abs)`` until the end of the record,
    where ``A_ss`` is :func:`steady_swing_peak` (the largest ``|angle|`` of the
    final window) and ``peak`` is :func:`peak_abs`.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing.
    angle : array_like, shape (N,)
        Swing angle, rad.
    window : float, optional
        Final window that defines the steady amplitude, s. Default 10 s.
    band_rel : float, optional
        Band as a fraction of the start-up peak, >= 0. Default 0.02.
    band_abs : float, optional
        Lower bound on the band, rad, >= 0. Default 0.5 deg (0.00873 rad).

    Returns
    -------
    float
        Response time, s from ``t[0]``; a sample time. Always finite and at
        most ``t[-1] - window - t[0]`` (plus one sample), because the final
        window is inside the envelope by construction: the figure assumes the
        record ends in steady state.

    Notes
    -----
    An envelope test on ``|angle|`` rather than a band around a mean level:
    on the helix each swing angle keeps oscillating with the cone's amplitude
    (about 0.53 deg, peak to peak 1.06 deg), so a deviation from any constant
    level never fits in a 0.5 deg band, while the magnitude does come down to
    the steady amplitude. The price: a swing that rises monotonically to a
    steady offset counts as settled from the start.

    """
    tt = _as_time(t)
    a = _as_signal(angle, "angle", tt.shape[0])
    w = _check_window(tt, window)
    rel = _check_nonneg(band_rel, "band_rel")
    absolute = _check_nonneg(band_abs, "band_abs")
    mag = np.abs(a)
    steady_amp = float(np.max(mag[_window_start(tt, w) :]))
    band = max(rel * float(np.max(mag)), absolute)
    return _settled_time(tt, mag <= steady_amp + band)


def cable_tilt(alpha: ArrayLike, beta: ArrayLike) -> FloatArray:
    """Angle between the cable and the downward vertical, rad, from the two swing angles.

    With the model's cable direction
    ``n = (sin b, -sin a cos b, -cos a cos b)`` (``slungload.model.dynamics``)
    the tilt is ``arctan2(sqrt(n_x^2 + n_y^2), -n_z)``, i.e.
    ``arccos(cos a cos b)`` computed without the loss of precision of
    ``arccos`` near 1.

    Parameters
    ----------
    alpha, beta : array_like, shape (N,)
        Swing angles, rad.

    Returns
    -------
    numpy.ndarray, shape (N,)
        Cable tilt, rad, in ``[0, pi]``. A signal, not a figure: pass it to
        :func:`peak_abs`, :func:`steady_swing` etc. On the paper's helix it is
        steady at about 0.53 deg.

    """
    a = np.asarray(alpha, dtype=float)
    b = np.asarray(beta, dtype=float)
    if a.shape != b.shape:
        raise SlungloadError(
            f"alpha and beta must have the same shape, got {a.shape} and {b.shape}"
        )
    for name, arr in (("alpha", a), ("beta", b)):
        if not np.all(np.isfinite(arr)):
            raise SlungloadError(f"{name} must be finite")
    horizontal = np.hypot(np.sin(b), np.sin(a) * np.cos(b))
    return np.arctan2(horizontal, np.cos(a) * np.cos(b))


# --------------------------------------------------------------------------- #
# Control effort
# --------------------------------------------------------------------------- #


def control_effort(t: ArrayLike, u: ArrayLike, u_hover: float) -> dict[str, float]:
    """Integrated absolute control effort per input channel.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing.
    u : array_like, shape (N, 4)
        Inputs ``[U1, U2, U3, U4]``, N: total thrust and the three moment
        inputs (moments are ``L * U2`` etc.).
    u_hover : float
        Hover thrust ``(M + m) g``, N; subtracted from ``U1``.

    Returns
    -------
    dict[str, float]
        ``{"U1": integral |U1 - u_hover| dt, "U2": integral |U2| dt,
        "U3": integral |U3| dt, "U4": integral |U4| dt}``, each in N s
        (trapezoid rule).

    """
    tt = _as_time(t)
    uu = _as_signal(u, "u", tt.shape[0], ndim=2)
    if uu.shape[1] != 4:
        raise SlungloadError(f"u must have shape (N, 4) = [U1, U2, U3, U4], got {uu.shape}")
    hover = float(u_hover)
    if not math.isfinite(hover):
        raise SlungloadError(f"u_hover must be finite (N), got {u_hover!r}")
    dev = uu.copy()
    dev[:, 0] -= hover
    return {f"U{j + 1}": _trapezoid(np.abs(dev[:, j]), tt) for j in range(4)}


# --------------------------------------------------------------------------- #
# Aggregates
# --------------------------------------------------------------------------- #


def position_metrics(
    t: ArrayLike,
    pos: ArrayLike,
    pos_ref: ArrayLike,
    axes: Sequence[str] = POSITION_CHANNELS,
    band_rel: float = DEFAULT_BAND_REL,
    band_abs: float = DEFAULT_BAND_ABS,
    t_start: float | None = None,
    window: float = DEFAULT_WINDOW,
) -> dict[str, dict[str, float]]:
    """Tracking figures per position axis.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing.
    pos : array_like, shape (N, k) or (N,)
        Measured position, m, one column per axis.
    pos_ref : array_like, same shape as ``pos``
        Reference position, m.
    axes : sequence of str, optional
        One name per column. Default ``("x", "y", "z")``.
    band_rel, band_abs, t_start : optional
        Settling band and start, as in :func:`settling_time` (``band_abs`` in m).
    window : float, optional
        Final window of :func:`steady_state_error`, s. Default 10 s.

    Returns
    -------
    dict[str, dict[str, float]]
        ``{axis: {"settling_time", "overshoot", "overshoot_percent", "rmse",
        "iae", "itae", "steady_state_error"}}``, computed on the error
        ``e = pos_ref - pos``: s, m, percent, m, m s, m s^2, m. The sign
        convention does not change any figure.

    """
    tt = _as_time(t)
    n = tt.shape[0]
    p = _as_signal(pos, "pos", n, ndim=2)
    r = _as_signal(pos_ref, "pos_ref", n, ndim=2)
    if p.shape != r.shape:
        raise SlungloadError(
            f"pos and pos_ref must have the same shape, got {p.shape} and {r.shape}"
        )
    names = _check_names(axes, p.shape[1], "axes", "pos")
    err = r - p
    out: dict[str, dict[str, float]] = {}
    for j, axis in enumerate(names):
        e = err[:, j]
        out[axis] = {
            "settling_time": settling_time(tt, e, band_rel, band_abs, t_start),
            "overshoot": overshoot(tt, e),
            "overshoot_percent": overshoot_percent(tt, e),
            "rmse": rmse(tt, e),
            "iae": iae(tt, e),
            "itae": itae(tt, e),
            "steady_state_error": steady_state_error(tt, e, window),
        }
    return out


def swing_metrics(
    t: ArrayLike,
    angles: ArrayLike,
    names: Sequence[str] = SWING_CHANNELS,
    window: float = DEFAULT_WINDOW,
    band_rel: float = DEFAULT_SWING_BAND_REL,
    band_abs: float = DEFAULT_SWING_BAND_ABS,
) -> dict[str, dict[str, float]]:
    """Swing figures per angle.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s; strictly increasing.
    angles : array_like, shape (N, k) or (N,)
        Swing angles, rad, one column per angle.
    names : sequence of str, optional
        One name per column. Default ``("alpha", "beta")``.
    window, band_rel, band_abs : optional
        As in :func:`swing_response_time` (``window`` also for the steady
        values; ``band_abs`` in rad).

    Returns
    -------
    dict[str, dict[str, float]]
        ``{name: {"peak", "steady", "steady_peak", "response_time", "rms"}}``:
        :func:`peak_abs` (rad), :func:`steady_swing` (rad),
        :func:`steady_swing_peak` (rad), :func:`swing_response_time` (s),
        :func:`rms` (rad).

    """
    tt = _as_time(t)
    a = _as_signal(angles, "angles", tt.shape[0], ndim=2)
    labels = _check_names(names, a.shape[1], "names", "angles")
    out: dict[str, dict[str, float]] = {}
    for j, name in enumerate(labels):
        x = a[:, j]
        out[name] = {
            "peak": peak_abs(tt, x),
            "steady": steady_swing(tt, x, window),
            "steady_peak": steady_swing_peak(tt, x, window),
            "response_time": swing_response_time(tt, x, window, band_rel, band_abs),
            "rms": rms(tt, x),
        }
    return out


def all_metrics(
    t: ArrayLike,
    pos: ArrayLike,
    pos_ref: ArrayLike,
    angles: ArrayLike,
    u: ArrayLike | None = None,
    u_hover: float | None = None,
    *,
    axes: Sequence[str] = POSITION_CHANNELS,
    band_rel: float = DEFAULT_BAND_REL,
    band_abs: float = DEFAULT_BAND_ABS,
    t_start: float | None = None,
    window: float = DEFAULT_WINDOW,
    swing_band_rel: float = DEFAULT_SWING_BAND_REL,
    swing_band_abs: float = DEFAULT_SWING_BAND_ABS,
) -> dict[str, dict[str, dict[str, float]] | dict[str, float]]:
    """Every figure of a run, in one JSON-ready dict.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, s.
    pos, pos_ref : array_like, shape (N, 3)
        UAV position and its reference, m (columns named by ``axes``).
    angles : array_like, shape (N, 2)
        Swing angles ``[alpha, beta]``, rad.
    u : array_like, shape (N, 4), optional
        Inputs ``[U1, U2, U3, U4]``, N. With ``u_hover`` it adds the
        ``"effort"`` entry; both or neither must be given.
    u_hover : float, optional
        Hover thrust ``(M + m) g``, N, as in :func:`control_effort`.
    axes, band_rel, band_abs, t_start, window :
        As in :func:`position_metrics`.
    swing_band_rel, swing_band_abs :
        ``band_rel`` and ``band_abs`` (rad) of :func:`swing_metrics`.

    Returns
    -------
    dict
        ``{"position": position_metrics(...), "swing": swing_metrics(...)
        plus a "tilt" entry (the same figures of :func:`cable_tilt`),
        "effort": control_effort(...)}``; ``"effort"`` only when ``u`` is given.

    """
    tt = _as_time(t)
    a = _as_signal(angles, "angles", tt.shape[0], ndim=2)
    if a.shape[1] != 2:
        raise SlungloadError(f"angles must have shape (N, 2) = [alpha, beta], got {a.shape}")
    if (u is None) != (u_hover is None):
        raise SlungloadError("u and u_hover must be given together (or neither)")
    tilt = cable_tilt(a[:, 0], a[:, 1])
    swing_all = np.column_stack([a, tilt])
    out: dict[str, dict[str, dict[str, float]] | dict[str, float]] = {
        "position": position_metrics(tt, pos, pos_ref, axes, band_rel, band_abs, t_start, window),
        "swing": swing_metrics(
            tt, swing_all, (*SWING_CHANNELS, "tilt"), window, swing_band_rel, swing_band_abs
        ),
    }
    if u is not None and u_hover is not None:
        out["effort"] = control_effort(tt, u, u_hover)
    return out


# --------------------------------------------------------------------------- #
# Units and precision at the edges (files, tables)
# --------------------------------------------------------------------------- #

SIGNIFICANT_DIGITS: int = 6
"""Significant digits of a figure written to a file (far above any figure's resolution)."""

ROUND_OFF: float = 1e-12
"""Magnitude, in the figure's display unit, below which a figure is written as 0.

Double round-off on quantities of order 1 is about 1e-16; no figure of a run
(m, s, deg, N s) is physically meaningful at 1e-12.
"""

_FIGURE_UNITS = {
    "position": {"settling_time": "s", "overshoot": "m", "overshoot_percent": "%",
                 "rmse": "m", "iae": "m s", "itae": "m s^2", "steady_state_error": "m"},
    "swing": {"peak": "rad", "steady": "rad", "steady_peak": "rad", "response_time": "s",
              "rms": "rad"},
    "effort": {f"U{j}": "N s" for j in range(1, 5)},
}  # fmt: skip


def metric_unit(name: str) -> str:
    """SI unit of a flat figure name of :func:`all_metrics` (``"swing.alpha.peak"`` -> ``"rad"``).

    Raises
    ------
    SlungloadError
        If ``name`` is not a figure of :func:`all_metrics`.
    """
    parts = name.split(".")
    table = _FIGURE_UNITS.get(parts[0], {})
    unit = table.get(parts[-1]) if len(parts) in (2, 3) else None
    if unit is None:
        raise SlungloadError(
            f"no figure {name!r}; figures are position.AXIS.NAME "
            f"({', '.join(_FIGURE_UNITS['position'])}), swing.ANGLE.NAME "
            f"({', '.join(_FIGURE_UNITS['swing'])}), effort.U1 .. effort.U4"
        )
    return unit


def tidy(value: float, digits: int = SIGNIFICANT_DIGITS) -> float:
    """``value`` rounded to ``digits`` significant digits, round-off below :data:`ROUND_OFF` to 0.

    ``inf`` and ``nan`` pass through; ``-0.0`` becomes ``0.0``.

    Examples
    --------
    >>> tidy(3.1710000000000003), tidy(-2.355e-19), tidy(-0.0)
    (3.171, 0.0, 0.0)
    """
    v = float(value)
    if not math.isfinite(v):
        return v
    if abs(v) < ROUND_OFF:
        return 0.0
    return float(f"{v:.{digits}g}") + 0.0


def cell_text(v: Any) -> str:
    """A short human-readable cell, the one format of every printed, Markdown and HTML table.

    A number is tidied (:func:`tidy`: no round-off noise, no ``-0``), then written with 3
    significant digits, or as a whole number from 100 up (``1868``, not ``1.87e+03``).
    ``None`` and NaN are ``-`` (no figure), ``inf`` is ``never`` (a time never reached),
    ``-inf`` stays ``-inf``; the strings ``"inf"``, ``"-inf"``, ``"nan"`` (JSON's spelling
    of them) read as those numbers; anything else is ``str(v)``.
    """
    if v is None:
        return "-"
    if isinstance(v, str) and v in ("inf", "-inf", "nan"):
        v = float(v)
    if isinstance(v, float | np.floating):
        v = tidy(float(v))
        if math.isnan(v):
            return "-"
        if math.isinf(v):
            return "never" if v > 0 else "-inf"
        return f"{v:.0f}" if abs(v) >= 100 else f"{v:.3g}"
    return str(v)


def to_display(value: float, unit: str) -> tuple[float, str]:
    """A figure in the unit of the tables: radians to degrees, the rest as is; tidied.

    ``(value, "rad")`` -> ``(degrees, "deg")``; ``(value, "rad/s")`` -> ``(deg/s)``.
    """
    v = float(value)
    if unit == "rad":
        v, unit = math.degrees(v), "deg"
    elif unit == "rad/s":
        v, unit = math.degrees(v), "deg/s"
    return tidy(v), unit


def format_value(value: float) -> str:
    """A tidied figure as text: ``inf``, ``-inf``, ``nan`` or the shortest repr."""
    v = tidy(value)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(v)


def unit_suffix(unit: str) -> str:
    """A unit as a key suffix: ``"m s^2"`` -> ``"m_s2"``, ``"%"`` -> ``"percent"``."""
    return unit.replace("%", "percent").replace("^", "").replace("/", "_per_").replace(" ", "_")
