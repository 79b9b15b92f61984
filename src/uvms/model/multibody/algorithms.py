"""Featherstone's recursive algorithms on a serial chain in water, compiled.

    M(q) v̇ + n(q, v, V_c) = τ + τ_ext,     n = C(v) v + D(v_r) v_r + drag + g(q) + friction

Each body's inertia is the general symmetric 6 × 6 sum ``I = M_RB + M_A`` of its rigid-body inertia
and its added mass, at the body origin in body axes. With ``v_i`` the body's spatial velocity and
``a_i`` its spatial acceleration (both in body coordinates, [linear; angular]), ``V_c`` the
uniform constant current (earth frame), ``c_i = [R_iᵀ V_c; 0]`` the water's velocity and
``v_r = v_i − c_i`` the velocity relative to the water, the force that body i needs is

    f_i = M_RB a_i + v_i ×* M_RB v_i                        (Newton-Euler)
        + M_A (a_i + v_i × c_i) + v_r ×* M_A v_r            (Kirchhoff, on the relative motion)
        + D_l v_r + D_q(|v_r|) v_r + drag(v_r) + g_i        (damping, strip theory, restoring)

``a_i + v_i × c_i`` is the rate of change of ``v_r`` in body axes, since the water's own spatial
acceleration is zero: the added-mass terms are exactly those of a body moving with ``v_r``
through still water (Fossen 2011, §10.3), so every force depends on the current only through
``v_r``. Damping acts at the body's hydrodynamic frame; the cylinder drag is
``−½ ρ C_d D |v_n| v_n`` per unit length normal to its axis, integrated by Gauss-Legendre, or in
closed form for a planar model (the normal velocity then keeps one direction and is linear along
the axis). ``g_i`` is the weight ``m g`` at the centre of mass and the buoyancy ``ρ g V`` up at the
centre of buoyancy (NED: gravity along +z).

Algorithms (Featherstone 2008, Rigid Body Dynamics Algorithms): the recursive Newton-Euler
algorithm (RNEA, ch. 5) for ``M v̇ + n``; the composite-rigid-body algorithm (CRBA, ch. 6) for
``M``; forward dynamics as CRBA + Cholesky, or by the articulated-body algorithm (ABA, ch. 7).
The kinematics of a state is computed once, into the
work array, and read by the others.

Base joints: ``free`` (v = ν, the body-frame velocity; S = I₆), ``planar`` (v = [ẋ, ẏ, ψ̇], earth
frame; S(ψ) maps it to the body's [u, v, 0, 0, 0, r]) or ``fixed``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms._jit import jit, jit_borrowed, jit_inline
from uvms.model.spatial import (
    axis_rotation,
    crf,
    cross,
    dot,
    mat_mul,
    mat_t_vec,
    mat_vec,
    quat_rotation,
    xform_force,
    xform_motion,
)
from uvms.model.strip import drag_exact

Array = npt.NDArray[np.float64]
Table = Any
"""A structured array (or one record) of :mod:`uvms.model.multibody.tables`, read by field name."""
V3 = tuple[float, float, float]
M3 = tuple[float, float, float, float, float, float, float, float, float]

FREE, PLANAR, FIXED = 0, 1, 2
REVOLUTE, PRISMATIC = 1, 2
MOTION_ONLY = 8
""":func:`outward`'s flag for the bodies' motion alone (velocities and accelerations, no forces)."""


@jit_inline
def _m3(A: Array) -> tuple[float, float, float, float, float, float, float, float, float]:
    return (A[0, 0], A[0, 1], A[0, 2], A[1, 0], A[1, 1], A[1, 2], A[2, 0], A[2, 1], A[2, 2])


@jit_inline
def _v3(a: Array, o: int) -> V3:
    return (a[o], a[o + 1], a[o + 2])


@jit_inline
def _set3(a: Array, o: int, x: V3) -> None:
    a[o] = x[0]
    a[o + 1] = x[1]
    a[o + 2] = x[2]


@jit_inline
def _setm3(A: Array, R: tuple[float, float, float, float, float, float, float, float, float]) -> None:
    A[0, 0] = R[0]
    A[0, 1] = R[1]
    A[0, 2] = R[2]
    A[1, 0] = R[3]
    A[1, 1] = R[4]
    A[1, 2] = R[5]
    A[2, 0] = R[6]
    A[2, 1] = R[7]
    A[2, 2] = R[8]


@jit
def kinematics(info: Table, bodies: Table, work: Table, q: Array) -> None:
    """Fill the poses (``R``, ``p``, ``Rp``, ``pp``) of every body at ``q``."""
    i0 = info[0]
    base = i0["base"]
    w0 = work[0]
    if base == FREE:
        R = quat_rotation(q[3], q[4], q[5], q[6])
        p = (q[0], q[1], q[2])
    elif base == PLANAR:
        c = math.cos(q[2])
        s = math.sin(q[2])
        R = (c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
        p = (q[0], q[1], 0.0)
    else:
        R = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
        p = (0.0, 0.0, 0.0)
    _setm3(w0["R"], R)
    _set3(w0["p"], 0, p)
    for i in range(1, i0["nb"]):
        b = bodies[i]
        w = work[i]
        Ro = _m3(b["Ro"])
        po = _v3(b["po"], 0)
        axis = _v3(b["axis"], 0)
        x = q[b["qi"]]
        if b["joint"] == REVOLUTE:
            Rp = mat_mul(Ro, axis_rotation(axis, x))
            pp = po
        else:
            Rp = Ro
            d = mat_vec(Ro, axis)
            pp = (po[0] + d[0] * x, po[1] + d[1] * x, po[2] + d[2] * x)
        _setm3(w["Rp"], Rp)
        _set3(w["pp"], 0, pp)
        wl = work[b["parent"]]
        Rl = _m3(wl["R"])
        dp = mat_vec(Rl, pp)
        _setm3(w["R"], mat_mul(Rl, Rp))
        _set3(w["p"], 0, (wl["p"][0] + dp[0], wl["p"][1] + dp[1], wl["p"][2] + dp[2]))


@jit_inline
def _transmit(R: M3, p: V3, f: V3, n: V3, out: Array) -> None:
    """``out += Xᵀ [f; n]``: a child's force, added to its parent's (parent coordinates)."""
    gv, gw = xform_force(R, p, f, n)
    out[0] += gv[0]
    out[1] += gv[1]
    out[2] += gv[2]
    out[3] += gw[0]
    out[4] += gw[1]
    out[5] += gw[2]


@jit_inline
def _base_motion(base: int, R00: float, R10: float, x: Array) -> tuple[V3, V3]:
    """The base body's motion ``S x`` from its velocity coordinates ``x`` (body coordinates)."""
    if base == FREE:
        return (x[0], x[1], x[2]), (x[3], x[4], x[5])
    if base == PLANAR:
        c = R00
        s = R10
        return (c * x[0] + s * x[1], -s * x[0] + c * x[1], 0.0), (0.0, 0.0, x[2])
    return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)


