"""Where a free-floating machine rests, and how it rocks about that rest: hydrostatics only.

For a free base with the arm held at given joint angles, the restoring forces ``g(q)`` (weight
``m g`` at each ``com``, buoyancy ``ρ g V`` at each ``cob``; Fossen 2011, eq. 4.6 for one body,
summed over the chain by the RNEA) turn the vehicle until their moment vanishes.
:func:`resting_attitude` solves for that roll and pitch without any dynamics;
:func:`rocking_periods` linearises ``g`` there and gives the undamped periods of the two rocking
modes (roll and pitch), with the translations and yaw free, as they are in water.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.optimize import root

from uvms.model.multibody import Multibody
from uvms.models.spec import ModelSpec

__all__ = ["Rocking", "quaternion_zyx", "resting_attitude", "rocking_periods"]

Array = npt.NDArray[np.float64]


def quaternion_zyx(roll: float, pitch: float, yaw: float = 0.0) -> Array:
    """Unit quaternion [w, x, y, z] of Fossen's zyx Euler angles [rad] (Fossen 2011, eq. 2.18)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    )


def _free(model: Multibody | ModelSpec) -> Multibody:
    mb = model if isinstance(model, Multibody) else Multibody(model)
    if mb.base != "free":
        raise ValueError(f"base = {mb.base!r}: a resting attitude needs a free base")
    return mb


def _q(mb: Multibody, roll: float, pitch: float, joints: Array) -> Array:
    q = mb.neutral()
    q[3:7] = quaternion_zyx(roll, pitch)
    q[7:] = joints
    return q


def resting_attitude(
    model: Multibody | ModelSpec, joints: Sequence[float] | Array, guess: tuple[float, float] = (0.0, 0.0)
) -> tuple[float, float]:
    """Roll φ and pitch θ [rad] (NED, zyx) at which the restoring moment vanishes, joints held.

    Solves ``g(q)[K] = g(q)[M] = 0`` (body-frame roll and pitch moments of weight and buoyancy
    about the vehicle origin) for φ and θ at yaw 0. A non-zero net weight (a machine not exactly
    neutral) would make the vehicle sink or rise while it rests; its moment about the origin is
    what is zeroed, which differs from the moment about the moving system's centre of mass by the
    net weight times a lever of centimetres.

    Raises
    ------
    ValueError
        If the base is not free, ``joints`` has the wrong length, or no rest is found (no
        restoring moment: the centres of gravity and buoyancy coincide, or it is top-heavy there).
    """
    mb = _free(model)
    jv = np.asarray(joints, dtype=np.float64)
    if jv.shape != (mb.nv - 6,):
        raise ValueError(
            f"joints: {jv.shape[0] if jv.ndim == 1 else jv.shape} values, the model has {mb.nv - 6}"
        )

    def moment(x: Array) -> Array:
        return np.asarray(mb.restoring_forces(_q(mb, float(x[0]), float(x[1]), jv))[3:5])

    sol = root(moment, np.asarray(guess, dtype=np.float64), method="hybr", options={"xtol": 1e-12})
    if not sol.success or not np.all(np.isfinite(sol.x)) or np.max(np.abs(moment(sol.x))) > 1e-8:
        raise ValueError(f"no resting attitude found for joints {jv.tolist()}: {sol.message}")
    roll, pitch = (float(x) for x in sol.x)
    stiffness = rocking_periods(mb, jv, (roll, pitch)).stiffness
    if np.any(np.linalg.eigvalsh(0.5 * (stiffness + stiffness.T)) <= 0.0):
        raise ValueError(
            f"joints {jv.tolist()}: the balance at roll {math.degrees(roll):.2f} deg, pitch "
            f"{math.degrees(pitch):.2f} deg is not stable (the machine is top-heavy there)"
        )
    return roll, pitch


@dataclass(frozen=True)
class Rocking:
    """The linearised rocking of a free machine about an attitude, joints held."""

    stiffness: Array
    """Restoring stiffness ``K = ∂g/∂δ`` on small body-frame rotations δ about x, y [N m/rad], 2 × 2."""
    inertia: Array
    """Effective inertia on those rotations with surge, sway, heave and yaw free [kg m²], 2 × 2
    (the Schur complement of the base block of ``M(q)``, added mass included)."""
    periods: Array
    """Undamped periods ``2π/ω`` of the two modes [s], longest first."""
    modes: Array
    """Mode shapes (columns, [roll; pitch]), unit length, in the order of ``periods``."""


def rocking_periods(
    model: Multibody | ModelSpec, joints: Sequence[float] | Array, attitude: tuple[float, float] | None = None
) -> Rocking:
    """The undamped roll and pitch periods about ``attitude`` (φ, θ [rad]; None = the rest).

    ``K`` by central differences of ``g`` over small rotations (1e-6 rad), ``M`` the base's 6 × 6
    block of the mass matrix with the joints locked, reduced to roll and pitch with the other four
    base coordinates free (they feel no hydrostatic stiffness); then ``K x = ω² M x``.
    """
    mb = _free(model)
    jv = np.asarray(joints, dtype=np.float64)
    if attitude is None:
        attitude = resting_attitude(mb, jv)
    q0 = _q(mb, attitude[0], attitude[1], jv)
    h = 1e-6
    K = np.zeros((2, 2))
    for j in range(2):
        dv = np.zeros(mb.nv)
        dv[3 + j] = h
        gp = mb.restoring_forces(mb.integrate(q0, dv, 1.0))
        gm = mb.restoring_forces(mb.integrate(q0, -dv, 1.0))
        K[:, j] = (gp[3:5] - gm[3:5]) / (2 * h)
    M = mb.mass_matrix(q0)[:6, :6]
    keep = [3, 4]
    free = [0, 1, 2, 5]
    Mkk = M[np.ix_(keep, keep)]
    Mkf = M[np.ix_(keep, free)]
    Mff = M[np.ix_(free, free)]
    Meff = Mkk - Mkf @ np.linalg.solve(Mff, Mkf.T)
    w2, vecs = np.linalg.eig(np.linalg.solve(Meff, K))
    w2 = np.real(w2)
    order = np.argsort(w2)
    periods = np.array([2 * math.pi / math.sqrt(x) if x > 0 else math.inf for x in w2[order]])
    modes = np.real(vecs[:, order])
    modes = modes / np.linalg.norm(modes, axis=0)
    return Rocking(stiffness=K, inertia=Meff, periods=periods, modes=modes)
