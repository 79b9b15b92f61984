"""The closed-form strip-theory drag integral against numerical quadrature."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from uvms.model.strip import drag_exact


@pytest.mark.parametrize(
    ("length", "va", "vb"),
    [
        (0.8, 0.3, 1.1),
        (0.8, -0.3, -1.1),
        (0.5, 0.7, -0.2),
        (0.5, -0.9, 0.4),
        (1.2, 0.0, 0.6),
        (1.2, 0.5, 0.5),
    ],
)
def test_drag_exact_is_the_integral_of_abs_v_v(length: float, va: float, vb: float) -> None:
    def v(s: float) -> float:
        return va + (vb - va) * s / length

    root = [length * va / (va - vb)] if va * vb < 0 else None  # the kink of |v| v's derivative
    force = quad(lambda s: abs(v(s)) * v(s), 0.0, length, points=root, epsabs=1e-14)[0]
    moment = quad(lambda s: s * abs(v(s)) * v(s), 0.0, length, points=root, epsabs=1e-14)[0]
    f, m = drag_exact(length, va, vb)
    assert f == pytest.approx(force, rel=1e-12, abs=1e-15)
    assert m == pytest.approx(moment, rel=1e-12, abs=1e-15)


def test_drag_exact_is_odd_in_the_velocity() -> None:
    rng = np.random.default_rng(3)
    for length, va, vb in rng.uniform(-1.0, 1.0, (50, 3)):
        f, m = drag_exact(abs(length), va, vb)
        g, n = drag_exact(abs(length), -va, -vb)
        assert (g, n) == pytest.approx((-f, -m), rel=1e-13, abs=1e-16)
