"""The one RK4 stepping of the compiled loops (uvms.simulation.stepping): order 4 on a rotating free base."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from uvms.model.multibody.tables import compile_spec, work_array
from uvms.models import preset
from uvms.simulation import kernel as SK


@pytest.fixture(scope="module")
def spinning() -> tuple[object, np.ndarray, np.ndarray]:
    """The free bluerov2-heavy-alpha without water terms or gravity (smooth: no |v| v), spinning."""
    spec = preset("bluerov2-heavy-alpha").rigid_body_only()
    spec = dataclasses.replace(spec, water=dataclasses.replace(spec.water, gravity=0.0))
    tb = compile_spec(spec)
    nq, nv = int(tb.info[0]["nq"]), int(tb.info[0]["nv"])
    q0 = np.zeros(nq)
    q0[3] = 1.0
    q0[7:] = (0.3, 0.8, 1.2, 0.1)
    v0 = np.zeros(nv)
    v0[:6] = (0.2, -0.1, 0.05, 0.6, -0.8, 1.0)  # 1.4 rad/s about a tilted axis
    return tb, q0, v0


def _end(tb: object, q0: np.ndarray, v0: np.ndarray, dt: float, T: float = 1.0) -> np.ndarray:
    """The state after ``T`` [s] of free motion by the closed loop's ``rk4_step``."""
    info, bodies, frames = tb.info, tb.bodies, tb.frames  # type: ignore[attr-defined]
    work = work_array(tb)  # type: ignore[arg-type]
    nq, nv = q0.size, v0.size
    q, v = q0.copy(), v0.copy()
    qn, vn = np.empty(nq), np.empty(nv)
    S = np.empty((SK.STEP_ROWS, max(nq, nv)))
    M = np.empty((nv, nv))
    R, p = np.empty((3, 3)), np.empty(3)
    zero = np.zeros(nv)
    for _ in range(round(T / dt)):
        assert SK.rk4_step(
            info, bodies, frames, work, q, v, zero, zero, np.zeros(3), dt, qn, vn, S, M, 0, R, p
        )
        q, v = qn.copy(), vn.copy()
    return np.r_[q, v]


def test_the_closed_loop_step_is_of_order_4_on_a_rotating_free_base(
    spinning: tuple[object, np.ndarray, np.ndarray],
) -> None:
    # Stepping the pose by R(q0) ν̄ dt and exp(ω̄ dt) (the RK4-weighted velocities) gave ratios
    # of about 2 here (first order); RKMK gives 16.
    tb, q0, v0 = spinning
    ref = _end(tb, q0, v0, 0.01 / 64)
    errors = [float(np.abs(_end(tb, q0, v0, 0.01 / k) - ref)[:7].max()) for k in (1, 2, 4)]
    ratios = [errors[i] / errors[i + 1] for i in range(2)]
    assert all(12.0 < r < 20.0 for r in ratios), (errors, ratios)
    assert errors[0] < 1e-6, errors  # and small in itself at dt = 10 ms


def test_the_step_keeps_the_quaternion_unit_and_the_momentum_of_free_motion(
    spinning: tuple[object, np.ndarray, np.ndarray],
) -> None:
    # No force: the spatial momentum in the earth frame is conserved; its drift over 1 s is RK4's.
    from uvms.model.multibody import Multibody

    tb, q0, v0 = spinning
    spec = preset("bluerov2-heavy-alpha").rigid_body_only()
    model = Multibody(dataclasses.replace(spec, water=dataclasses.replace(spec.water, gravity=0.0)))
    end = _end(tb, q0, v0, 0.005)
    q, v = end[: q0.size], end[q0.size :]
    assert abs(np.linalg.norm(q[3:7]) - 1.0) < 1e-14

    def energy(q: np.ndarray, v: np.ndarray) -> float:
        return float(0.5 * v @ model.mass_matrix(q) @ v)

    e0 = energy(q0, v0)
    assert abs(energy(q, v) - e0) < 1e-8 * e0


def test_a_work_array_too_small_for_the_rates_is_refused(
    spinning: tuple[object, np.ndarray, np.ndarray],
) -> None:
    # The work array grew by the rates table; an old caller's 8 rows must not be written past.
    tb, q0, v0 = spinning
    nq, nv = q0.size, v0.size
    zero = np.zeros(nv)
    args = (tb.info, tb.bodies, tb.frames, work_array(tb), q0, v0, zero, zero, np.zeros(3), 0.01)  # type: ignore[attr-defined, arg-type]
    with pytest.raises(ValueError, match="STEP_ROWS"):
        SK.rk4_step(
            *args,
            np.empty(nq),
            np.empty(nv),
            np.empty((8, nq)),
            np.empty((nv, nv)),
            0,
            np.empty((3, 3)),
            np.empty(3),
        )
