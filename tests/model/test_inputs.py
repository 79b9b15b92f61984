"""Bad states and inputs get a ValueError naming the argument, not a NumPy broadcasting error."""

from __future__ import annotations

import numpy as np
import pytest

from uvms import PlanarUVMS

Q = np.zeros(5)


@pytest.fixture(scope="module")
def model() -> PlanarUVMS:
    return PlanarUVMS()


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda m: m.mass_matrix(np.zeros(4)), r"q has shape \(4,\)"),
        (lambda m: m.mass_matrix(np.zeros((5, 1))), r"q has shape \(5, 1\)"),
        (lambda m: m.mass_matrix([0, 0, np.nan, 0, 0]), r"q = .*finite"),
        (lambda m: m.mass_matrix("abc"), r"q = 'abc'"),
        (lambda m: m.coriolis_matrix(Q, np.zeros(6)), r"dq has shape"),
        (lambda m: m.forward_dynamics(Q, Q, np.zeros(3)), r"tau has shape"),
        (lambda m: m.forward_dynamics(Q, Q, Q, current=(0.1,)), r"current has shape"),
        (lambda m: m.forward_dynamics(Q, Q, Q, tau_ext=[np.inf] * 5), r"tau_ext = .*finite"),
        (lambda m: m.damping_forces(Q, [0, 0, 0, 0, np.inf]), r"dq = .*finite"),
        (lambda m: m.task_space(Q, Q, current=(np.nan, 0.0)), r"current = .*finite"),
        (lambda m: m.end_effector([1, 2, 3]), r"q has shape"),
        (lambda m: m.jacobian_dot_qdot(Q, None), r"dq"),
    ],
)
def test_bad_input(model: PlanarUVMS, call, match: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match=match):
        call(model)


def test_model_refuses_non_params() -> None:
    with pytest.raises(ValueError, match="params"):
        PlanarUVMS({"vehicle": {}})  # type: ignore[arg-type]


def test_methods_do_not_mutate_their_inputs(model: PlanarUVMS) -> None:
    q = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    dq = np.array([0.5, 0.4, 0.3, 0.2, 0.1])
    q0, dq0 = q.copy(), dq.copy()
    model.forward_dynamics(q, dq, np.ones(5), (0.1, 0.2))
    model.task_space(q, dq)
    model.coriolis_matrix(q, dq)
    np.testing.assert_array_equal(q, q0)
    np.testing.assert_array_equal(dq, dq0)
