"""The hydrostatic rest and rocking periods of a free body, against their closed forms.

One neutral rigid body (weight = buoyancy W), centre of gravity G and centre of buoyancy B in the
body frame. It rests where BG is vertical, B above G (Fossen 2011, §4.1): pitched by
``tan θ = −x_B / (z_B − z_G)`` when B sits ahead of G. Upright, it rocks with the stiffness
``W |BG|`` about G (the translations free, the body turns about G), so the periods are
``2π √(I / (W |BG|))`` with I about G.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from uvms.model.equilibrium import quaternion_zyx, resting_attitude, rocking_periods
from uvms.model.multibody import Multibody
from uvms.models import Base, Body, Inertia, ModelSpec, Water

MASS = 10.0
RHO = 1000.0
G = 9.81
Z_G = 0.02
IXX, IYY = 0.2, 0.5


def _hull(x_b: float, z_b: float, base: str = "free") -> ModelSpec:
    hull = Body(
        name="hull",
        mass=MASS,
        inertia=Inertia(ixx=IXX, iyy=IYY, izz=0.6),
        com=(0.0, 0.0, Z_G),
        volume=MASS / RHO,
        cob=(x_b, 0.0, z_b),
    )
    return ModelSpec(
        name="hull", base=Base(body="hull", joint=base), bodies=(hull,), water=Water(density=RHO, gravity=G)
    )


def test_rest_puts_the_centre_of_buoyancy_above_the_centre_of_gravity() -> None:
    x_b, z_b = 0.01, -0.01
    roll, pitch = resting_attitude(_hull(x_b, z_b), [], guess=(0.05, 0.0))
    assert roll == pytest.approx(0.0, abs=1e-10)
    assert pitch == pytest.approx(math.atan(-x_b / (z_b - Z_G)), abs=1e-10)  # +18.4 deg, bow up
    assert math.degrees(pitch) > 18.0


def test_rocking_periods_upright() -> None:
    rocking = rocking_periods(_hull(0.0, -0.01), [])
    K = MASS * G * (Z_G + 0.01)
    np.testing.assert_allclose(rocking.stiffness, np.diag([K, K]), rtol=1e-6, atol=1e-6)
    periods = sorted(2 * math.pi * math.sqrt(i / K) for i in (IXX, IYY))[::-1]
    np.testing.assert_allclose(rocking.periods, periods, rtol=1e-6)
    np.testing.assert_allclose(np.abs(rocking.modes), [[0.0, 1.0], [1.0, 0.0]], atol=1e-9)  # pitch first


def test_a_top_heavy_body_or_a_fixed_base_is_refused() -> None:
    with pytest.raises(ValueError, match="not stable"):
        resting_attitude(_hull(0.0, 0.05), [])  # B below G
    with pytest.raises(ValueError, match="needs a free base"):
        resting_attitude(_hull(0.0, -0.01, base="fixed"), [])
    with pytest.raises(ValueError, match="joints: 1 values, the model has 0"):
        resting_attitude(_hull(0.0, -0.01), [0.1])


def test_quaternion_zyx_is_fossens_rotation() -> None:
    # R = Rz(psi) Ry(theta) Rx(phi) (Fossen 2011, eq. 2.18), from the quaternion via the core
    phi, theta, psi = 0.3, -0.2, 1.1
    mb = Multibody(_hull(0.0, -0.01))
    q = mb.neutral()
    q[3:7] = quaternion_zyx(phi, theta, psi)
    R, _ = mb.frame_pose(q, "hull")
    c, s = math.cos, math.sin
    Rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    Ry = np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    Rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    np.testing.assert_allclose(R, Rz @ Ry @ Rx, atol=1e-12)
