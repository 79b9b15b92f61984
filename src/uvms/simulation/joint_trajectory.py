"""A prescribed joint trajectory: logged times and angles made smooth by a spline.

:class:`JointTrajectory` holds, per joint, a spline through (or near) the samples ``q_j(t_k)``
and gives ``q``, ``q̇`` and ``q̈`` at any time inside the log. The smoothing is a setting:

- ``"smooth"`` (the default): scipy's ``make_smoothing_spline``, the cubic smoothing spline that
  minimises ``Σ_k (q_k − s(t_k))² + λ ∫ s''(t)² dt``, with ``λ`` chosen per joint by generalized
  cross-validation (Wahba 1990). It does not pass through the samples: white measurement noise
  (the logs' quantisation, 1e-4 rad in the Hinsdale pack) is filtered like a low-pass whose
  corner GCV places, so that ``q̈`` is not the noise differentiated twice. It is C² (``q̈``
  continuous, piecewise linear) and *natural* at the ends (``q̈ = 0`` at the first and last
  sample), which suits a log that starts and ends at rest; ``q̇`` at the ends is whatever fits.
- a number ``λ >= 0`` [s³]: the same spline with that ``λ`` for every joint (0: the natural cubic
  interpolant, no filtering).
- ``"cubic"``: scipy's ``CubicSpline`` through every sample, "not-a-knot" ends (the first and
  last two pieces share one cubic): C², exact at the samples, no filtering, so a noisy log gives a
  noisy ``q̈``.

Outside the log's span ``[t_first, t_last]`` a trajectory is not defined: :meth:`evaluate`
refuses such times (a replay that needs the arm before the log, its ``settle``, holds it at the
first sample itself).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.interpolate import BSpline, CubicSpline, PPoly, make_smoothing_spline

__all__ = ["SMOOTHINGS", "GapWarning", "JointTrajectory"]

Array = npt.NDArray[np.float64]

SMOOTHINGS = ("smooth", "cubic")
"""The named smoothings; a number ``λ >= 0`` is the third kind."""

GAP_FACTOR = 5.0
"""A time step longer than this many times the median step is a gap in the log (warned)."""


class GapWarning(UserWarning):
    """A log's time step is much longer than its usual one: the spline bridges the gap."""


def _spans(idx: Sequence[int]) -> str:
    """Runs of consecutive indices as ``a-b`` (at most 3 shown)."""
    runs: list[tuple[int, int]] = []
    for i in idx:
        if runs and i == runs[-1][1] + 1:
            runs[-1] = (runs[-1][0], i)
        else:
            runs.append((i, i))
    parts = [f"{a}" if a == b else f"{a}-{b}" for a, b in runs[:3]]
    return ", ".join(parts) + (f" and {len(runs) - 3} more" if len(runs) > 3 else "")


def check_time(t: Any, where: str = "t") -> Array:
    """``t`` as a 1-D float array, finite and strictly increasing, with at least 4 samples.

    Raises a one-line ``ValueError`` naming ``where``, the first offending row and the rule.
    """
    tv = np.asarray(t, dtype=np.float64)
    if tv.ndim != 1 or tv.size < 4:
        raise ValueError(f"{where}: {tv.size} samples; a trajectory needs at least 4, in one column")
    bad = np.flatnonzero(~np.isfinite(tv))
    if bad.size:
        raise ValueError(
            f"{where}: {bad.size} values not finite (rows {_spans(bad.tolist())}); time must be finite"
        )
    step = np.diff(tv)
    bad = np.flatnonzero(step <= 0.0)
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"{where}: time does not increase at row {i + 1} ({tv[i]:.6g} s then {tv[i + 1]:.6g} s; "
            f"{bad.size} such rows); time must increase strictly"
        )
    return tv


def _check_angles(name: str, t: Array, q: Any) -> Array:
    qv = np.asarray(q, dtype=np.float64)
    if qv.shape != t.shape:
        raise ValueError(f"joint {name!r}: {qv.size} angles for {t.size} times; one angle per time")
    bad = np.flatnonzero(~np.isfinite(qv))
    if bad.size:
        raise ValueError(
            f"joint {name!r}: {bad.size} missing or not finite angles (NaN/inf) at rows "
            f"{_spans(bad.tolist())} "
            f"(t = {t[bad[0]]:.6g} s first); fill or cut the log: a trajectory needs every angle"
        )
    return qv


