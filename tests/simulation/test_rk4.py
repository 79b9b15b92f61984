"""The RK4 integrator: fourth-order convergence against a fine reference, and input checks."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import asymmetric_params
from uvms.errors import SimulationDiverged
from uvms.simulation import release

Q0 = np.array([0.0, 0.0, 0.2, 0.9, -1.3])
DQ0 = np.array([0.4, -0.3, 0.6, -1.0, 1.4])


def test_rk4_error_falls_sixteenfold_per_halving() -> None:
    """Smooth dynamics (rigid bodies, linear damping only): global error ∝ dt⁴."""
    params = asymmetric_params().rigid_body_only()
    tau = (3.0, -2.0, 1.0, 0.5, 0.2)

    def final(dt: float) -> np.ndarray:
        run = release(params, q0=Q0, dq0=DQ0, current=(0.0, 0.0), duration=1.6, dt=dt, log_dt=0.4, tau=tau)
        return np.concatenate([run.q[-1], run.dq[-1]])

    reference = final(0.4 / 2048)
    errors = np.array([np.abs(final(dt) - reference).max() for dt in (0.4 / 32, 0.4 / 64, 0.4 / 128)])
    orders = np.log2(errors[:-1] / errors[1:])
    np.testing.assert_allclose(orders, 4.0, atol=0.2)


def test_divergence_keeps_the_run_so_far() -> None:
    """A step far too large for the stiff hull damping blows up; the error says when and keeps the log."""
    with pytest.raises(SimulationDiverged) as info:
        release(q0=Q0, dq0=DQ0 * 20, duration=50.0, dt=0.5, log_dt=0.5)
    exc = info.value
    assert 0.0 <= exc.time < 50.0
    assert np.all(np.isfinite(exc.q))
    assert np.all(np.isfinite(exc.dq))
    assert len(exc.result.t) >= 1
    assert exc.result.t[-1] <= exc.time
    assert "diverged at t =" in str(exc)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"dt": 0.0}, "dt"),
        ({"duration": -1.0}, "duration"),
        ({"dt": 1e-3, "log_dt": 1.5e-3}, "log_dt"),
        ({"q0": (0.0, 0.0)}, "q0"),
        ({"current": (np.nan, 0.0)}, "current"),
    ],
)
def test_bad_input_is_refused(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        release(**kwargs)  # type: ignore[arg-type]
