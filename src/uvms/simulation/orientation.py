"""The orientation error of the pose task (m = 6), compiled: unit quaternions, no singularity.

The pose task's rows are ``[p; ω]`` of the end-effector frame, both in the **earth frame** (NED):
``ω`` is rows 3-5 of :func:`~uvms.model.multibody.algorithms.frame_jacobian`, with ``Ṙ = S(ω) R``
for the frame's axes ``R`` (frame → earth). The orientation error is the vector part of the
quaternion error ``Q̃ = Q_d ⊗ Q⁻¹`` (the rotation ``R_d Rᵀ`` that takes the frame to the desired
orientation, seen in the earth frame), doubled and signed for the short way:

    η̃ = η η_d + ε_dᵀ ε
    ε̃ = η ε_d − η_d ε − ε_d × ε            (Siciliano et al., *Robotics: Modelling, Planning and
                                            Control*, Springer 2009, eq. 3.91)
    e_o = 2 sign(η̃) ε̃                      [rad]  (sign(0) = +1)

with ``Q = (η, ε)`` the frame's and ``Q_d = (η_d, ε_d)`` the desired unit quaternion (scalar
first, Hamilton product). For a desired orientation ``R_d = Rot(n, θ) R`` (the frame turned by
``θ`` about the earth-frame unit axis ``n``), ``e_o = 2 sin(θ/2) n`` for ``0 <= θ <= π`` and
``−2 sin(θ/2) n`` (the turn by ``2π − θ`` about ``−n``, the short way) for ``π < θ < 2π``. It is
defined at every orientation (no representation singularity, unlike Euler angles) and is the
rotation vector to first order: ``e_o = θ n + O(θ³)``. It is the same in ``Q`` and ``−Q``.
Its rate along a motion, with ``Q̇ = ½ (0, ω) ⊗ Q``:

    ė_o = |η̃| (ω_d − ω) + ½ e_o × (ω_d − ω) − e_o × ω_d      (:func:`orientation_error_rate`)

so ``ė_o = ω_d − ω`` at zero error; the sliding surfaces take ``ω_d − ω`` as the error's rate
(as Siciliano et al.'s resolved-acceleration orientation control does) and ``ω̇_d − ω̇`` as
its second derivative. With ``ω_d = 0`` (the pose task holds a constant orientation) and CSMC's
``s = ė + λ e`` held at 0, ``ω = λ e_o`` and ``ė_o = −λ |η̃| e_o`` (``e_o × e_o = 0``): the error
shrinks along its own direction short of a half turn.

The rotation angle between the frame and the desired orientation, ``θ = 2 atan2(‖ε̃‖, |η̃|)`` in
``[0, π]``, is the figure the metrics report (:func:`rotation_angle`).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from uvms._jit import jit, jit_inline

__all__ = [
    "orientation_error",
    "orientation_error_rate",
    "quat_mul",
    "rotation_angle",
    "rotation_quaternion",
    "rpy_quaternion",
]

Array = npt.NDArray[np.float64]
Quat = tuple[float, float, float, float]
Vec3 = tuple[float, float, float]


@jit_inline
def quat_mul(a0: float, a1: float, a2: float, a3: float, b0: float, b1: float, b2: float, b3: float) -> Quat:
    """The Hamilton product ``a ⊗ b`` of quaternions ``(w, x, y, z)``."""
    return (
        a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
        a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
        a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
        a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0,
    )


@jit
def rpy_quaternion(roll: float, pitch: float, yaw: float) -> Quat:
    """Unit quaternion ``(w, x, y, z)`` of the roll-pitch-yaw angles [rad]: ``R = R_z(ψ) R_y(θ) R_x(φ)``.

    Fossen's zyx convention (*Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.,
    2021, §2.2), the frame's axes in the earth frame: the product ``q_z(ψ) ⊗ q_y(θ) ⊗ q_x(φ)``.
    """
    cr = math.cos(0.5 * roll)
    sr = math.sin(0.5 * roll)
    cp = math.cos(0.5 * pitch)
    sp = math.sin(0.5 * pitch)
    cy = math.cos(0.5 * yaw)
    sy = math.sin(0.5 * yaw)
    return (
        cy * cp * cr + sy * sp * sr,
        cy * cp * sr - sy * sp * cr,
        cy * sp * cr + sy * cp * sr,
        sy * cp * cr - cy * sp * sr,
    )


@jit
def rotation_quaternion(R: Array) -> Quat:
    """Unit quaternion ``(w, x, y, z)`` of the rotation matrix ``R`` (3 × 3), by Shepperd's method.

    The inverse of :func:`uvms.model.spatial.quat_rotation` (up to the sign of the quaternion):
    the largest of ``|w|, |x|, |y|, |z|`` is taken from the diagonal and the others from sums and
    differences of the off-diagonal entries, so that no division is by a small number at any
    rotation (S. W. Shepperd, "Quaternion from rotation matrix", J. Guidance and Control 1(3),
    1978).
    """
    r00 = R[0, 0]
    r11 = R[1, 1]
    r22 = R[2, 2]
    tr = r00 + r11 + r22
    if tr >= r00 and tr >= r11 and tr >= r22:
        w = 0.5 * math.sqrt(max(1.0 + tr, 0.0))
        f = 0.25 / w
        return w, (R[2, 1] - R[1, 2]) * f, (R[0, 2] - R[2, 0]) * f, (R[1, 0] - R[0, 1]) * f
    if r00 >= r11 and r00 >= r22:
        x = 0.5 * math.sqrt(max(1.0 + r00 - r11 - r22, 0.0))
        f = 0.25 / x
        return (R[2, 1] - R[1, 2]) * f, x, (R[0, 1] + R[1, 0]) * f, (R[0, 2] + R[2, 0]) * f
    if r11 >= r22:
        y = 0.5 * math.sqrt(max(1.0 - r00 + r11 - r22, 0.0))
        f = 0.25 / y
        return (R[0, 2] - R[2, 0]) * f, (R[0, 1] + R[1, 0]) * f, y, (R[1, 2] + R[2, 1]) * f
    z = 0.5 * math.sqrt(max(1.0 - r00 - r11 + r22, 0.0))
    f = 0.25 / z
    return (R[1, 0] - R[0, 1]) * f, (R[0, 2] + R[2, 0]) * f, (R[1, 2] + R[2, 1]) * f, z


@jit
def orientation_error(
    wd: float, xd: float, yd: float, zd: float, w: float, x: float, y: float, z: float
) -> tuple[float, float, float, float]:
    """``(e_o, |η̃|)``: the error ``2 sign(η̃) ε̃`` [rad] (earth frame) of ``Q = (w, x, y, z)`` from ``Q_d``.

    Both quaternions unit, scalar first; ``ε̃ = η ε_d − η_d ε − ε_d × ε`` (Siciliano eq. 3.91, the
    vector part of ``Q_d ⊗ Q⁻¹``), ``η̃ = η η_d + ε_dᵀ ε`` its scalar part. See the module's text.
    """
    eta_e = w * wd + x * xd + y * yd + z * zd
    ex = w * xd - wd * x - (yd * z - zd * y)
    ey = w * yd - wd * y - (zd * x - xd * z)
    ez = w * zd - wd * z - (xd * y - yd * x)
    g = 2.0 if eta_e >= 0.0 else -2.0
    return g * ex, g * ey, g * ez, abs(eta_e)


@jit
def rotation_angle(e0: float, e1: float, e2: float, eta_abs: float) -> float:
    """The angle [rad] in ``[0, π]`` of the rotation with error ``e_o`` and ``|η̃|``: ``2 atan2(‖ε̃‖, |η̃|)``."""
    return 2.0 * math.atan2(0.5 * math.sqrt(e0 * e0 + e1 * e1 + e2 * e2), eta_abs)


@jit
def orientation_error_rate(e: Vec3, eta_abs: float, w_d: Vec3, w: Vec3) -> Vec3:
    """``ė_o = |η̃| (ω_d − ω) + ½ e_o × (ω_d − ω) − e_o × ω_d`` [rad/s] (earth frame), see the module.

    From ``Q̇ = ½ (0, ω) ⊗ Q`` and ``Q̇_d = ½ (0, ω_d) ⊗ Q_d``: ``(Q_d ⊗ Q⁻¹)˙ = ½ (0, ω_d) ⊗ Q̃ −
    ½ Q̃ ⊗ (0, ω)``, whose vector part is ``½ η̃ (ω_d − ω) + ½ (ω_d + ω) × ε̃``.
    """
    d0 = w_d[0] - w[0]
    d1 = w_d[1] - w[1]
    d2 = w_d[2] - w[2]
    return (
        eta_abs * d0 + 0.5 * (e[1] * d2 - e[2] * d1) - (e[1] * w_d[2] - e[2] * w_d[1]),
        eta_abs * d1 + 0.5 * (e[2] * d0 - e[0] * d2) - (e[2] * w_d[0] - e[0] * w_d[2]),
        eta_abs * d2 + 0.5 * (e[0] * d1 - e[1] * d0) - (e[0] * w_d[1] - e[1] * w_d[0]),
    )
