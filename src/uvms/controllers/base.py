"""What the sliding-mode controllers share: ``sig``, ``sat``, gain validation, the law's shape.

Every controller here is a task-space sliding-mode law of one form (EQUATIONS.md §3)

    F_μ = Λ̂ [ μ̈_d + a(e, ė) + K sat(s, Φ) ] + N̂_μ − τ̂_dis

with per-axis (diagonal) gains, so that each controller only says, axis by axis, what its sliding
variable ``s(e, ė)`` is, what its equivalent-control term ``a(e, ė)`` is and what ``∂s/∂ė`` is (the
disturbance observer's coupling term, eq. 20, uses it). Its compiled ``surface(g, e, ė)`` returns
``(s, a, ∂s/∂ė)`` for one axis, ``g`` being that axis' packed gains ``[K, Φ, ...]``.
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms._jit import jit

GAIN_SLOTS = 8
"""Packed gains per axis: ``[K, Φ, c2, ..., c7]``; a controller uses as many ``c`` as it needs."""

Pair = tuple[float, float]
GainRow = npt.NDArray[np.float64] | tuple[float, ...]
"""One axis' packed gains, as an array or a tuple (the kernel passes tuples: no reference counts)."""


class GainWarning(UserWarning):
    """A gain is allowed but breaks a condition the paper states (e.g. γ ≤ p/q)."""


@jit
def sig(x: float, a: float) -> float:
    """``sig^a(x) = |x|^a sign(x)`` (EQUATIONS.md notation); odd, finite for negative ``x``."""
    if x > 0.0:
        return float(x**a)
    if x < 0.0:
        return -float((-x) ** a)
    return 0.0


@jit
def sat(s: float, phi: float) -> float:
    """Boundary-layer saturation (eq. 13): ``sign(s)`` outside ``|s| > Φ``, ``s / Φ`` inside."""
    if s > phi:
        return 1.0
    if s < -phi:
        return -1.0
    return s / phi


def pair(owner: str, name: str, value: Any) -> Pair:
    """A per-axis gain: a number (the same on both axes) or two numbers, finite and > 0."""
    values = (value, value) if isinstance(value, int | float) else tuple(value)
    if len(values) != 2 or not all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) and v > 0 for v in values
    ):
        raise ValueError(f"{owner}.{name} = {value!r}: must be a finite number > 0, or two of them (x, y)")
    return float(values[0]), float(values[1])


def normalise_pairs(obj: Any, names: tuple[str, ...]) -> None:
    """Validate and store the per-axis gains ``names`` of the frozen dataclass ``obj``."""
    for name in names:
        object.__setattr__(obj, name, pair(type(obj).__name__, name, getattr(obj, name)))


def check_exponents(owner: str, p: Any, q: Any) -> None:
    """P and q positive odd integers with 1 < p/q < 2 (the non-singular terminal surfaces)."""
    for name, value in (("p", p), ("q", q)):
        if isinstance(value, bool) or not isinstance(value, int) or value <= 0 or value % 2 == 0:
            raise ValueError(f"{owner}.{name} = {value!r}: must be a positive odd integer")
    if not 1 < p / q < 2:
        raise ValueError(f"{owner}.p/q = {p}/{q} = {p / q:.4g}: the rule is 1 < p/q < 2")


def pack_rows(gains: Any, extra: tuple[str, ...], scalars: tuple[float, ...] = ()) -> npt.NDArray[np.float64]:
    """Pack ``[K, Φ, *extra per axis, *scalars]`` into the 2 × :data:`GAIN_SLOTS` kernel array."""
    out = np.zeros((2, GAIN_SLOTS))
    for axis in range(2):
        row = [gains.K[axis], gains.Phi[axis], *(getattr(gains, n)[axis] for n in extra), *scalars]
        out[axis, : len(row)] = row
    return out


def gains_to_dict(gains: Any) -> dict[str, Any]:
    """Plain-typed dict of a gains dataclass (pairs as lists)."""
    return {f.name: list(v) if isinstance(v := getattr(gains, f.name), tuple) else v for f in fields(gains)}
