"""Dynamics of the planar vehicle-manipulator system in water (the paper's eq. 1), compiled.

    M(q) q̈ + n(q, q̇, V_c) = τ + τ_ext,     n = h(q, q̇, V_c) + d(q, q̇, V_c) + G(q)

The system is a set of *inertial elements*, each a diagonal generalised inertia
``diag(a, b, c)`` (surge, sway, yaw) attached to a point of one body in that body's axes:

========================  =========================  ===================================
body                       rigid-body element          added-mass element
========================  =========================  ===================================
vehicle hull               (m, m, I_z) at the origin    (-X_u̇, -Y_v̇, -N_ṙ) at the origin
link k                     (m_k, m_k, I_k) at ``com``   (axial, normal, rotational) at l_k/2
========================  =========================  ===================================

With ``B_e(q)`` the 3 × 5 map from ``q̇`` to the element's body-frame velocity ``ν_e = (u, v, r)``,
the kinetic energy is ``T = ½ Σ_e ν_eᵀ D_e ν_e`` (the fluid's kinetic energy included through the
added masses) and

    M(q) = Σ_e B_eᵀ D_e B_e,     h = Σ_e B_eᵀ [D_e Ḃ_e q̇ + C_e(ν_e) ν_e]

where ``C_e`` is Kirchhoff's (Fossen's ``C_A``) planar Coriolis matrix. This is Newton-Euler for
each element projected on the generalised coordinates (Kane / Jourdain), so the vehicle-arm
coupling that the paper writes as a separate ``F(q, q̇)`` is inside ``M`` and ``h``: here F = 0.

**Current.** A uniform, constant ocean current ``V_c`` (earth frame) is a Galilean change of
frame for the water: the added-mass elements feel the water-relative velocity
``ν_r = ν − (Rᵀ V_c, 0)`` in both their Coriolis and their centripetal terms (Fossen 2011, §10.3),
and the damping and drag act on ``ν_r``. Without a current, ``h = C(q, q̇) q̇`` with ``C`` the
Christoffel matrix of ``M`` (:func:`coriolis_matrix_into`).

**Damping** ``d`` (left-hand side, ``q̇ᵀ d ≥ 0`` in still water): the hull's linear + quadratic
damping on its relative velocity, the cross-flow drag ``-k |v_n| v_n`` per unit length integrated
along each link exactly (the normal velocity is linear along a link; ``drag_points = N >= 1``
switches to the midpoint rule with N points, for comparison), axial drag neglected; and
viscous joint friction. **Restoring** forces ``G`` are zero: the system moves in a horizontal plane
and is neutrally buoyant with the centres of gravity and buoyancy on one vertical.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from uvms._jit import jit, jit_inline
from uvms.model.kinematics import Frames, frames_of
from uvms.model.linalg import Upper, cho_solve5, cholesky5, write_upper
from uvms.model.plant import Plant, Record, Vec5, plant, vec5
from uvms.model.strip import drag_exact

Array = npt.NDArray[np.float64]
Row = tuple[float, float, float, float, float]
Terms = tuple[float, ...]
LinkTuple = tuple[float, float, float, float, float, float, float, float]
"""A link's length, mass, inertia, com, normal and axial added mass, added inertia, drag factor."""
"""Upper triangle of a 5 × 5 mass matrix row by row (15 entries), then a bias vector (5)."""

_A_HULL: Row = (0.0, 0.0, 1.0, 0.0, 0.0)
_A_LINK1: Row = (0.0, 0.0, 1.0, 1.0, 0.0)
_A_LINK2: Row = (0.0, 0.0, 1.0, 1.0, 1.0)