@jit_inline
def _base_project(base: int, R00: float, R10: float, f: V3, n: V3, out: Array, o: int) -> None:
    """``out[o:o + nv_base] = Sᵀ [f; n]``: a body force on the base's velocity coordinates."""
    if base == FREE:
        out[o] = f[0]
        out[o + 1] = f[1]
        out[o + 2] = f[2]
        out[o + 3] = n[0]
        out[o + 4] = n[1]
        out[o + 5] = n[2]
    elif base == PLANAR:
        c = R00
        s = R10
        out[o] = c * f[0] - s * f[1]
        out[o + 1] = s * f[0] + c * f[1]
        out[o + 2] = n[2]


@jit_inline
def _i6(A: Array, v: V3, w: V3) -> tuple[V3, V3]:
    """``A [v; ω]`` for a 6 × 6 array ``A``."""
    r0 = A[0, 0] * v[0] + A[0, 1] * v[1] + A[0, 2] * v[2] + A[0, 3] * w[0] + A[0, 4] * w[1] + A[0, 5] * w[2]
    r1 = A[1, 0] * v[0] + A[1, 1] * v[1] + A[1, 2] * v[2] + A[1, 3] * w[0] + A[1, 4] * w[1] + A[1, 5] * w[2]
    r2 = A[2, 0] * v[0] + A[2, 1] * v[1] + A[2, 2] * v[2] + A[2, 3] * w[0] + A[2, 4] * w[1] + A[2, 5] * w[2]
    r3 = A[3, 0] * v[0] + A[3, 1] * v[1] + A[3, 2] * v[2] + A[3, 3] * w[0] + A[3, 4] * w[1] + A[3, 5] * w[2]
    r4 = A[4, 0] * v[0] + A[4, 1] * v[1] + A[4, 2] * v[2] + A[4, 3] * w[0] + A[4, 4] * w[1] + A[4, 5] * w[2]
    r5 = A[5, 0] * v[0] + A[5, 1] * v[1] + A[5, 2] * v[2] + A[5, 3] * w[0] + A[5, 4] * w[1] + A[5, 5] * w[2]
    return (r0, r1, r2), (r3, r4, r5)


@jit_inline
def _i6_half(A: Array, c: int, x: V3) -> tuple[V3, V3]:
    """``A [x; 0]`` (``c = 0``) or ``A [0; x]`` (``c = 3``) for a 6 × 6 array ``A``, no zero products.

    ``A [v; 0]`` is the added mass on ``v × c``; ``A S`` of a prismatic (``c = 0``) or revolute
    (``c = 3``) joint is the column of the CRBA and the ABA's ``U``.
    """
    return (
        (A[0, c] * x[0] + A[0, c + 1] * x[1] + A[0, c + 2] * x[2],
         A[1, c] * x[0] + A[1, c + 1] * x[1] + A[1, c + 2] * x[2],
         A[2, c] * x[0] + A[2, c + 1] * x[1] + A[2, c + 2] * x[2]),
        (A[3, c] * x[0] + A[3, c + 1] * x[1] + A[3, c + 2] * x[2],
         A[4, c] * x[0] + A[4, c + 1] * x[1] + A[4, c + 2] * x[2],
         A[5, c] * x[0] + A[5, c + 1] * x[1] + A[5, c + 2] * x[2]),
    )  # fmt: skip


