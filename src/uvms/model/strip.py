"""Strip theory's cross-flow drag on a slender link: the exact integral of ``|v| v`` along it.

Shared by the planar model (:mod:`uvms.model.dynamics`) and the general core
(:mod:`uvms.model.multibody.algorithms`): a link's cross-flow velocity varies linearly along its
axis, so the drag force and its moment are integrals of a piecewise quadratic, done in closed form.
"""

from __future__ import annotations

from uvms._jit import jit_inline

__all__ = ["drag_exact"]


@jit_inline
def drag_exact(length: float, va: float, vb: float) -> tuple[float, float]:
    """``(∫₀ˡ |v| v ds, ∫₀ˡ s |v| v ds)`` for ``v`` linear from ``va`` at s = 0 to ``vb`` at s = l.

    ``length`` [m], ``va, vb`` [m/s]; the results [m³/s², m⁴/s²] (times ``½ ρ C_d D`` a force [N]
    and a moment about s = 0 [N m]). Exact: on a stretch ``[s0, s0 + ℓ]`` where v keeps its sign and
    runs from ``v0`` to ``v1``, ``∫ v² ds = ℓ (v0² + v0 v1 + v1²) / 3`` and
    ``∫ (s − s0) v² ds = ℓ² (v0² + 2 v0 v1 + 3 v1²) / 12``; a sign change splits the link at the
    root, where v = 0.
    """
    if (va >= 0.0) == (vb >= 0.0) or va == 0.0 or vb == 0.0:
        sign = 1.0 if va + vb >= 0.0 else -1.0
        f = length * (va * va + va * vb + vb * vb) / 3.0
        m = length * length * (va * va + 2.0 * va * vb + 3.0 * vb * vb) / 12.0
        return sign * f, sign * m
    root = length * va / (va - vb)
    rest = length - root
    fa = root * va * va / 3.0  # from va down to 0 over [0, root]
    ma = root * root * va * va / 12.0
    fb = rest * vb * vb / 3.0  # from 0 up to vb over [root, length]
    mb = root * fb + rest * rest * 3.0 * vb * vb / 12.0
    sa = 1.0 if va > 0.0 else -1.0
    return sa * fa - sa * fb, sa * ma - sa * mb