@jit_inline
def _assemble(
    U: Row,
    V: Row,
    A: Row,
    cu: float,
    cv: float,
    cva: float,
    caa: float,
    fu: float,
    fv: float,
    fa: float,
) -> Terms:
    """``cu U Uᵀ + cv V Vᵀ + cva (V Aᵀ + A Vᵀ) + caa A Aᵀ`` (upper triangle) and ``U fu + V fv + A fa``.

    ``U, V, A`` are the surge, sway and yaw-rate rows of a body's map from ``q̇`` to its body-frame
    velocity at a reference point (``A[0] = A[1] = 0``). A diagonal inertia ``diag(a, b, c)`` at a
    distance ``s`` along the body's x axis has the rows ``U, V + s A, A``, which is why the cross
    term appears: several elements of one body add up into one call. Written out as scalars and
    returned as a tuple, so that the sums stay in registers.
    """
    u0, u1, u2, u3, u4 = U
    v0, v1, v2, v3, v4 = V
    a2, a3, a4 = A[2], A[3], A[4]
    return (
        cu * u0 * u0 + cv * v0 * v0,
        cu * u0 * u1 + cv * v0 * v1,
        cu * u0 * u2 + cv * v0 * v2 + cva * (v0 * a2),
        cu * u0 * u3 + cv * v0 * v3 + cva * (v0 * a3),
        cu * u0 * u4 + cv * v0 * v4 + cva * (v0 * a4),
        cu * u1 * u1 + cv * v1 * v1,
        cu * u1 * u2 + cv * v1 * v2 + cva * (v1 * a2),
        cu * u1 * u3 + cv * v1 * v3 + cva * (v1 * a3),
        cu * u1 * u4 + cv * v1 * v4 + cva * (v1 * a4),
        cu * u2 * u2 + cv * v2 * v2 + cva * (v2 * a2 + a2 * v2) + caa * a2 * a2,
        cu * u2 * u3 + cv * v2 * v3 + cva * (v2 * a3 + a2 * v3) + caa * a2 * a3,
        cu * u2 * u4 + cv * v2 * v4 + cva * (v2 * a4 + a2 * v4) + caa * a2 * a4,
        cu * u3 * u3 + cv * v3 * v3 + cva * (v3 * a3 + a3 * v3) + caa * a3 * a3,
        cu * u3 * u4 + cv * v3 * v4 + cva * (v3 * a4 + a3 * v4) + caa * a3 * a4,
        cu * u4 * u4 + cv * v4 * v4 + cva * (v4 * a4 + a4 * v4) + caa * a4 * a4,
        u0 * fu + v0 * fv,
        u1 * fu + v1 * fv,
        u2 * fu + v2 * fv + a2 * fa,
        u3 * fu + v3 * fv + a3 * fa,
        u4 * fu + v4 * fv + a4 * fa,
    )


@jit_inline
def _element(
    U: Row,
    V: Row,
    A: Row,
    a: float,
    b: float,
    c: float,
    r: float,
    ur: float,
    vr: float,
    cu: float,
    cv: float,
) -> Terms:
    """One inertial element ``diag(a, b, c)`` at the reference point of the rows ``U, V, A``.

    ``r`` is the yaw rate, ``(ur, vr)`` the water-relative body velocity, ``(cu, cv)`` the
    centripetal acceleration ``J̇ q̇`` of the point in body axes. The bias force in body axes is
    ``D (Ḃ q̇) + C(ν_r) ν_r`` of Kirchhoff's equations.
    """
    fu = a * cu + (a - b) * r * vr
    fv = b * cv + (a - b) * r * ur
    fr = (b - a) * ur * vr
    return _assemble(U, V, A, a, b, 0.0, c, fu, fv, fr)


@jit_inline
def _add(x: Terms, y: Terms) -> Terms:
    """Elementwise sum of two :func:`_element` tuples."""
    return (
        x[0] + y[0],
        x[1] + y[1],
        x[2] + y[2],
        x[3] + y[3],
        x[4] + y[4],
        x[5] + y[5],
        x[6] + y[6],
        x[7] + y[7],
        x[8] + y[8],
        x[9] + y[9],
        x[10] + y[10],
        x[11] + y[11],
        x[12] + y[12],
        x[13] + y[13],
        x[14] + y[14],
        x[15] + y[15],
        x[16] + y[16],
        x[17] + y[17],
        x[18] + y[18],
        x[19] + y[19],
    )