@jit_inline
def _water(i0: Table, b: Table, vr: V3, wr: V3) -> tuple[V3, V3]:
    """Damping and cylinder drag on the relative motion ``[v_r; ω_r]``, as a force on the body."""
    f = (0.0, 0.0, 0.0)
    n = (0.0, 0.0, 0.0)
    if b["damped"] == 1:
        Rh = _m3(b["Rh"])
        ph = _v3(b["ph"], 0)
        hv, hw = xform_motion(Rh, ph, vr, wr)
        dl = b["Dl"]
        if b["diagonal"] == 1:
            lv = (dl[0, 0] * hv[0], dl[1, 1] * hv[1], dl[2, 2] * hv[2])
            lw = (dl[3, 3] * hw[0], dl[4, 4] * hw[1], dl[5, 5] * hw[2])
        else:
            lv, lw = _i6(dl, hv, hw)
        Dq = b["Dq"]
        fh = (
            lv[0] + Dq[0] * abs(hv[0]) * hv[0],
            lv[1] + Dq[1] * abs(hv[1]) * hv[1],
            lv[2] + Dq[2] * abs(hv[2]) * hv[2],
        )
        nh = (
            lw[0] + Dq[3] * abs(hw[0]) * hw[0],
            lw[1] + Dq[4] * abs(hw[1]) * hw[1],
            lw[2] + Dq[5] * abs(hw[2]) * hw[2],
        )
        f, n = xform_force(Rh, ph, fh, nh)
    if b["cyl"] == 1:
        cs = _v3(b["cs"], 0)
        e = _v3(b["ce"], 0)
        length = b["cl"]
        k = b["ck"]
        npts = i0["drag_points"]
        if npts == 0:
            # planar: the normal direction is ẑ × e for every point; v_n is linear along the axis
            nd = (-e[1], e[0], 0.0)
            ws = cross(wr, cs)
            va = dot((vr[0] + ws[0], vr[1] + ws[1], vr[2] + ws[2]), nd)
            we = cross(wr, e)
            vb = va + length * dot(we, nd)
            F, Ms = drag_exact(length, va, vb)
            fd = (k * F * nd[0], k * F * nd[1], k * F * nd[2])
            en = cross(e, nd)
            tc = cross(cs, fd)
            f = (f[0] + fd[0], f[1] + fd[1], f[2] + fd[2])
            n = (n[0] + tc[0] + k * Ms * en[0], n[1] + tc[1] + k * Ms * en[1], n[2] + tc[2] + k * Ms * en[2])
        else:
            for j in range(npts):
                s = length * i0["gl_s"][j]
                wgt = k * length * i0["gl_w"][j]
                r = (cs[0] + s * e[0], cs[1] + s * e[1], cs[2] + s * e[2])
                wx = cross(wr, r)
                u = (vr[0] + wx[0], vr[1] + wx[1], vr[2] + wx[2])
                ua = dot(u, e)
                un = (u[0] - ua * e[0], u[1] - ua * e[1], u[2] - ua * e[2])
                c = wgt * math.sqrt(dot(un, un))
                fd = (c * un[0], c * un[1], c * un[2])
                tc = cross(r, fd)
                f = (f[0] + fd[0], f[1] + fd[1], f[2] + fd[2])
                n = (n[0] + tc[0], n[1] + tc[1], n[2] + tc[2])
    return f, n


