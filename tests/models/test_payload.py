"""``with_payload``: the composite body against the parallel-axis theorem, and against Pinocchio.

The payload is a point mass at a point of a frame: its body's mass, centre of mass and inertia are
the composite's (closed forms), the rigid-body terms of the whole model equal Pinocchio's with the
payload appended as a body of its own fixed to the frame's body, and the restoring forces change by
the payload's weight ``m g`` and buoyancy ``ρ V g`` acting at its point.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from tests.model.multibody_helpers import pin_model, random_chain, random_state, to_pin_q
from uvms.model.multibody import Multibody
from uvms.models import preset
from uvms.models.payload import payload_point, with_payload
from uvms.models.spec import rpy_matrix


def close(a: np.ndarray, b: np.ndarray, tol: float = 1e-10) -> None:
    np.testing.assert_allclose(a, b, rtol=0.0, atol=tol * max(1.0, float(np.abs(b).max())))


def test_the_composite_body_is_the_parallel_axis_sum() -> None:
    spec = preset("bluerov2-heavy-alpha")
    offset = (0.02, -0.01, 0.03)
    body, r = payload_point(spec, "end_effector", offset)
    f = next(x for x in spec.frames if x.name == "end_effector")
    assert body == f.body
    close(r, np.array(f.xyz) + rpy_matrix(f.rpy) @ np.array(offset))
    carried = with_payload(spec, "end_effector", 0.5, 1.94e-4, offset)
    b0 = next(b for b in spec.bodies if b.name == body)
    b1 = next(b for b in carried.bodies if b.name == body)
    assert b1.mass == pytest.approx(b0.mass + 0.5, abs=1e-15)
    c = (b0.mass * np.array(b0.com) + 0.5 * r) / (b0.mass + 0.5)
    close(np.array(b1.com), c, 1e-14)

    # Inertia about the origin is the sum of the parts' (the parallel-axis theorem at the origin).
    def about_origin(mass: float, com: np.ndarray, Ic: np.ndarray) -> np.ndarray:
        return Ic + mass * (com @ com * np.eye(3) - np.outer(com, com))

    whole = about_origin(b0.mass, np.array(b0.com), b0.inertia.matrix()) + about_origin(
        0.5, r, np.zeros((3, 3))
    )
    close(about_origin(b1.mass, np.array(b1.com), b1.inertia.matrix()), whole, 1e-13)
    assert b1.volume == pytest.approx(b0.volume + 1.94e-4, abs=1e-18)
    close(np.array(b1.cob), (b0.volume * np.array(b0.cob) + 1.94e-4 * r) / b1.volume, 1e-14)
    others = [(a, b) for a, b in zip(spec.bodies, carried.bodies, strict=True) if a.name != body]
    assert all(a == b for a, b in others), "only the holding body changes"


@pytest.mark.parametrize("base", ["free", "fixed"])
def test_rigid_terms_match_pinocchio_with_the_payload_as_a_body(base: str) -> None:
    rng = np.random.default_rng(23 + len(base))
    spec = random_chain(rng, 3, base)
    offset = (0.1, -0.2, 0.05)
    carried = with_payload(spec, "tool", 0.7, 0.0, offset)
    mb = Multibody(carried)
    model, joints, _ = pin_model(spec)
    body, r = payload_point(spec, "tool", offset)
    model.appendBodyToJoint(joints[body], pin.Inertia(0.7, r, np.zeros((3, 3))), pin.SE3.Identity())
    data = model.createData()
    for _ in range(2):
        q, v = random_state(rng, carried, mb.nq, mb.nv)
        tau = rng.uniform(-5.0, 5.0, mb.nv)
        qp = to_pin_q(carried, q)
        M = pin.crba(model, data, qp)
        close(mb.mass_matrix(q), np.triu(M) + np.triu(M, 1).T)
        close(mb.bias_forces(q, v), pin.rnea(model, data, qp, v, np.zeros(mb.nv)))
        close(mb.forward_dynamics(q, v, tau), pin.aba(model, data, qp, v, tau))


def test_restoring_forces_change_by_the_payloads_weight_and_buoyancy_at_its_point() -> None:
    spec = preset("bluerov2-heavy-alpha")
    rho, g = spec.water.density, spec.water.gravity
    m, V, offset = 0.5, 1.94e-4, (0.0, 0.0, 0.04)
    bare, carried = Multibody(spec), Multibody(with_payload(spec, "end_effector", m, V, offset))
    rng = np.random.default_rng(5)
    q, _ = random_state(rng, spec, bare.nq, bare.nv)
    # The payload's point in the earth frame, and the generalized force of a vertical force there.
    R, p = bare.frame_pose(q, "end_effector")
    J = bare.frame_jacobian(q, "end_effector")  # [ṗ; ω] of the frame's origin, earth frame
    point = p + R @ np.array(offset)
    # ṗ_point = ṗ + ω × (point − p) = ṗ − (point − p)^ ω
    arm = point - p
    skew = np.array([[0.0, -arm[2], arm[1]], [arm[2], 0.0, -arm[0]], [-arm[1], arm[0], 0.0]])
    Jp = J[:3] - skew @ J[3:]
    wet = np.array([0.0, 0.0, (m - rho * V) * g])  # down (+z, NED): weight minus buoyancy
    # g(q) is on the left of M v̇ + n = τ: a force f at the point adds −Jpᵀ f to it.
    close(carried.restoring_forces(q) - bare.restoring_forces(q), -Jp.T @ wet, 1e-9)
    assert (m - rho * V) * g == pytest.approx(3.0, abs=0.01)  # the 0.5 kg, 3 N wet (ρ = 1000 kg/m³)
