"""``PlanarUVMS``: the Python face of the compiled model.

Every method checks its inputs (shape, finiteness) and calls the compiled functions of
:mod:`uvms.model.kinematics`, :mod:`uvms.model.dynamics` and :mod:`uvms.model.task_space`; the
physics is written only there. Arrays returned are new; nothing is mutated.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from uvms.model.dynamics import coriolis_matrix_into, forward_dynamics_into, kinetic_energy, terms
from uvms.model.kinematics import end_effector, jacobian_dot_qdot, jacobian_into
from uvms.model.linalg import mirror_upper
from uvms.model.plant import pack
from uvms.model.task_space import task_space_into, task_space_work
from uvms.params import UVMSParams

if TYPE_CHECKING:
    from uvms.model.multibody import Multibody
    from uvms.models import ModelSpec

Array = npt.NDArray[np.float64]
NQ = 5
"""Number of generalised coordinates ``q = [x, y, ψ, θ1, θ2]``."""


def as_vector(value: Any, name: str, size: int) -> Array:
    """Return ``value`` as a finite float64 vector of length ``size``, or raise ``ValueError``."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} = {value!r}: must be {size} numbers") from exc
    if arr.shape != (size,):
        raise ValueError(f"{name} has shape {arr.shape}: must have shape ({size},)")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} = {arr.tolist()}: every entry must be finite")
    return np.ascontiguousarray(arr)


@dataclass(frozen=True)
class TaskSpace:
    """Task-space quantities at one state (EQUATIONS.md §2)."""

    Lambda: Array
    """Task-space inertia ``Λ = (J M⁻¹ Jᵀ)⁻¹`` [kg], 2 × 2."""
    N_mu: Array
    """Task-space bias ``N_μ = Λ (J M⁻¹ n − J̇ q̇)`` [N], 2."""
    J: Array
    """Task Jacobian ``∂μ/∂q``, 2 × 5."""
    J_bar: Array
    """Dynamically consistent inverse ``J̄ = M⁻¹ Jᵀ Λ``, 5 × 2."""
    null_projector: Array
    """``I₅ − Jᵀ J̄ᵀ``, 5 × 5: joint-space commands through it leave ``μ̈`` untouched."""