@jit
def outward(
    info: Table,
    bodies: Table,
    work: Table,
    v: Array,
    vdot: Array,
    current: Array,
    terms: int,
) -> None:
    """The outward pass of :func:`rnea`: each body's v, c, a, its own bias force pb, f = I a + pb.

    ``c`` is the joint's velocity-product acceleration ``v × S q̇`` (``Ṡ q̇`` at a planar base) and
    ``a`` the acceleration with ``v̇``.

    ``terms`` selects what ``n`` holds, as bit flags: 1 velocity terms (Coriolis, centripetal,
    Kirchhoff's), 2 damping, drag and joint friction, 4 restoring forces g(q); :data:`MOTION_ONLY`
    (8) leaves the forces out (``pb``, ``f`` not written), for a caller that reads only the motion
    (:func:`frame_bias_acceleration`): ``v``, ``c``, ``a`` are the same numbers. ``current`` is
    ``V_c`` in the earth frame [m/s] (3).
    """
    i0 = info[0]
    nb = i0["nb"]
    base = i0["base"]
    forces = (terms & MOTION_ONLY) == 0
    vel = (terms & 1) != 0
    wet = (terms & 2) != 0
    restoring = (terms & 4) != 0
    vcx = current[0]
    vcy = current[1]
    vcz = current[2]
    w0 = work[0]
    R00 = w0["R"][0, 0]
    R10 = w0["R"][1, 0]
    for i in range(nb):
        b = bodies[i]
        w = work[i]
        if i == 0:
            lv, lw = _base_motion(base, R00, R10, v)
            av, aw = _base_motion(base, R00, R10, vdot)
            cv = (0.0, 0.0, 0.0)
            cw = (0.0, 0.0, 0.0)
            if base == PLANAR and vel:  # Ṡ q̇ = [r v, -r u, 0, 0, 0, 0]
                cv = (lw[2] * lv[1], -lw[2] * lv[0], 0.0)
                av = (av[0] + cv[0], av[1] + cv[1], av[2])
        else:
            wl = work[b["parent"]]
            Rp = _m3(w["Rp"])
            pp = _v3(w["pp"], 0)
            lv, lw = xform_motion(Rp, pp, _v3(wl["v"], 0), _v3(wl["v"], 3))
            av, aw = xform_motion(Rp, pp, _v3(wl["a"], 0), _v3(wl["a"], 3))
            axis = _v3(b["axis"], 0)
            qd = v[b["vi"]]
            qdd = vdot[b["vi"]]
            if b["joint"] == REVOLUTE:
                sv = (0.0, 0.0, 0.0)
                sw = (axis[0] * qd, axis[1] * qd, axis[2] * qd)
                aw = (aw[0] + axis[0] * qdd, aw[1] + axis[1] * qdd, aw[2] + axis[2] * qdd)
            else:
                sv = (axis[0] * qd, axis[1] * qd, axis[2] * qd)
                sw = (0.0, 0.0, 0.0)
                av = (av[0] + axis[0] * qdd, av[1] + axis[1] * qdd, av[2] + axis[2] * qdd)
            lv = (lv[0] + sv[0], lv[1] + sv[1], lv[2] + sv[2])
            lw = (lw[0] + sw[0], lw[1] + sw[1], lw[2] + sw[2])
            cv = (0.0, 0.0, 0.0)
            cw = (0.0, 0.0, 0.0)
            if vel:
                if b["joint"] == REVOLUTE:  # v × [0; s_ω] = [v × s_ω; ω × s_ω]
                    cv = cross(lv, sw)
                    cw = cross(lw, sw)
                else:  # v × [s_v; 0] = [ω × s_v; 0]
                    cv = cross(lw, sv)
                av = (av[0] + cv[0], av[1] + cv[1], av[2] + cv[2])
                aw = (aw[0] + cw[0], aw[1] + cw[1], aw[2] + cw[2])
        _set3(w["v"], 0, lv)
        _set3(w["v"], 3, lw)
        _set3(w["a"], 0, av)
        _set3(w["a"], 3, aw)
        _set3(w["c"], 0, cv)
        _set3(w["c"], 3, cw)
        if not forces:
            continue
        # Forces on body i, body coordinates.
        R = _m3(w["R"])
        fv = (0.0, 0.0, 0.0)
        fw = (0.0, 0.0, 0.0)
        if vel or wet:
            c = mat_t_vec(R, (vcx, vcy, vcz))
            rv = (lv[0] - c[0], lv[1] - c[1], lv[2] - c[2])
            if vel:
                hv, hw = _i6(b["RB"], lv, lw)
                xv, xw = crf(lv, lw, hv, hw)
                fv = (fv[0] + xv[0], fv[1] + xv[1], fv[2] + xv[2])
                fw = (fw[0] + xw[0], fw[1] + xw[1], fw[2] + xw[2])
                if b["added"] == 1:
                    # M_A (v × c) + v_r ×* M_A v_r; v × c = [ω × c; 0]
                    wc = cross(lw, c)
                    gv, gw = _i6_half(b["MA"], 0, wc)
                    hv, hw = _i6(b["MA"], rv, lw)
                    xv, xw = crf(rv, lw, hv, hw)
                    fv = (fv[0] + xv[0] + gv[0], fv[1] + xv[1] + gv[1], fv[2] + xv[2] + gv[2])
                    fw = (fw[0] + xw[0] + gw[0], fw[1] + xw[1] + gw[1], fw[2] + xw[2] + gw[2])
            if wet:
                dv, dw = _water(i0, b, rv, lw)
                fv = (fv[0] + dv[0], fv[1] + dv[1], fv[2] + dv[2])
                fw = (fw[0] + dw[0], fw[1] + dw[1], fw[2] + dw[2])
        if restoring:
            down = (R[6], R[7], R[8])  # earth +z in body axes
            W = b["weight"]
            B = b["buoyancy"]
            gW = cross(_v3(b["com"], 0), down)
            gB = cross(_v3(b["cob"], 0), down)
            fv = (fv[0] - (W - B) * down[0], fv[1] - (W - B) * down[1], fv[2] - (W - B) * down[2])
            fw = (fw[0] - W * gW[0] + B * gB[0], fw[1] - W * gW[1] + B * gB[1], fw[2] - W * gW[2] + B * gB[2])
        _set3(w["pb"], 0, fv)
        _set3(w["pb"], 3, fw)
        iv, iw = _i6(b["I"], av, aw)
        _set3(w["f"], 0, (fv[0] + iv[0], fv[1] + iv[1], fv[2] + iv[2]))
        _set3(w["f"], 3, (fw[0] + iw[0], fw[1] + iw[1], fw[2] + iw[2]))


@jit
def rnea(
    info: Table,
    bodies: Table,
    work: Table,
    v: Array,
    vdot: Array,
    current: Array,
    terms: int,
    out: Array,
) -> None:
    """``out = M v̇ + n`` with the poses of the last :func:`kinematics`; fills ``work``'s v, a, f.

    ``terms`` selects what ``n`` holds, as bit flags: 1 velocity terms (Coriolis, centripetal,
    Kirchhoff's), 2 damping, drag and joint friction, 4 restoring forces g(q). ``current`` is
    ``V_c`` in the earth frame [m/s] (3).
    """
    outward(info, bodies, work, v, vdot, current, terms)
    nb = info[0]["nb"]
    base = info[0]["base"]
    wet = (terms & 2) != 0
    R00 = work[0]["R"][0, 0]
    R10 = work[0]["R"][1, 0]
    for i in range(nb - 1, -1, -1):
        b = bodies[i]
        w = work[i]
        fv = _v3(w["f"], 0)
        fw = _v3(w["f"], 3)
        if i == 0:
            _base_project(base, R00, R10, fv, fw, out, 0)
        else:
            axis = _v3(b["axis"], 0)
            k = b["vi"]
            t = dot(axis, fw) if b["joint"] == REVOLUTE else dot(axis, fv)
            if wet:
                t += b["friction"] * v[k]
            out[k] = t
            _transmit(_m3(w["Rp"]), _v3(w["pp"], 0), fv, fw, work[b["parent"]]["f"])


