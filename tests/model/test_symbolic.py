"""Independent symbolic check of the planar UVMS dynamics.

The kinetic energy of the vehicle-manipulator system is written down here from first principles with
sympy: the vehicle's rigid body and its body-frame added mass, and for each link the rigid body at its
centre of mass and the link-frame added mass at mid-link, all from the forward kinematics of the base,
joint 2 and the end-effector. The inertia matrix is the Hessian of that energy in the velocities, the
Coriolis matrix follows from the Christoffel symbols of the inertia matrix, and the Lagrange equations
``d/dt(∂T/∂q̇) − ∂T/∂q`` are formed directly with symbolic accelerations. None of this is taken from the
package's own derivation; each quantity is lambdified to numpy and compared with the compiled model at
seeded random states, for the default parameters and for a deliberately asymmetric parameter set.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pytest
import sympy as sp

from uvms import ArmParams, LinkParams, PlanarUVMS, UVMSParams, VehicleParams, WaterParams

NQ = 5
N_STATES = 12
RTOL = 1e-10


def _asymmetric_params() -> UVMSParams:
    """Every relevant value distinct: anisotropic added mass, off-axis base, off-centre links."""
    base = UVMSParams.default()
    vehicle = replace(
        base.vehicle,
        mass=73.5,
        inertia_z=6.3,
        added_mass_x=21.7,
        added_mass_y=57.9,
        added_inertia_z=2.45,
    )
    assert isinstance(vehicle, VehicleParams)
    link1 = replace(
        base.arm.links[0],
        length=0.83,
        mass=6.1,
        inertia=0.41,
        com=0.29,
        added_mass_normal=5.3,
        added_mass_axial=0.7,
        added_inertia=0.23,
    )
    link2 = replace(
        base.arm.links[1],
        length=1.17,
        mass=4.7,
        inertia=0.53,
        com=0.71,
        added_mass_normal=9.1,
        added_mass_axial=0.45,
        added_inertia=0.61,
    )
    assert isinstance(link1, LinkParams)
    assert isinstance(link2, LinkParams)
    arm = ArmParams(base_offset=(0.37, -0.21), links=(link1, link2))
    return UVMSParams(vehicle=vehicle, arm=arm, water=WaterParams())


PARAM_SETS = {"default": UVMSParams.default(), "asymmetric": _asymmetric_params()}


@dataclass(frozen=True)
class Symbolic:
    """Lambdified functions of the symbolic model for one parameter set."""

    model: PlanarUVMS
    energy: Any  # (q, dq) -> T
    mass: Any  # q -> M, 5 x 5
    coriolis: Any  # (q, dq) -> C, 5 x 5
    lagrange: Any  # (q, dq, qdd) -> d/dt(dT/dqdot) - dT/dq, 5
    tip: Any  # q -> (x_t, y_t)


def _rot(angle: sp.Expr) -> sp.Matrix:
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, -s], [s, c]])


def _time_derivative(expr: sp.Expr, q: list[sp.Symbol], dq: list[sp.Symbol]) -> sp.Expr:
    return sum((sp.diff(expr, qi) * dqi for qi, dqi in zip(q, dq, strict=True)), sp.Integer(0))


def _derive(params: UVMSParams) -> Symbolic:
    q = list(sp.symbols("x y psi th1 th2", real=True))
    dq = list(sp.symbols("dx dy dpsi dth1 dth2", real=True))
    qdd = list(sp.symbols("ddx ddy ddpsi ddth1 ddth2", real=True))
    x, y, psi, th1, th2 = q

    v = params.vehicle
    links = params.arm.links
    bx, by = (sp.Float(c, 30) for c in params.arm.base_offset)

    def f(value: float) -> sp.Float:
        return sp.Float(value, 30)

    # Forward kinematics: positions of the base, of points along each link, and of the end-effector.
    origin = sp.Matrix([x, y])
    base = origin + _rot(psi) * sp.Matrix([bx, by])
    phi = [psi + th1, psi + th1 + th2]
    dphi = [_time_derivative(a, q, dq) for a in phi]
    axis = [sp.Matrix([sp.cos(a), sp.sin(a)]) for a in phi]
    joints = [base, base + f(links[0].length) * axis[0]]
    tip = joints[1] + f(links[1].length) * axis[1]

    def velocity(point: sp.Matrix) -> sp.Matrix:
        return point.applyfunc(lambda e: _time_derivative(e, q, dq))

    # Vehicle: rigid body at its centre of gravity plus body-frame added mass.
    vel0 = sp.Matrix(dq[:2])
    u0, v0 = _rot(psi).T * vel0
    T = f(0.5) * f(v.mass) * (dq[0] ** 2 + dq[1] ** 2) + f(0.5) * f(v.inertia_z) * dq[2] ** 2
    T += f(0.5) * (f(v.added_mass_x) * u0**2 + f(v.added_mass_y) * v0**2 + f(v.added_inertia_z) * dq[2] ** 2)

    # Links: rigid body at the centre of mass, link-frame added mass at mid-link.
    for k, link in enumerate(links):
        com_vel = velocity(joints[k] + f(link.com) * axis[k])
        T += f(0.5) * f(link.mass) * (com_vel.T * com_vel)[0] + f(0.5) * f(link.inertia) * dphi[k] ** 2
        mid_vel = velocity(joints[k] + f(link.length / 2) * axis[k])
        uk, vk = _rot(phi[k]).T * mid_vel
        T += f(0.5) * (
            f(link.added_mass_axial) * uk**2
            + f(link.added_mass_normal) * vk**2
            + f(link.added_inertia) * dphi[k] ** 2
        )

    # Inertia matrix: Hessian of T in the velocities (T is quadratic in dq, so M depends on q only).
    M = sp.Matrix(NQ, NQ, lambda i, j: sp.diff(T, dq[i], dq[j]))

    # Christoffel symbols of the first kind: C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) dq_k.
    dM = [M.diff(qk) for qk in q]  # dM[k][i, j] = dM_ij / dq_k
    C = sp.Matrix(
        NQ,
        NQ,
        lambda i, j: sum(
            (sp.Rational(1, 2) * (dM[k][i, j] + dM[j][i, k] - dM[i][j, k]) * dq[k] for k in range(NQ)),
            sp.Integer(0),
        ),
    )

    # Lagrange's equations with symbolic accelerations, straight from T (no Christoffel formula).
    lagrange = []
    for i in range(NQ):
        p_i = sp.diff(T, dq[i])
        dp_dt = sum(
            (sp.diff(p_i, q[j]) * dq[j] + sp.diff(p_i, dq[j]) * qdd[j] for j in range(NQ)),
            sp.Integer(0),
        )
        lagrange.append(dp_dt - sp.diff(T, q[i]))

    def lam(args: list[Any], expr: Any) -> Any:
        return sp.lambdify(args, expr, modules="numpy", cse=True)

    return Symbolic(
        model=PlanarUVMS(params),
        energy=lam([q, dq], T),
        mass=lam([q], M),
        coriolis=lam([q, dq], C),
        lagrange=lam([q, dq, qdd], sp.Matrix(lagrange)),
        tip=lam([q], tip),
    )


@pytest.fixture(scope="module", params=list(PARAM_SETS), ids=list(PARAM_SETS))
def sym(request: pytest.FixtureRequest) -> Symbolic:
    return _derive(PARAM_SETS[request.param])


def _states(seed: int, n: int = N_STATES) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q = np.concatenate([rng.uniform(-5.0, 5.0, 2), rng.uniform(-np.pi, np.pi, 3)])
        dq = rng.uniform(-2.0, 2.0, NQ)
        qdd = rng.uniform(-2.0, 2.0, NQ)
        out.append((q, dq, qdd))
    return out


def _close(ours: Any, ref: Any, what: str, q: np.ndarray, dq: np.ndarray | None = None) -> None:
    ours = np.asarray(ours, dtype=float)
    ref = np.asarray(ref, dtype=float)
    assert ours.shape == ref.shape, f"{what}: shape {ours.shape} != {ref.shape}"
    scale = max(float(np.max(np.abs(ref))), 1.0e-300)
    np.testing.assert_allclose(
        ours, ref, rtol=RTOL, atol=RTOL * scale, err_msg=f"{what} at q={q.tolist()}, dq={dq!r}"
    )


def test_mass_matrix_matches_symbolic(sym: Symbolic) -> None:
    for q, _, _ in _states(101):
        _close(sym.model.mass_matrix(q), sym.mass(q), "M(q)", q)


def test_kinetic_energy_matches_symbolic(sym: Symbolic) -> None:
    for q, dq, _ in _states(202):
        _close(sym.model.kinetic_energy(q, dq), sym.energy(q, dq), "T(q, dq)", q, dq)


def test_coriolis_matrix_matches_christoffel(sym: Symbolic) -> None:
    for q, dq, _ in _states(303):
        C = sym.coriolis(q, dq)
        _close(sym.model.coriolis_matrix(q, dq), C, "C(q, dq)", q, dq)
        still_water = sym.model.bias_forces(q, dq) - sym.model.damping_forces(q, dq)
        _close(still_water, C @ dq, "bias - damping = C dq", q, dq)


def test_end_effector_matches_forward_kinematics(sym: Symbolic) -> None:
    for q, _, _ in _states(404):
        _close(sym.model.end_effector(q), np.ravel(sym.tip(q)), "end-effector", q)


def test_lagrange_equations_match_model(sym: Symbolic) -> None:
    for q, dq, qdd in _states(505):
        m = sym.model
        model_side = m.mass_matrix(q) @ qdd + m.bias_forces(q, dq) - m.damping_forces(q, dq)
        _close(model_side, np.ravel(sym.lagrange(q, dq, qdd)), "M qdd + C dq (Lagrange)", q, dq)


def test_damping_is_not_trivial_in_the_comparison() -> None:
    # The still-water identity bias - damping = C dq must not hold merely because damping vanishes.
    model = PlanarUVMS(PARAM_SETS["asymmetric"])
    q, dq, _ = _states(606, 1)[0]
    assert np.max(np.abs(model.damping_forces(q, dq))) > 1.0