@jit_inline
def _link(
    link: LinkTuple,
    drag_points: int,
    U: Row,
    V: Row,
    A: Row,
    r: float,
    u0: float,
    v0: float,
    cu0: float,
    cv0: float,
) -> tuple[Terms, float, float]:
    """One link: its two inertial elements in one sum, and its drag ``(∫ f ds, ∫ s f ds)``.

    ``link`` holds the link's parameters (:data:`LinkTuple`). ``U, V`` are the
    body-frame rows of the link's joint point, ``A`` its angle row, ``r`` its angular rate,
    ``(u0, v0)`` the water-relative velocity and ``(cu0, cv0)`` the centripetal acceleration of the
    joint, in link axes. A point at distance ``s`` along the link has the rows ``U`` and
    ``V + s A``, the velocity ``(u0, v0 + s r)`` and the acceleration ``(cu0 − r² s, cv0)``. Scalars
    only (no arrays): nothing to reference-count in the hot loop.
    """
    length, m, inertia, sc, b, a, added_inertia, k = link
    sh = 0.5 * length
    # Rigid element (m, m, I) at sc; added-mass element (a, b, I_a) at sh, on the relative velocity.
    fu_rigid = m * (cu0 - r * r * sc)
    fv_rigid = m * cv0
    vh = v0 + sh * r
    fu_added = a * (cu0 - r * r * sh) + (a - b) * r * vh
    fv_added = b * cv0 + (a - b) * r * u0
    fr_added = (b - a) * u0 * vh
    body = _assemble(
        U,
        V,
        A,
        m + a,
        m + b,
        m * sc + b * sh,
        inertia + m * sc * sc + added_inertia + b * sh * sh,
        fu_rigid + fu_added,
        fv_rigid + fv_added,
        sc * fv_rigid + sh * fv_added + fr_added,
    )
    force = 0.0
    moment = 0.0
    if k > 0.0:
        if drag_points == 0:
            force, moment = drag_exact(length, v0, v0 + length * r)
        else:
            w = length / drag_points
            for j in range(drag_points):
                sj = (j + 0.5) * w
                vn = v0 + sj * r
                f = abs(vn) * vn * w
                force += f
                moment += f * sj
    return body, k * force, k * moment