@jit_inline
def _rotate(R: M3, A: M3) -> M3:
    """``R A Rᵀ``."""
    T = mat_mul(R, A)
    return (
        T[0] * R[0] + T[1] * R[1] + T[2] * R[2],
        T[0] * R[3] + T[1] * R[4] + T[2] * R[5],
        T[0] * R[6] + T[1] * R[7] + T[2] * R[8],
        T[3] * R[0] + T[4] * R[1] + T[5] * R[2],
        T[3] * R[3] + T[4] * R[4] + T[5] * R[5],
        T[3] * R[6] + T[4] * R[7] + T[5] * R[8],
        T[6] * R[0] + T[7] * R[1] + T[8] * R[2],
        T[6] * R[3] + T[7] * R[4] + T[8] * R[5],
        T[6] * R[6] + T[7] * R[7] + T[8] * R[8],
    )


@jit_inline
def _block(X: Array, r: int, c: int) -> M3:
    """The 3 × 3 block of ``X`` at row ``r``, column ``c``."""
    return (
        X[r, c], X[r, c + 1], X[r, c + 2],
        X[r + 1, c], X[r + 1, c + 1], X[r + 1, c + 2],
        X[r + 2, c], X[r + 2, c + 1], X[r + 2, c + 2],
    )  # fmt: skip


@jit_inline
def _congruence_add(R: M3, p: V3, Ic: Array, Ip: Array) -> None:
    """``Ip += Xᵀ Ic X`` for the joint transform ``X`` of ``(R, p)`` (6 × 6, symmetric).

    ``Xᵀ = [[1, 0], [S, 1]] diag(R, R)`` with ``S = [p]×``: rotate the blocks of
    ``Ic = [[A, B], [Bᵀ, C]]``, then shift: ``B'' = B' − A' S``, ``C'' = C' + S B'' − B'ᵀ S``.
    """
    A = _rotate(R, _block(Ic, 0, 0))
    B = _rotate(R, _block(Ic, 0, 3))
    C = _rotate(R, _block(Ic, 3, 3))
    # rows of B'' = B' − A' S: B''[r, :] = B'[r, :] + p × A'[r, :]
    b0 = cross(p, (A[0], A[1], A[2]))
    b1 = cross(p, (A[3], A[4], A[5]))
    b2 = cross(p, (A[6], A[7], A[8]))
    E = (
        B[0] + b0[0], B[1] + b0[1], B[2] + b0[2],
        B[3] + b1[0], B[4] + b1[1], B[5] + b1[2],
        B[6] + b2[0], B[7] + b2[1], B[8] + b2[2],
    )  # fmt: skip
    # C''[r, c] = C'[r, c] + (p × B''[:, c])[r] + (p × B'[:, r])[c]
    e0 = cross(p, (E[0], E[3], E[6]))
    e1 = cross(p, (E[1], E[4], E[7]))
    e2 = cross(p, (E[2], E[5], E[8]))
    f0 = cross(p, (B[0], B[3], B[6]))
    f1 = cross(p, (B[1], B[4], B[7]))
    f2 = cross(p, (B[2], B[5], B[8]))
    for r in range(3):
        for c in range(3):
            Ip[r, c] += A[3 * r + c]
            Ip[r, 3 + c] += E[3 * r + c]
            Ip[3 + c, r] += E[3 * r + c]
    Ip[3, 3] += C[0] + e0[0] + f0[0]
    Ip[3, 4] += C[1] + e1[0] + f0[1]
    Ip[3, 5] += C[2] + e2[0] + f0[2]
    Ip[4, 3] += C[3] + e0[1] + f1[0]
    Ip[4, 4] += C[4] + e1[1] + f1[1]
    Ip[4, 5] += C[5] + e2[1] + f1[2]
    Ip[5, 3] += C[6] + e0[2] + f2[0]
    Ip[5, 4] += C[7] + e1[2] + f2[1]
    Ip[5, 5] += C[8] + e2[2] + f2[2]


