"""A point payload fixed to a frame of a model: the body holding it, with its mass and volume added.

:func:`with_payload` is the machine's side of a payload event (:class:`uvms.scenario.events.Payload`):
a new :class:`~uvms.models.ModelSpec` in which the body that holds the frame carries a point mass
``m_p`` [kg] of displaced volume ``V_p`` [m³] at a point of the frame. The rest of the model is
unchanged, so the spec can be checked on its own (tests/models/test_payload.py holds it against
the closed forms and against Pinocchio with the payload as a body of its own).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import numpy.typing as npt

from uvms.models.spec import Inertia, ModelSpec, lump, rpy_matrix

__all__ = ["payload_point", "with_payload"]

Array = npt.NDArray[np.float64]


def payload_point(
    spec: ModelSpec, frame: str, offset: Sequence[float] = (0.0, 0.0, 0.0)
) -> tuple[str, Array]:
    """``(body, r)``: the body that holds ``frame`` and the point ``offset`` [m, frame axes] in its frame [m].

    ``frame`` is a body's name (its own frame) or a frame of ``spec.frames``; ``r = p_f + R_f offset``.
    A ``ValueError`` names a frame the model lacks.
    """
    bodies = {b.name for b in spec.bodies}
    d = np.asarray(offset, dtype=np.float64)
    if frame in bodies:
        return frame, d.copy()
    for f in spec.frames:
        if f.name == frame:
            return f.body, np.asarray(f.xyz, dtype=np.float64) + rpy_matrix(f.rpy) @ d
    raise ValueError(f"frame = {frame!r}: not a frame of {spec.name!r} ({', '.join(spec.frame_names())})")


def with_payload(
    spec: ModelSpec,
    frame: str,
    mass: float,
    volume: float = 0.0,
    offset: Sequence[float] = (0.0, 0.0, 0.0),
) -> ModelSpec:
    """``spec`` with a point payload of ``mass`` [kg] and displaced ``volume`` [m³] fixed to ``frame``.

    The point is ``offset`` [m] from the frame's origin, in the frame's axes
    (:func:`payload_point` gives it in the holding body's frame, ``r``). The body's
    mass, centre of mass and inertia become the composite's (a point mass has no inertia of its
    own about its centre; the parallel-axis theorem, with ``d = r_g − r_g'`` and ``e = r − r_g'``):

    ``m' = m + m_p``, ``r_g' = (m r_g + m_p r) / m'``,
    ``I' = I + m (|d|² 1 − d dᵀ) + m_p (|e|² 1 − e eᵀ)`` (about ``r_g'``, body axes),

    and its buoyancy the sum of the two: ``V' = V + V_p``, ``r_b' = (V r_b + V_p r) / V'`` (kept
    where ``V' = 0``), so that ``ρ g V'`` at ``r_b'`` is the sum of the two buoyancy forces and
    moments, as ``m' g`` at ``r_g'`` is of the weights. The payload's wet weight is
    ``(m_p − ρ V_p) g`` [N]. Its added mass and drag are left out (a small, compact payload).
    """
    body_name, r = payload_point(spec, frame, offset)
    if not (np.isfinite(mass) and mass > 0.0):
        raise ValueError(f"mass = {mass!r}: must be a finite number > 0 [kg]")
    if not (np.isfinite(volume) and volume >= 0.0):
        raise ValueError(f"volume = {volume!r}: must be a finite number >= 0 [m³]")
    bodies = []
    for b in spec.bodies:
        if b.name != body_name:
            bodies.append(b)
            continue
        c0 = np.asarray(b.com, dtype=np.float64)
        m1, c1, Ic = lump(float(b.mass), c0, b.inertia.matrix(), float(mass), r, np.zeros((3, 3)))
        v0, vp = float(b.volume), float(volume)
        v1 = v0 + vp
        cob = (v0 * np.asarray(b.cob, dtype=np.float64) + vp * r) / v1 if v1 > 0.0 else np.asarray(b.cob)
        bodies.append(
            replace(
                b,
                mass=m1,
                com=(float(c1[0]), float(c1[1]), float(c1[2])),
                inertia=Inertia.from_matrix(Ic),
                volume=v1,
                cob=(float(cob[0]), float(cob[1]), float(cob[2])),
            )
        )
    return replace(spec, bodies=tuple(bodies))