@jit_inline
def terms_of(p: Plant, f: Frames, dq: Vec5, vcx: float, vcy: float) -> tuple[Upper, Vec5, Vec5]:
    """``(M, h, d)`` at ``(q, q̇)``: the mass matrix (upper triangle), the inertial bias, the damping.

    ``f`` is :func:`~uvms.model.kinematics.frames_of` at ``q``, ``(vcx, vcy)`` the ocean current in
    the earth frame [m/s]. ``M`` [kg, kg m, kg m²], ``h`` and ``d`` [N, N m]. Values in, values out:
    the hot path's form (no arrays, nothing to reference-count).
    """
    c0, s0, c1, s1, c2, s2, rbx, rby, rjx, rjy = f
    xd = dq[0]
    yd = dq[1]
    w0 = dq[2]
    w1 = w0 + dq[3]
    w2 = w1 + dq[4]
    d0 = 0.0
    d1 = 0.0
    d2 = 0.0
    d3 = 0.0
    d4 = 0.0

    # Vehicle: added mass on the water-relative velocity (the rigid body is added below), damping.
    ex = xd - vcx
    ey = yd - vcy
    ur = c0 * ex + s0 * ey
    vr = -s0 * ex + c0 * ey
    U = (c0, s0, 0.0, 0.0, 0.0)
    V = (-s0, c0, 0.0, 0.0, 0.0)
    acc = _element(U, V, _A_HULL, p.added_x, p.added_y, p.added_z, w0, ur, vr, 0.0, 0.0)
    fu = (p.lin_x + p.quad_x * abs(ur)) * ur
    fv = (p.lin_y + p.quad_y * abs(vr)) * vr
    d0 += c0 * fu - s0 * fv
    d1 += s0 * fu + c0 * fv
    d2 += (p.lin_z + p.quad_z * abs(w0)) * w0

    # Link 1, from the arm base b = o + rb: velocity, centripetal acceleration, Jacobian columns.
    pbx = xd - w0 * rby
    pby = yd + w0 * rbx
    abx = -w0 * w0 * rbx
    aby = -w0 * w0 * rby
    ex = pbx - vcx
    ey = pby - vcy
    U = (c1, s1, -c1 * rby + s1 * rbx, 0.0, 0.0)
    V = (-s1, c1, s1 * rby + c1 * rbx, 0.0, 0.0)
    n_drag = int(p.drag_points)
    link1 = (
        p.length1,
        p.mass1,
        p.inertia1,
        p.com1,
        p.added_normal1,
        p.added_axial1,
        p.added_inertia1,
        p.drag1,
    )
    link, force, moment = _link(
        link1,
        n_drag,
        U,
        V,
        _A_LINK1,
        w1,
        c1 * ex + s1 * ey,
        -s1 * ex + c1 * ey,
        c1 * abx + s1 * aby,
        -s1 * abx + c1 * aby,
    )
    acc = _add(acc, link)
    d0 += force * V[0]
    d1 += force * V[1]
    d2 += force * V[2] + moment
    d3 += moment

    # Link 2, from joint 2 j = o + rj.
    l1 = p.length1
    pjx = pbx - w1 * l1 * s1
    pjy = pby + w1 * l1 * c1
    ajx = abx - w1 * w1 * l1 * c1
    ajy = aby - w1 * w1 * l1 * s1
    ex = pjx - vcx
    ey = pjy - vcy
    U = (c2, s2, -c2 * rjy + s2 * rjx, -c2 * l1 * s1 + s2 * l1 * c1, 0.0)
    V = (-s2, c2, s2 * rjy + c2 * rjx, s2 * l1 * s1 + c2 * l1 * c1, 0.0)
    link2 = (
        p.length2,
        p.mass2,
        p.inertia2,
        p.com2,
        p.added_normal2,
        p.added_axial2,
        p.added_inertia2,
        p.drag2,
    )
    link, force2, moment2 = _link(
        link2,
        n_drag,
        U,
        V,
        _A_LINK2,
        w2,
        c2 * ex + s2 * ey,
        -s2 * ex + c2 * ey,
        c2 * ajx + s2 * ajy,
        -s2 * ajx + c2 * ajy,
    )
    acc = _add(acc, link)
    d0 += force2 * V[0]
    d1 += force2 * V[1]
    d2 += force2 * V[2] + moment2
    d3 += force2 * V[3] + moment2
    d4 += moment2

    # Viscous joint friction.
    d3 += p.friction1 * dq[3]
    d4 += p.friction2 * dq[4]

    # The vehicle's rigid body is isotropic and at its origin: m, m, I_z on the diagonal.
    M = (
        acc[0] + p.mass,
        acc[1],
        acc[2],
        acc[3],
        acc[4],
        acc[5] + p.mass,
        acc[6],
        acc[7],
        acc[8],
        acc[9] + p.inertia_z,
        acc[10],
        acc[11],
        acc[12],
        acc[13],
        acc[14],
    )
    return M, (acc[15], acc[16], acc[17], acc[18], acc[19]), (d0, d1, d2, d3, d4)


@jit_inline
def forward_dynamics_inline(
    p: Plant, f: Frames, dq: Vec5, tau: Vec5, vcx: float, vcy: float, tau_ext: Vec5
) -> tuple[bool, Vec5]:
    """``(ok, q̈)`` with ``q̈ = M⁻¹ (τ + τ_ext − n)`` (eq. 1), ``n = h + d`` (G = 0), at frames ``f``.

    ``ok`` is ``False`` if the mass matrix is not positive definite (``q̈`` is then meaningless).
    Inlined into its caller: for the one place of a hot loop that evaluates it (the RK4 stages
    run in a loop for that reason). Everywhere else call :func:`forward_dynamics_of`: Numba's
    inlining works on its own IR and is slow, so every inlined copy adds seconds of compile time.
    """
    M, h, d = terms_of(p, f, dq, vcx, vcy)
    b = _rhs(tau, tau_ext, h, d)
    ok, R = cholesky5(M)
    if not ok:
        return False, b
    return True, cho_solve5(R, b)


@jit
def forward_dynamics_of(
    p: Plant, f: Frames, dq: Vec5, tau: Vec5, vcx: float, vcy: float, tau_ext: Vec5
) -> tuple[bool, Vec5]:
    """:func:`forward_dynamics_inline` as a compiled function of its own (values in and out)."""
    return forward_dynamics_inline(p, f, dq, tau, vcx, vcy, tau_ext)