@jit_inline
def _dof_motion(base: int, R00: float, R10: float, bodies: Table, k: int, nvb: int) -> tuple[V3, V3]:
    """The motion subspace column ``S_k`` of velocity coordinate ``k`` (its body's coordinates)."""
    if k < nvb:
        if base == FREE:
            return (
                (1.0 if k == 0 else 0.0, 1.0 if k == 1 else 0.0, 1.0 if k == 2 else 0.0),
                (1.0 if k == 3 else 0.0, 1.0 if k == 4 else 0.0, 1.0 if k == 5 else 0.0),
            )
        if k == 0:
            return (R00, -R10, 0.0), (0.0, 0.0, 0.0)
        if k == 1:
            return (R10, R00, 0.0), (0.0, 0.0, 0.0)
        return (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    b = bodies[k - nvb + 1]
    a = _v3(b["axis"], 0)
    if b["joint"] == REVOLUTE:
        return (0.0, 0.0, 0.0), a
    return a, (0.0, 0.0, 0.0)


@jit
def crba(info: Table, bodies: Table, work: Table, M: Array) -> None:
    """The mass matrix ``M(q)`` (rigid and added mass) into ``M`` (full, symmetric).

    Uses the poses of the last :func:`kinematics`; overwrites ``work``'s composite inertias.
    """
    i0 = info[0]
    nb = i0["nb"]
    base = i0["base"]
    nvb = i0["nv_base"]
    nv = i0["nv"]
    R00 = work[0]["R"][0, 0]
    R10 = work[0]["R"][1, 0]
    for i in range(nb):
        Ic = work[i]["Ic"]
        Ib = bodies[i]["I"]
        for r in range(6):
            for c in range(6):
                Ic[r, c] = Ib[r, c]
    for i in range(nb - 1, 0, -1):
        w = work[i]
        _congruence_add(_m3(w["Rp"]), _v3(w["pp"], 0), w["Ic"], work[bodies[i]["parent"]]["Ic"])
    free = base == FREE
    if free:  # S = I₆: the base block is the whole chain's composite inertia
        Ic0 = work[0]["Ic"]
        for r in range(6):
            for c in range(6):
                M[r, c] = Ic0[r, c]
    for k in range(6 if free else 0, nv):
        i = 0 if k < nvb else k - nvb + 1
        if k < nvb:
            sv, sw = _dof_motion(base, R00, R10, bodies, k, nvb)
            fv, fw = _i6(work[i]["Ic"], sv, sw)
        elif bodies[i]["joint"] == REVOLUTE:
            fv, fw = _i6_half(work[i]["Ic"], 3, _v3(bodies[i]["axis"], 0))
        else:
            fv, fw = _i6_half(work[i]["Ic"], 0, _v3(bodies[i]["axis"], 0))
        j = i
        while True:
            if j == 0 and free:
                M[0, k] = M[k, 0] = fv[0]
                M[1, k] = M[k, 1] = fv[1]
                M[2, k] = M[k, 2] = fv[2]
                M[3, k] = M[k, 3] = fw[0]
                M[4, k] = M[k, 4] = fw[1]
                M[5, k] = M[k, 5] = fw[2]
                break
            # the coordinates of body j, up to k
            first = 0 if j == 0 else nvb + j - 1
            last = nvb if j == 0 else nvb + j
            for m in range(first, min(last, k + 1)):
                tv, tw = _dof_motion(base, R00, R10, bodies, m, nvb)
                val = dot(tv, fv) + dot(tw, fw)
                M[m, k] = val
                M[k, m] = val
            if j == 0:
                break
            w = work[j]
            fv, fw = xform_force(_m3(w["Rp"]), _v3(w["pp"], 0), fv, fw)
            j = bodies[j]["parent"]


@jit_inline
def cholesky(A: Array, n: int) -> bool:
    """Factor the symmetric positive definite ``A[:n, :n]`` as ``L Lᵀ`` in its lower triangle."""
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= A[j, k] * A[j, k]
        if not s > 0.0:
            return False
        d = math.sqrt(s)
        A[j, j] = d
        inv = 1.0 / d
        for i in range(j + 1, n):
            t = A[i, j]
            for k in range(j):
                t -= A[i, k] * A[j, k]
            A[i, j] = t * inv
    return True


@jit_inline
def cho_solve(L: Array, n: int, x: Array) -> None:
    """Solve ``L Lᵀ y = x`` in place of ``x``."""
    for i in range(n):
        t = x[i]
        for k in range(i):
            t -= L[i, k] * x[k]
        x[i] = t / L[i, i]
    for i in range(n - 1, -1, -1):
        t = x[i]
        for k in range(i + 1, n):
            t -= L[k, i] * x[k]
        x[i] = t / L[i, i]


ALL_TERMS = 7
"""``rnea``'s flags for the whole of ``n``: velocity terms, damping and friction, restoring forces."""


@jit
def forward_dynamics(
    info: Table,
    bodies: Table,
    work: Table,
    q: Array,
    v: Array,
    tau: Array,
    tau_ext: Array,
    current: Array,
    vdot: Array,
    M: Array,
) -> bool:
    """``v̇ = M⁻¹ (τ + τ_ext − n)`` into ``vdot``, by CRBA + Cholesky; ``False`` if M is not PD.

    ``M`` (nv × nv) is work: on return it holds the Cholesky factor (lower triangle).
    """
    nv = info[0]["nv"]
    kinematics(info, bodies, work, q)
    for i in range(nv):
        vdot[i] = 0.0
    rnea(info, bodies, work, v, vdot, current, ALL_TERMS, vdot)
    for i in range(nv):
        vdot[i] = tau[i] + tau_ext[i] - vdot[i]
    crba(info, bodies, work, M)
    if not cholesky(M, nv):
        return False
    cho_solve(M, nv, vdot)
    return True


@jit_inline
def _frame_point(bodies: Table, frames: Table, work: Table, f: int) -> tuple[int, V3, V3]:
    """The frame's body, its origin in the body frame and in the earth frame."""
    fr = frames[f]
    i = fr["body"]
    w = work[i]
    r = _v3(fr["p"], 0)
    d = mat_vec(_m3(w["R"]), r)
    return i, r, (w["p"][0] + d[0], w["p"][1] + d[1], w["p"][2] + d[2])


@jit_borrowed
def frame_pose(bodies: Table, frames: Table, work: Table, f: int, R: Array, p: Array) -> None:
    """Axes ``R`` and origin ``p`` of frame ``f`` in the earth frame (after :func:`kinematics`)."""
    i, _, pe = _frame_point(bodies, frames, work, f)
    _setm3(R, mat_mul(_m3(work[i]["R"]), _m3(frames[f]["R"])))
    _set3(p, 0, pe)


@jit
def frame_jacobian(info: Table, bodies: Table, frames: Table, work: Table, f: int, J: Array) -> None:
    """``J`` (6 × nv): ``[ṗ; ω]`` of frame ``f`` in the earth frame is ``J v`` (after :func:`kinematics`)."""
    i0 = info[0]
    base = i0["base"]
    nvb = i0["nv_base"]
    nv = i0["nv"]
    R00 = work[0]["R"][0, 0]
    R10 = work[0]["R"][1, 0]
    i, _, pe = _frame_point(bodies, frames, work, f)
    last = nvb if i == 0 else nvb + i
    for k in range(nv):
        if k >= last:
            for r in range(6):
                J[r, k] = 0.0
            continue
        j = 0 if k < nvb else k - nvb + 1
        w = work[j]
        Rj = _m3(w["R"])
        sv, sw = _dof_motion(base, R00, R10, bodies, k, nvb)
        d = mat_t_vec(Rj, (pe[0] - w["p"][0], pe[1] - w["p"][1], pe[2] - w["p"][2]))
        c = cross(sw, d)
        lin = mat_vec(Rj, (sv[0] + c[0], sv[1] + c[1], sv[2] + c[2]))
        ang = mat_vec(Rj, sw)
        _set3(J[:, k], 0, lin)
        _set3(J[:, k], 3, ang)


@jit
def frame_bias_acceleration(bodies: Table, frames: Table, work: Table, f: int, out: Array) -> None:
    """``J̇ v`` (6): ``[p̈; ω̇]`` of frame ``f`` at ``v̇ = 0``, earth frame.

    Reads the velocities and accelerations of the last :func:`rnea` run with ``v̇ = 0`` and the
    velocity terms on.
    """
    i, r, _ = _frame_point(bodies, frames, work, f)
    w = work[i]
    R = _m3(w["R"])
    lv = _v3(w["v"], 0)
    lw = _v3(w["v"], 3)
    av = _v3(w["a"], 0)
    aw = _v3(w["a"], 3)
    ar = cross(aw, r)
    wr = cross(lw, r)
    vp = (lv[0] + wr[0], lv[1] + wr[1], lv[2] + wr[2])
    cw = cross(lw, vp)
    _set3(out, 0, mat_vec(R, (av[0] + ar[0] + cw[0], av[1] + ar[1] + cw[1], av[2] + ar[2] + cw[2])))
    _set3(out, 3, mat_vec(R, aw))


@jit
def task_space(
    info: Table,
    bodies: Table,
    frames: Table,
    work: Table,
    q: Array,
    v: Array,
    current: Array,
    f: int,
    rows: Array,
    Lam: Array,
    N_mu: Array,
    J: Array,
    J_bar: Array,
    P_N: Array,
    M: Array,
    Y: Array,
    A: Array,
    n: Array,
    J6: Array,
    jdv: Array,
) -> bool:
    """Operational-space quantities of frame ``f``'s task rows ``rows`` (m of the 6: 0-2 ṗ, 3-5 ω).

    ``Λ = (J M⁻¹ Jᵀ)⁻¹``, ``N_μ = Λ (J M⁻¹ n − J̇ v)``, ``J̄ = M⁻¹ Jᵀ Λ``, ``P_N = I − Jᵀ J̄ᵀ``
    (Khatib 1987; EQUATIONS.md §2). ``M`` (nv × nv), ``Y`` (nv × 6), ``A`` (6 × 6), ``n`` (nv),
    ``J6`` (6 × nv) and ``jdv`` (6) are work. ``False`` if M or J M⁻¹ Jᵀ is singular.
    """
    nv = info[0]["nv"]
    m = rows.shape[0]
    kinematics(info, bodies, work, q)
    for i in range(nv):
        n[i] = 0.0
    # v̇ = 0 is read in the forward pass before n is written in the backward pass
    rnea(info, bodies, work, v, n, current, ALL_TERMS, n)
    frame_bias_acceleration(bodies, frames, work, f, jdv)
    frame_jacobian(info, bodies, frames, work, f, J6)
    for a in range(m):
        for k in range(nv):
            J[a, k] = J6[rows[a], k]
    crba(info, bodies, work, M)
    if not cholesky(M, nv):
        return False
    for a in range(m):
        for k in range(nv):
            Y[k, a] = J[a, k]
        cho_solve(M, nv, Y[:, a])
    for a in range(m):
        for b2 in range(m):
            s = 0.0
            for k in range(nv):
                s += J[a, k] * Y[k, b2]
            A[a, b2] = s
    if not cholesky(A, m):
        return False
    for a in range(m):
        for b2 in range(m):
            Lam[a, b2] = 1.0 if a == b2 else 0.0
    for a in range(m):
        cho_solve(A, m, Lam[:, a])
    for k in range(nv):
        for a in range(m):
            s = 0.0
            for b2 in range(m):
                s += Y[k, b2] * Lam[b2, a]
            J_bar[k, a] = s
    for a in range(m):  # J M⁻¹ n − J̇ v, into A's first column (A is no longer needed)
        s = 0.0
        for k in range(nv):
            s += Y[k, a] * n[k]
        A[a, 0] = s - jdv[rows[a]]
    for a in range(m):
        s = 0.0
        for b2 in range(m):
            s += Lam[a, b2] * A[b2, 0]
        N_mu[a] = s
    for i in range(nv):
        for j in range(nv):
            s = 1.0 if i == j else 0.0
            for a in range(m):
                s -= J[a, i] * J_bar[j, a]
            P_N[i, j] = s
    return True


@jit
def forward_dynamics_aba(
    info: Table,
    bodies: Table,
    work: Table,
    q: Array,
    v: Array,
    tau: Array,
    tau_ext: Array,
    current: Array,
    vdot: Array,
    M: Array,
) -> bool:
    """The same ``v̇`` as :func:`forward_dynamics`, by the articulated-body algorithm.

    Featherstone 2008, ch. 7, with each body's general 6 × 6 inertia (rigid + added mass) as its
    starting articulated inertia and its whole bias force (velocity terms, water, restoring) as its
    starting bias force. The base's 6 (free) or 3 (planar) coordinates are solved at the root by
    Cholesky; ``M`` (at least 6 × 6) is work. ``False`` if the root's inertia is not PD.
    """
    i0 = info[0]
    nb = i0["nb"]
    base = i0["base"]
    nvb = i0["nv_base"]
    kinematics(info, bodies, work, q)
    for i in range(i0["nv"]):
        vdot[i] = 0.0
    outward(info, bodies, work, v, vdot, current, ALL_TERMS)
    for i in range(nb):  # I^A = I, p^A = pb (into Ic and f)
        w = work[i]
        Ic = w["Ic"]
        Ib = bodies[i]["I"]
        for r in range(6):
            w["f"][r] = w["pb"][r]
            for c in range(6):
                Ic[r, c] = Ib[r, c]
    for i in range(nb - 1, 0, -1):
        b = bodies[i]
        w = work[i]
        IA = w["Ic"]
        pA = w["f"]
        axis = _v3(b["axis"], 0)
        k = b["vi"]
        if b["joint"] == REVOLUTE:
            Uv, Uw = _i6_half(IA, 3, axis)
        else:
            Uv, Uw = _i6_half(IA, 0, axis)
        D = dot(axis, Uw) if b["joint"] == REVOLUTE else dot(axis, Uv)
        sp = dot(axis, (pA[3], pA[4], pA[5])) if b["joint"] == REVOLUTE else dot(axis, (pA[0], pA[1], pA[2]))
        u = tau[k] + tau_ext[k] - sp - b["friction"] * v[k]
        U = (Uv[0], Uv[1], Uv[2], Uw[0], Uw[1], Uw[2])
        for r in range(6):
            w["U"][r] = U[r]
        w["D"] = D
        w["u"] = u
        inv = 1.0 / D
        for r in range(6):
            for c in range(6):
                IA[r, c] -= U[r] * U[c] * inv
        cv, cw = _i6(IA, _v3(w["c"], 0), _v3(w["c"], 3))
        s = u * inv
        pv = (pA[0] + cv[0] + U[0] * s, pA[1] + cv[1] + U[1] * s, pA[2] + cv[2] + U[2] * s)
        pw = (pA[3] + cw[0] + U[3] * s, pA[4] + cw[1] + U[4] * s, pA[5] + cw[2] + U[5] * s)
        R = _m3(w["Rp"])
        p = _v3(w["pp"], 0)
        wl = work[b["parent"]]
        _congruence_add(R, p, IA, wl["Ic"])
        _transmit(R, p, pv, pw, wl["f"])
    # the root: (Sᵀ I^A S) q̈_b = τ_b − Sᵀ (p^A + I^A c_0), a_0 = S q̈_b + c_0
    w0 = work[0]
    R00 = w0["R"][0, 0]
    R10 = w0["R"][1, 0]
    if nvb > 0:
        IA = w0["Ic"]
        c0v = _v3(w0["c"], 0)
        c0w = _v3(w0["c"], 3)
        iv, iw = _i6(IA, c0v, c0w)
        pA = w0["f"]
        _base_project(base, R00, R10, (pA[0] + iv[0], pA[1] + iv[1], pA[2] + iv[2]),
                      (pA[3] + iw[0], pA[4] + iw[1], pA[5] + iw[2]), vdot, 0)  # fmt: skip
        for m in range(nvb):
            vdot[m] = tau[m] + tau_ext[m] - vdot[m]
        if base == FREE:  # S = I₆: Sᵀ I^A S is I^A
            for m in range(6):
                for n in range(m + 1):
                    M[m, n] = IA[m, n]
        else:
            for m in range(nvb):
                sv, sw = _dof_motion(base, R00, R10, bodies, m, nvb)
                fv, fw = _i6(IA, sv, sw)
                for n in range(m + 1):
                    tv, tw = _dof_motion(base, R00, R10, bodies, n, nvb)
                    M[m, n] = dot(tv, fv) + dot(tw, fw)
        if not cholesky(M, nvb):
            return False
        cho_solve(M, nvb, vdot)
        av, aw = _base_motion(base, R00, R10, vdot)
        av = (av[0] + c0v[0], av[1] + c0v[1], av[2] + c0v[2])
        aw = (aw[0] + c0w[0], aw[1] + c0w[1], aw[2] + c0w[2])
    else:
        av = (0.0, 0.0, 0.0)
        aw = (0.0, 0.0, 0.0)
    _set3(w0["a"], 0, av)
    _set3(w0["a"], 3, aw)
    for i in range(1, nb):
        b = bodies[i]
        w = work[i]
        wl = work[b["parent"]]
        av, aw = xform_motion(_m3(w["Rp"]), _v3(w["pp"], 0), _v3(wl["a"], 0), _v3(wl["a"], 3))
        av = (av[0] + w["c"][0], av[1] + w["c"][1], av[2] + w["c"][2])
        aw = (aw[0] + w["c"][3], aw[1] + w["c"][4], aw[2] + w["c"][5])
        U = w["U"]
        qdd = (
            w["u"] - (U[0] * av[0] + U[1] * av[1] + U[2] * av[2] + U[3] * aw[0] + U[4] * aw[1] + U[5] * aw[2])
        ) / w["D"]
        vdot[b["vi"]] = qdd
        axis = _v3(b["axis"], 0)
        if b["joint"] == REVOLUTE:
            aw = (aw[0] + axis[0] * qdd, aw[1] + axis[1] * qdd, aw[2] + axis[2] * qdd)
        else:
            av = (av[0] + axis[0] * qdd, av[1] + axis[1] * qdd, av[2] + axis[2] * qdd)
        _set3(w["a"], 0, av)
        _set3(w["a"], 3, aw)
    return True