class PlanarUVMS:
    """The planar vehicle (x, y, ψ) carrying a 2R arm, in water.

    State ``q = [x, y, ψ, θ1, θ2]`` [m, m, rad, rad, rad] in the earth frame, velocities ``dq``,
    generalised forces ``tau = [X, Y, N, τ1, τ2]`` [N, N, N m, N m, N m] (earth-frame force on the
    vehicle, yaw moment, joint torques), and the ocean current ``(V_cx, V_cy)`` [m/s] in the earth
    frame. See :mod:`uvms.model.dynamics` for the equations and the modelling choices.
    """

    def __init__(self, params: UVMSParams | None = None) -> None:
        if params is None:
            params = UVMSParams.default()
        if not isinstance(params, UVMSParams):
            raise ValueError(f"params = {params!r}: must be a UVMSParams")
        self.params = params
        record = np.array([pack(params)])
        record.setflags(write=False)
        self.packed = record[0]
        """The parameter record the compiled model reads (:data:`uvms.model.plant.PARAMS`), read-only."""

    def __repr__(self) -> str:
        return f"PlanarUVMS({self.params!r})"

    @cached_property
    def spec(self) -> ModelSpec:
        """The same plant in the general core's description (:func:`uvms.models.from_planar_params`).

        A planar base with two z-axis revolute links, the numbers of :attr:`params`; for the default
        parameters it is the ``paper-planar`` preset.
        """
        from uvms.models import from_planar_params

        return from_planar_params(self.params)

    @cached_property
    def multibody(self) -> Multibody:
        """The general core's model of the same plant: ``uvms.Multibody(self.spec)``.

        Its dynamics, kinematics and task space agree with this class's to 1e-10 relative (the
        link drag in the same closed form); this class stays the planar API, its compiled
        functions the paper's closed loop.
        """
        from uvms.model.multibody import Multibody

        return Multibody(self.spec)

    def _state(self, q: Any, dq: Any) -> tuple[Array, Array]:
        return as_vector(q, "q", NQ), as_vector(dq, "dq", NQ)

    def _terms(self, q: Any, dq: Any, current: Any) -> tuple[Array, Array, Array]:
        qv, dqv = self._state(q, dq)
        vc = as_vector(current, "current", 2)
        M = np.empty((NQ, NQ))
        h = np.empty(NQ)
        d = np.empty(NQ)
        terms(self.packed, qv, dqv, vc[0], vc[1], M, h, d)
        mirror_upper(M)
        return M, h, d

    def mass_matrix(self, q: Any) -> Array:
        """Inertia matrix ``M(q)`` including added mass, 5 × 5, symmetric positive definite."""
        return self._terms(q, np.zeros(NQ), (0.0, 0.0))[0]

    def coriolis_matrix(self, q: Any, dq: Any) -> Array:
        """Christoffel Coriolis and centripetal matrix ``C(q, q̇)`` of ``M`` (``Ṁ − 2C`` skew)."""
        qv, dqv = self._state(q, dq)
        C = np.empty((NQ, NQ))
        coriolis_matrix_into(self.packed, qv, dqv, C, np.empty((NQ, NQ)), np.empty((4, NQ)))
        return C

    def bias_forces(self, q: Any, dq: Any, current: Any = (0.0, 0.0)) -> Array:
        """All of ``n(q, q̇, V_c)`` in ``M q̈ + n = τ + τ_ext``.

        In still water ``n = C(q, q̇) q̇ + D(q, q̇) q̇ + G(q)``; with a current, the added-mass
        Coriolis and centripetal terms act on the water-relative velocity as well.
        """
        _, h, d = self._terms(q, dq, current)
        return h + d

    def damping_forces(self, q: Any, dq: Any, current: Any = (0.0, 0.0)) -> Array:
        """``D(q, q̇) q̇`` [N, N m]: hull damping, link cross-flow drag and joint friction.

        Evaluated on the velocity relative to the water; ``q̇ᵀ D q̇ ≥ 0`` in still water.
        """
        return self._terms(q, dq, current)[2]

    def restoring_forces(self, q: Any) -> Array:
        """``G(q)``: zero, a neutrally buoyant system in a horizontal plane (EQUATIONS.md §1)."""
        as_vector(q, "q", NQ)
        return np.zeros(NQ)

    def end_effector(self, q: Any) -> Array:
        """End-effector position ``μ = (x_t, y_t)`` [m] in the earth frame (eq. 2)."""
        qv = as_vector(q, "q", NQ)
        return np.array(end_effector(self.packed, qv))

    def jacobian(self, q: Any) -> Array:
        """Task Jacobian ``J(q)``, 2 × 5 (eq. 3)."""
        qv = as_vector(q, "q", NQ)
        J = np.empty((2, NQ))
        jacobian_into(self.packed, qv, J)
        return J

    def jacobian_dot_qdot(self, q: Any, dq: Any) -> Array:
        """``J̇(q, q̇) q̇`` [m/s²]."""
        qv, dqv = self._state(q, dq)
        return np.array(jacobian_dot_qdot(self.packed, qv, dqv))

    def kinetic_energy(self, q: Any, dq: Any) -> float:
        """``T = ½ q̇ᵀ M(q) q̇`` [J], the fluid's kinetic energy (added mass) included."""
        qv, dqv = self._state(q, dq)
        return float(kinetic_energy(self.packed, qv, dqv, np.empty((NQ, NQ)), np.empty(NQ), np.empty(NQ)))

    def forward_dynamics(
        self,
        q: Any,
        dq: Any,
        tau: Any,
        current: Any = (0.0, 0.0),
        tau_ext: Any | None = None,
    ) -> Array:
        """Accelerations ``q̈`` from ``M q̈ + n(q, q̇, V_c) = τ + τ_ext`` (eq. 1)."""
        qv, dqv = self._state(q, dq)
        tv = as_vector(tau, "tau", NQ)
        vc = as_vector(current, "current", 2)
        ext = np.zeros(NQ) if tau_ext is None else as_vector(tau_ext, "tau_ext", NQ)
        ddq = np.empty(NQ)
        ok = forward_dynamics_into(
            self.packed, qv, dqv, tv, vc[0], vc[1], ext, ddq, np.empty((NQ, NQ)), np.empty(NQ), np.empty(NQ)
        )
        if not ok:  # pragma: no cover - validated parameters make M positive definite
            raise FloatingPointError(f"mass matrix not positive definite at q = {qv.tolist()}")
        return ddq

    def task_space(self, q: Any, dq: Any, current: Any = (0.0, 0.0)) -> TaskSpace:
        """Λ, N_μ, J, J̄ and the null-space projector at ``(q, q̇)`` (EQUATIONS.md §2)."""
        qv, dqv = self._state(q, dq)
        vc = as_vector(current, "current", 2)
        out = TaskSpace(
            Lambda=np.empty((2, 2)),
            N_mu=np.empty(2),
            J=np.empty((2, NQ)),
            J_bar=np.empty((NQ, 2)),
            null_projector=np.empty((NQ, NQ)),
        )
        ok = task_space_into(
            self.packed,
            qv,
            dqv,
            vc[0],
            vc[1],
            out.Lambda,
            out.N_mu,
            out.J,
            out.J_bar,
            out.null_projector,
            *task_space_work(),
        )
        if not ok:  # pragma: no cover - J has full rank through the vehicle's x and y
            raise FloatingPointError(f"task-space inertia singular at q = {qv.tolist()}")
        return out
