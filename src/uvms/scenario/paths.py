"""Desired end-effector paths in 3-D, p_d(t) in the earth frame (NED), twice differentiable.

What UVMS control papers track while the vehicle holds station: a helix and a lemniscate
(issue "Controlling real vehicles"). Each kind is a compiled formula of ``t`` and a few
parameters (:func:`desired3`); :class:`GeneralPath` is its validated, named face. A period is
the time of one lap ``T`` [s] (``ω = 2π/T``), so that a bad one is caught by its sign.

- ``helix``: a circle of radius ``r`` about a vertical axis through ``(cx, cy)``, climbing (or
  diving, for ``rise < 0``) ``rise`` metres per lap: ``x = cx + r cos ωt``, ``y = cy + r sin ωt``,
  ``z = cz − rise t / T`` (NED: up is −z). It starts at ``(cx + r, cy, cz)`` moving east.
- ``lemniscate``: Gerono's figure eight in the horizontal plane at depth ``cz``, tilted by
  ``tilt`` about its long (x) axis: ``x = cx + a sin ωt``, ``s = b sin ωt cos ωt``,
  ``y = cy + s cos(tilt)``, ``z = cz + s sin(tilt)``. It starts at its centre.
- ``paper``: the paper's path (:mod:`uvms.scenario.trajectories`, kind ``paper``) at depth ``cz``:
  ``x = x0 − A cos ωt``, ``y = y0 + B sin² ωt``, ``z = cz``; the paper's numbers by default
  (x0 = 1, A = 2.5, y0 = 0, B = 3.5 m, 200 s a lap), so that ``paper-planar`` runs the paper's task
  through the general loop. It starts at rest at ``(x0 − A, y0, cz)``.
- ``circle``: the helix without its rise (``rise = 0`` held): a horizontal circle at depth ``cz``.
- ``figure8``: the lemniscate without its tilt (``tilt = 0`` held): a horizontal figure eight.

The planar scenario's ``circle`` (centre ``(cx, cy)`` minus ``r`` in x, so that it starts at
``(cx, cy)``) and ``figure8`` are these two with ``cz = 0`` (:mod:`uvms.scenario.from_planar`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_borrowed

__all__ = ["PATH_KINDS", "GeneralPath", "PathKind", "SpatialPath", "desired3"]

Array = npt.NDArray[np.float64]
SLOTS = 7
"""Parameters a path kind may have (the compiled formula reads them by position)."""


class PathKind(NamedTuple):
    """One kind of spatial path: its index, its parameters (names, defaults, units), its formula."""

    kernel: int
    names: tuple[str, ...]
    defaults: tuple[float, ...]
    units: tuple[str, ...]
    formula: str
    held: tuple[tuple[str, float], ...] = ()
    """Parameters of the compiled formula that the kind holds at a value (a circle's ``rise = 0``)."""
    layout: tuple[str, ...] = ()
    """The compiled formula's parameters by position: its base kind's names (empty: :attr:`names`);
    :func:`_held` sets both."""


PATH_KINDS: dict[str, PathKind] = {
    "helix": PathKind(
        0,
        ("cx", "cy", "cz", "r", "rise", "period"),
        (0.5, 0.0, 1.0, 0.1, 0.05, 30.0),
        ("m", "m", "m", "m", "m", "s"),
        "x = cx + r cos(2 pi t/period), y = cy + r sin(2 pi t/period), z = cz - rise t/period",
    ),
    "lemniscate": PathKind(
        1,
        ("cx", "cy", "cz", "a", "b", "tilt", "period"),
        (0.5, 0.0, 1.0, 0.15, 0.1, 0.0, 40.0),
        ("m", "m", "m", "m", "m", "rad", "s"),
        "x = cx + a sin(w t), s = b sin(w t) cos(w t), y = cy + s cos(tilt), z = cz + s sin(tilt), "
        "w = 2 pi/period",
    ),
    "paper": PathKind(
        2,
        ("x0", "A", "y0", "B", "cz", "period"),
        (1.0, 2.5, 0.0, 3.5, 0.0, 200.0),
        ("m", "m", "m", "m", "m", "s"),
        "x = x0 - A cos(w t), y = y0 + B sin(w t)^2, z = cz, w = 2 pi/period",
    ),
}
"""The registry of spatial path kinds: name → :class:`PathKind`. The defaults suit a BlueROV2-sized
vehicle with a small arm: a path a few tens of centimetres across, ahead of and below the vehicle."""


def _held(base: PathKind, formula: str, **held: float) -> PathKind:
    """The kind that is ``base`` with the parameters ``held`` at their values.

    Its compiled formula and the rest of its parameters, with their defaults and units, are the base's.
    """
    keep = [i for i, name in enumerate(base.names) if name not in held]
    return PathKind(
        base.kernel,
        tuple(base.names[i] for i in keep),
        tuple(base.defaults[i] for i in keep),
        tuple(base.units[i] for i in keep),
        formula,
        tuple(held.items()),
        base.names,
    )


PATH_KINDS["circle"] = _held(
    PATH_KINDS["helix"],
    "x = cx + r cos(2 pi t/period), y = cy + r sin(2 pi t/period), z = cz (a helix without rise)",
    rise=0.0,
)
PATH_KINDS["figure8"] = _held(
    PATH_KINDS["lemniscate"],
    "x = cx + a sin(w t), y = cy + b sin(w t) cos(w t), z = cz, w = 2 pi/period (a lemniscate without tilt)",
    tilt=0.0,
)


_POSITIVE = {"r": "the radius", "a": "the half length", "b": "the width", "period": "the period"}
"""Parameters that must be > 0, and what they are."""


@jit_borrowed
def desired3(kind: int, c: Array | tuple[float, ...], t: float) -> tuple[float, ...]:
    """``(x, y, z, ẋ, ẏ, ż, ẍ, ÿ, z̈)`` of path ``kind`` with parameters ``c`` at time ``t`` [s]."""
    if kind == 0:
        cx, cy, cz, r, rise, period = c[0], c[1], c[2], c[3], c[4], c[5]
        w = 2.0 * math.pi / period
        cw = math.cos(w * t)
        sw = math.sin(w * t)
        vz = -rise / period
        return (
            cx + r * cw,
            cy + r * sw,
            cz + vz * t,
            -r * w * sw,
            r * w * cw,
            vz,
            -r * w * w * cw,
            -r * w * w * sw,
            0.0,
        )
    if kind == 2:  # the paper's (uvms.scenario.trajectories.desired, kind 0) at depth cz
        x0, A, y0, B, cz, period = c[0], c[1], c[2], c[3], c[4], c[5]
        w = 2.0 * math.pi / period
        cw = math.cos(w * t)
        sw = math.sin(w * t)
        s2 = math.sin(2.0 * w * t)
        c2 = math.cos(2.0 * w * t)
        return (
            x0 - A * cw,
            y0 + B * sw * sw,
            cz,
            A * w * sw,
            B * w * s2,
            0.0,
            A * w * w * cw,
            2.0 * B * w * w * c2,
            0.0,
        )
    cx, cy, cz, a, b, tilt, period = c[0], c[1], c[2], c[3], c[4], c[5], c[6]
    w = 2.0 * math.pi / period
    sw = math.sin(w * t)
    cw = math.cos(w * t)
    s2 = math.sin(2.0 * w * t)
    c2 = math.cos(2.0 * w * t)
    s = 0.5 * b * s2  # b sin ωt cos ωt
    ds = b * w * c2
    dds = -2.0 * b * w * w * s2
    ct = math.cos(tilt)
    st = math.sin(tilt)
    return (
        cx + a * sw,
        cy + s * ct,
        cz + s * st,
        a * w * cw,
        ds * ct,
        ds * st,
        -a * w * w * sw,
        dds * ct,
        dds * st,
    )


@dataclass(frozen=True)
class GeneralPath:
    """A desired end-effector path in 3-D: a kind of :data:`PATH_KINDS` and its parameters (SI)."""

    kind: str = "helix"
    params: Mapping[str, float] = field(default_factory=dict)
    """Parameters of the kind; a missing one takes the kind's default."""

    def __post_init__(self) -> None:
        if self.kind not in PATH_KINDS:
            raise ValueError(f"path.kind = {self.kind!r}: must be one of {', '.join(PATH_KINDS)}")
        kind = PATH_KINDS[self.kind]
        problems = []
        for name, value in self.params.items():
            if name not in kind.names:
                problems.append(
                    f"path.params.{name}: not a parameter of a {self.kind} (it has {', '.join(kind.names)})"
                )
            elif isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                problems.append(f"path.params.{name} = {value!r}: must be a finite number")
        full = dict(zip(kind.names, kind.defaults, strict=True))
        full.update({k: float(v) for k, v in self.params.items() if k in full and not problems})
        for name, what in _POSITIVE.items():
            if name in full and not problems and not full[name] > 0.0:
                problems.append(f"path.params.{name} = {full[name]!r}: {what} must be > 0")
        if problems:
            raise ValueError("\n".join(problems))
        object.__setattr__(self, "params", full)

    def pack(self) -> tuple[int, Array]:
        """The compiled formula's index and parameter array."""
        kind = PATH_KINDS[self.kind]
        values = {**dict(kind.held), **self.params}
        layout = kind.layout or kind.names
        out = np.zeros(SLOTS)
        out[: len(layout)] = [values[n] for n in layout]
        return kind.kernel, out

    def evaluate(self, t: Any) -> Array:
        """Position, velocity and acceleration at the times ``t``: an array of shape (len(t), 9)."""
        index, c = self.pack()
        times = np.atleast_1d(np.asarray(t, dtype=np.float64))
        return np.array([desired3(index, c, float(ti)) for ti in times])

    def to_dict(self) -> dict[str, Any]:
        """Plain-typed form."""
        return {"kind": self.kind, "params": dict(self.params)}


SpatialPath = GeneralPath
"""The old name of :class:`GeneralPath` (a thin alias)."""