@jit_inline
def _rhs(tau: Vec5, tau_ext: Vec5, h: Vec5, d: Vec5) -> Vec5:
    """``τ + τ_ext − h − d``, left to right."""
    return (
        tau[0] + tau_ext[0] - h[0] - d[0],
        tau[1] + tau_ext[1] - h[1] - d[1],
        tau[2] + tau_ext[2] - h[2] - d[2],
        tau[3] + tau_ext[3] - h[3] - d[3],
        tau[4] + tau_ext[4] - h[4] - d[4],
    )


@jit_inline
def _write5(x: Vec5, a: Array) -> None:
    for i in range(5):
        a[i] = x[i]


@jit
def terms(P: Record, q: Array, dq: Array, vcx: float, vcy: float, M: Array, h: Array, d: Array) -> None:
    """Fill ``M`` (upper triangle), the inertial bias ``h`` and the damping ``d`` at ``(q, q̇)``.

    The array form of :func:`terms_of`. ``(vcx, vcy)`` is the ocean current in the earth frame
    [m/s]. ``M`` [kg, kg m, kg m²] is 5 × 5, ``h`` and ``d`` [N, N m] have 5 entries; all three are
    overwritten (``M`` below the diagonal is left as it was).
    """
    p = plant(P)
    Mv, hv, dv = terms_of(p, frames_of(p, vec5(q)), vec5(dq), vcx, vcy)
    write_upper(Mv, M)
    _write5(hv, h)
    _write5(dv, d)


@jit
def forward_dynamics_into(
    P: Record,
    q: Array,
    dq: Array,
    tau: Array,
    vcx: float,
    vcy: float,
    tau_ext: Array,
    ddq: Array,
    M: Array,
    h: Array,
    d: Array,
) -> bool:
    """Write ``q̈ = M⁻¹ (τ + τ_ext − n)`` into ``ddq`` (eq. 1), ``n = h + d`` (G = 0).

    The array form of :func:`forward_dynamics_of`. ``M`` (5 × 5), ``h`` and ``d`` (5) are work
    arrays: on return ``M`` holds the mass matrix (upper triangle), ``h`` the inertial bias and
    ``d`` the damping. Returns ``False`` if the mass matrix is not positive definite (``ddq`` is
    then meaningless).
    """
    p = plant(P)
    Mv, hv, dv = terms_of(p, frames_of(p, vec5(q)), vec5(dq), vcx, vcy)
    write_upper(Mv, M)
    _write5(hv, h)
    _write5(dv, d)
    ok, R = cholesky5(Mv)
    b = _rhs(vec5(tau), vec5(tau_ext), hv, dv)
    _write5(cho_solve5(R, b) if ok else b, ddq)
    return ok


@jit
def coriolis_matrix_into(P: Record, q: Array, dq: Array, C: Array, M: Array, W: Array) -> None:
    """Write the Christoffel Coriolis matrix ``C(q, q̇)`` of ``M`` (still water) into ``C``.

    ``C_ij = Σ_k c_ijk q̇_k`` with ``c_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i)``. Since the
    still-water bias ``h(q̇) = Σ_jk c_ijk q̇_j q̇_k`` is a quadratic form with ``c_ijk`` symmetric in
    ``j, k``, its polarisation gives ``C`` exactly:
    ``C e_j = [h(q̇ + e_j) − h(q̇ − e_j)] / 4``. ``W`` is a work array of at least 4 × 5.
    """
    hp = W[0]
    hm = W[1]
    d = W[2]
    v = W[3]
    for j in range(5):
        for i in range(5):
            v[i] = dq[i]
        v[j] = dq[j] + 1.0
        terms(P, q, v, 0.0, 0.0, M, hp, d)
        v[j] = dq[j] - 1.0
        terms(P, q, v, 0.0, 0.0, M, hm, d)
        for i in range(5):
            C[i, j] = 0.25 * (hp[i] - hm[i])


@jit
def kinetic_energy(P: Record, q: Array, dq: Array, M: Array, h: Array, d: Array) -> float:
    """``T = ½ q̇ᵀ M(q) q̇`` [J], the fluid's share (added mass) included. ``M``, ``h``, ``d`` are work."""
    terms(P, q, dq, 0.0, 0.0, M, h, d)
    t = 0.0
    for i in range(5):
        t += 0.5 * M[i, i] * dq[i] * dq[i]
        for j in range(i + 1, 5):
            t += M[i, j] * dq[i] * dq[j]
    return t
