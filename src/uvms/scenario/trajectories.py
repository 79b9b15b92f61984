"""Desired end-effector trajectories μ_d(t), twice differentiable (the paper's Assumption 4).

Each kind is a compiled formula of ``t`` and a few parameters, dispatched by an integer in the
kernel; :class:`Trajectory` is the validated, named face of it.

- ``paper``: ``x_d = x0 − A cos ωt``, ``y_d = y0 + B sin² ωt`` (defaults x0 = 1, A = 2.5, y0 = 0,
  B = 3.5, ω = 2π/200): fitted to the paper's Fig. 4 box, starts at rest at (−1.5, 0) and passes
  near the t = 30 s inset (``substitute-parameters.md``).
- ``circle``: ``x_d = cx − r + r cos ωt``, ``y_d = cy + r sin ωt``: starts at ``(cx, cy)``, moving
  at ``r ω`` (so the start shows a reaching phase).
- ``figure8``: Gerono's lemniscate ``x_d = cx + a sin ωt``, ``y_d = cy + b sin ωt cos ωt``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms._jit import jit

TRAJECTORY_SLOTS = 6

KINDS: dict[str, tuple[int, tuple[str, ...], tuple[float, ...]]] = {
    "paper": (0, ("x0", "A", "y0", "B", "omega"), (1.0, 2.5, 0.0, 3.5, 2 * math.pi / 200)),
    "circle": (1, ("cx", "cy", "r", "omega"), (-1.5, 0.0, 1.0, 2 * math.pi / 100)),
    "figure8": (2, ("cx", "cy", "a", "b", "omega"), (-1.5, 0.0, 2.0, 1.5, 2 * math.pi / 200)),
}
"""Kind name → (kernel index, parameter names, default values)."""


@jit
def desired(
    kind: int, c: npt.NDArray[np.float64] | tuple[float, ...], t: float
) -> tuple[float, float, float, float, float, float]:
    """``(x_d, y_d, ẋ_d, ẏ_d, ẍ_d, ÿ_d)`` at time ``t`` [s] for trajectory ``kind`` with parameters ``c``."""
    if kind == 0:
        x0, A, y0, B, w = c[0], c[1], c[2], c[3], c[4]
        cw = math.cos(w * t)
        sw = math.sin(w * t)
        s2 = math.sin(2.0 * w * t)
        c2 = math.cos(2.0 * w * t)
        return (x0 - A * cw, y0 + B * sw * sw, A * w * sw, B * w * s2, A * w * w * cw, 2.0 * B * w * w * c2)
    if kind == 1:
        cx, cy, r, w = c[0], c[1], c[2], c[3]
        cw = math.cos(w * t)
        sw = math.sin(w * t)
        return (cx - r + r * cw, cy + r * sw, -r * w * sw, r * w * cw, -r * w * w * cw, -r * w * w * sw)
    cx, cy, a, b, w = c[0], c[1], c[2], c[3], c[4]
    sw = math.sin(w * t)
    cw = math.cos(w * t)
    s2 = math.sin(2.0 * w * t)
    c2 = math.cos(2.0 * w * t)
    return (cx + a * sw, cy + 0.5 * b * s2, a * w * cw, b * w * c2, -a * w * w * sw, -2.0 * b * w * w * s2)


@dataclass(frozen=True)
class Trajectory:
    """A desired end-effector path: a kind of :data:`KINDS` and its parameters (SI units, rad/s)."""

    kind: str = "paper"
    params: dict[str, float] = field(default_factory=dict)
    """Parameters of the kind; missing ones take the kind's defaults."""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"Trajectory.kind = {self.kind!r}: known kinds are {', '.join(KINDS)}")
        _, names, defaults = KINDS[self.kind]
        unknown = sorted(set(self.params) - set(names))
        if unknown:
            raise ValueError(
                f"Trajectory.params: unknown {unknown} for kind {self.kind!r}; known: {list(names)}"
            )
        full = dict(zip(names, defaults, strict=True))
        for name, value in self.params.items():
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                raise ValueError(f"Trajectory.params.{name} = {value!r}: must be a finite number")
            full[name] = float(value)
        object.__setattr__(self, "params", full)

    def pack(self) -> tuple[int, npt.NDArray[np.float64]]:
        """The kernel index and parameter array of this trajectory."""
        index, names, _ = KINDS[self.kind]
        out = np.zeros(TRAJECTORY_SLOTS)
        out[: len(names)] = [self.params[n] for n in names]
        return index, out

    def evaluate(self, t: Any) -> npt.NDArray[np.float64]:
        """``μ_d, μ̇_d, μ̈_d`` at the times ``t``: an array of shape (len(t), 6)."""
        index, c = self.pack()
        times = np.atleast_1d(np.asarray(t, dtype=np.float64))
        return np.array([desired(index, c, float(ti)) for ti in times])

    def to_dict(self) -> dict[str, Any]:
        """Plain-typed form."""
        return {"kind": self.kind, "params": dict(self.params)}