@dataclass(frozen=True)
class JointTrajectory:
    """Chosen joints' angles over time, with their rates and accelerations from a spline.

    Build it with :meth:`from_samples`. ``joints`` are joint names (the child body's name in the
    model, as everywhere in uvms); ``t`` the sample times [s]; ``samples`` (len(t) × joints) the
    logged angles [rad, or m for a prismatic joint].
    """

    joints: tuple[str, ...]
    t: Array = field(repr=False)
    samples: Array = field(repr=False)
    smoothing: str | float
    _splines: tuple[tuple[Any, Any, Any], ...] = field(repr=False, compare=False)

    @classmethod
    def from_samples(
        cls, t: Any, angles: Mapping[str, Any], smoothing: str | float = "smooth"
    ) -> JointTrajectory:
        """The trajectory through the samples ``angles[joint][k]`` at times ``t[k]``.

        Parameters
        ----------
        t
            Sample times [s], strictly increasing, at least 4.
        angles
            Joint name → its angles at ``t`` [rad or m], finite.
        smoothing
            ``"smooth"`` (GCV smoothing spline), ``"cubic"`` (interpolating cubic) or ``λ >= 0``;
            see the module's docstring.
        """
        tv = check_time(t)
        if not isinstance(angles, Mapping) or not angles:
            raise ValueError(f"angles = {angles!r}: must map at least one joint name to its angles")
        smooth = _check_smoothing(smoothing)
        steps = np.diff(tv)
        median = float(np.median(steps))
        gaps = np.flatnonzero(steps > GAP_FACTOR * median)
        if gaps.size:
            i = int(gaps[0])
            warnings.warn(
                f"t: {gaps.size} gaps in the log longer than {GAP_FACTOR:g}x its median step "
                f"{median:.4g} s (first {tv[i]:.6g}-{tv[i + 1]:.6g} s); the spline bridges them",
                GapWarning,
                stacklevel=2,
            )
        names = tuple(str(k) for k in angles)
        cols = [_check_angles(n, tv, angles[n]) for n in names]
        samples = np.column_stack(cols)
        splines = tuple(_fit(tv, c, smooth) for c in cols)
        samples.setflags(write=False)
        tv = tv.copy()
        tv.setflags(write=False)
        return cls(names, tv, samples, smooth, splines)

    @property
    def t_start(self) -> float:
        """The first sample's time [s]."""
        return float(self.t[0])

    @property
    def t_end(self) -> float:
        """The last sample's time [s]."""
        return float(self.t[-1])

    def evaluate(self, times: Any) -> tuple[Array, Array, Array]:
        """``(q, q̇, q̈)`` at ``times`` [s], each ``len(times) × len(joints)`` [rad, rad/s, rad/s²]."""
        tv = np.atleast_1d(np.asarray(times, dtype=np.float64))
        span = 1e-9 * max(1.0, abs(self.t_end))
        outside = (tv < self.t_start - span) | (tv > self.t_end + span) | ~np.isfinite(tv)
        if outside.any():
            bad = float(tv[np.flatnonzero(outside)[0]])
            raise ValueError(
                f"times: {bad!r} s is outside the trajectory's span [{self.t_start:.6g}, {self.t_end:.6g}] s"
            )
        tv = np.clip(tv, self.t_start, self.t_end)
        out = [np.empty((tv.size, len(self.joints))) for _ in range(3)]
        for j, fs in enumerate(self._splines):
            for d in range(3):
                out[d][:, j] = fs[d](tv)
        return out[0], out[1], out[2]


def _check_smoothing(smoothing: Any) -> str | float:
    if isinstance(smoothing, str):
        if smoothing not in SMOOTHINGS:
            raise ValueError(
                f"smoothing = {smoothing!r}: must be one of {', '.join(SMOOTHINGS)} or a number lambda >= 0"
            )
        return smoothing
    if isinstance(smoothing, bool) or not isinstance(smoothing, int | float) or not math.isfinite(smoothing):
        raise ValueError(
            f"smoothing = {smoothing!r}: must be one of {', '.join(SMOOTHINGS)} or a number lambda >= 0"
        )
    if smoothing < 0:
        raise ValueError(f"smoothing = {smoothing!r}: lambda must be >= 0")
    return float(smoothing)


def _fit(t: Array, q: Array, smoothing: str | float) -> tuple[Any, Any, Any]:
    """The spline and its first two derivatives."""
    s: BSpline | PPoly
    if smoothing == "cubic":
        s = CubicSpline(t, q, bc_type="not-a-knot")
    elif smoothing == "smooth":
        s = make_smoothing_spline(t, q)
    else:
        s = make_smoothing_spline(t, q, lam=float(smoothing))
    return s, s.derivative(1), s.derivative(2)
