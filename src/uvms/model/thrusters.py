"""Thrust allocation: the thrusts that give the wanted wrench on the vehicle, within their limits.

The thrusters of a :class:`~uvms.models.ModelSpec` act on the vehicle through the allocation matrix
``B`` (6 × n, :meth:`~uvms.models.ModelSpec.allocation_matrix`): the body-frame wrench of the
thrusts ``T`` [N] is ``τ = B T`` (Fossen 2011, §11.2, eq. 11.7 with unit gains). A controller
asks for ``τ_c`` on the controlled degrees of freedom (the rows ``B_c`` of ``B``); allocation
chooses ``T`` with ``−T_rev,i <= T_i <= T_fwd,i`` (each thruster's thrust curve):

``pseudo-inverse`` (the default)
    The weighted least-norm solution ``T = W⁻¹ B_cᵀ (B_c W⁻¹ B_cᵀ)⁻¹ τ_c`` (Fossen 2011,
    eq. 11.33; ``W = diag(weights)``, ones by default: every thruster costs the same), then each
    thrust clipped to its limits. Exact (``B_c T = τ_c``) while no thrust saturates.
``bounded``
    Saturation-aware: the box-constrained least squares
    ``min ½ ‖B_c T − τ_c‖² + ½ ε Tᵀ W T`` subject to the limits, solved by a primal active-set
    method in compiled code (:func:`box_least_squares`), started from the clipped solution. When
    the pseudo-inverse solution is within the limits it is returned as it is. The small ``ε``
    (``regularisation`` × ‖B_c‖²_F / n) only picks, among thrusts with the same residual, the
    one of least weighted norm; a saturated demand is met as closely as the limits allow (to
    within ε's trade of residual against norm: 4e-8 N at most against SciPy's bounded-variable
    least squares on 200 saturated BlueROV2 Heavy demands), which clipping does not do
    (clipping one thruster spoils the wrench of the others).

Both methods allocate into arrays given to them, with no allocation of their own, so that the
closed-loop kernel can call them once per control period.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from uvms._jit import jit
from uvms.model.multibody.algorithms import cho_solve, cholesky
from uvms.models.spec import THRUSTER_DOFS, ModelError, ModelSpec

__all__ = ["METHODS", "Allocation", "box_least_squares", "clipped_pseudo_inverse", "lag_factors", "lag_step"]

Array = npt.NDArray[np.float64]
METHODS = ("pseudo-inverse", "bounded")
"""The allocation methods (see the module's docstring)."""


@jit
def clipped_pseudo_inverse(P: Array, lo: Array, hi: Array, tau: Array, T: Array) -> None:
    """``T = clip(P τ, lo, hi)``: ``P`` (n × k) the weighted pseudo-inverse, ``lo <= 0 <= hi`` [N]."""
    n, k = P.shape
    for i in range(n):
        t = 0.0
        for j in range(k):
            t += P[i, j] * tau[j]
        if t > hi[i]:
            t = hi[i]
        elif t < lo[i]:
            t = lo[i]
        T[i] = t


@jit
def box_least_squares(
    H: Array,
    c: Array,
    lo: Array,
    hi: Array,
    x: Array,
    grad: Array,
    free: npt.NDArray[np.int64],
    idx: npt.NDArray[np.int64],
    L: Array,
    y: Array,
    max_iter: int,
) -> int:
    """Minimise ``½ xᵀ H x − cᵀ x`` subject to ``lo <= x <= hi`` (``H`` symmetric positive definite).

    A primal active-set method: ``x`` holds the start (clipped into the box first) and the result.
    Each iteration solves the equality-constrained problem on the free variables (Cholesky of
    ``H_FF`` into ``L``), steps towards its solution as far as the box allows, and fixes the
    variable that blocks the step; at a face's optimum it frees the bound variable whose
    multiplier ``∇_i = (H x − c)_i`` has the wrong sign (KKT: ``∇_i >= 0`` at a lower bound,
    ``<= 0`` at an upper one). ``grad``, ``free``, ``idx``, ``L``, ``y`` are work arrays (n, and
    n × n for ``L``). Returns the number of iterations, or −1 if ``max_iter`` did not suffice or
    ``H_FF`` is not positive definite (``x`` is then feasible but not optimal).
    """
    n = x.shape[0]
    scale = 0.0
    for i in range(n):
        scale = max(scale, abs(H[i, i]))
    tol = 1e-12 * max(scale, 1.0)
    for i in range(n):
        if x[i] <= lo[i]:
            x[i] = lo[i]
            free[i] = 0
        elif x[i] >= hi[i]:
            x[i] = hi[i]
            free[i] = 0
        else:
            free[i] = 1
    for it in range(max_iter):
        m = 0
        for i in range(n):
            if free[i] == 1:
                idx[m] = i
                m += 1
        if m > 0:
            # H_FF z = c_F − H_FB x_B, by Cholesky of H_FF gathered into L (the core's factor and solve).
            for a in range(m):
                i = idx[a]
                r = c[i]
                for j in range(n):
                    if free[j] == 0:
                        r -= H[i, j] * x[j]
                y[a] = r
                for b in range(a + 1):
                    L[a, b] = H[i, idx[b]]
            if not cholesky(L, m):
                return -1
            cho_solve(L, m, y)
            # Step from x (feasible) towards z = y as far as the box allows.
            alpha = 1.0
            block = -1
            block_upper = False
            for a in range(m):
                i = idx[a]
                d = y[a] - x[i]
                if d > 0.0 and x[i] + d > hi[i]:
                    step = (hi[i] - x[i]) / d
                    if step < alpha:
                        alpha = step
                        block = i
                        block_upper = True
                elif d < 0.0 and x[i] + d < lo[i]:
                    step = (lo[i] - x[i]) / d
                    if step < alpha:
                        alpha = step
                        block = i
                        block_upper = False
            for a in range(m):
                i = idx[a]
                x[i] += alpha * (y[a] - x[i])
            if block >= 0:
                x[block] = hi[block] if block_upper else lo[block]
                free[block] = 0
                continue
        # The optimum of this face: is a bound wrongly held?
        worst = -1
        worst_value = tol
        for i in range(n):
            g = -c[i]
            for j in range(n):
                g += H[i, j] * x[j]
            grad[i] = g
            if free[i] == 0:
                wrong = -g if x[i] <= lo[i] else g
                if wrong > worst_value:
                    worst_value = wrong
                    worst = i
        if worst < 0:
            return it + 1
        free[worst] = 1
    return -1


def lag_factors(time_constant: Array, dt: float) -> Array:
    """Per thruster, ``exp(−dt / T_c)`` (0 where ``T_c = 0``: no lag).

    The exact decay of a first-order lag ``T_c Ṫ + T = T_cmd`` over a step ``dt`` under a held
    command.
    """
    tc = np.asarray(time_constant, dtype=np.float64)
    out = np.zeros_like(tc)
    lagging = tc > 0.0
    out[lagging] = np.exp(-dt / tc[lagging])
    return out


@jit
def lag_step(T: Array, T_cmd: Array, decay: Array) -> None:
    """Advance the thrusts ``T`` one step towards the held ``T_cmd``: ``T ← T_cmd + (T − T_cmd) decay``."""
    for i in range(T.shape[0]):
        T[i] = T_cmd[i] + (T[i] - T_cmd[i]) * decay[i]


@dataclass(frozen=True)
class Allocation:
    """The thrust allocation of one model: matrices and limits, ready for the compiled solvers.

    Build it with :meth:`of`. ``dofs`` are the controlled degrees of freedom (rows of ``B``),
    ``lower``/``upper`` the thrust limits [N] (``−max_reverse``, ``max_forward`` of each curve).
    """

    dofs: tuple[str, ...]
    B: Array
    """Allocation matrix on the controlled DOFs, k × n."""
    pinv: Array
    """The weighted pseudo-inverse ``W⁻¹ B_cᵀ (B_c W⁻¹ B_cᵀ)⁻¹``, n × k."""
    H: Array
    """``B_cᵀ B_c + ε W``, n × n, of the bounded problem."""
    lower: Array
    upper: Array
    weights: Array
    method: Literal["pseudo-inverse", "bounded"]

    @classmethod
    def of(
        cls,
        spec: ModelSpec,
        method: str = "pseudo-inverse",
        weights: Any = None,
        regularisation: float = 1e-10,
    ) -> Allocation:
        """The allocation of ``spec``'s thrusters by ``method`` (one of :data:`METHODS`).

        ``weights``: the cost of each thruster's thrust in ``W`` (positive; ones by default);
        ``regularisation``: the relative ``ε`` of the bounded problem (positive, small).
        """
        if not isinstance(spec, ModelSpec):
            raise ValueError(f"spec = {spec!r}: must be a uvms.models.ModelSpec")
        if not spec.thrusters:
            raise ModelError([f"model {spec.name!r}: has no thrusters to allocate to"])
        if method not in METHODS:
            raise ValueError(f"allocation method = {method!r}: must be one of {', '.join(METHODS)}")
        n = len(spec.thrusters)
        w = np.ones(n) if weights is None else np.asarray(weights, dtype=np.float64)
        if w.shape != (n,) or not np.all(np.isfinite(w)) or np.any(w <= 0.0):
            raise ValueError(
                f"thruster weights = {np.asarray(weights).tolist()}: must be {n} positive numbers"
            )
        if not (isinstance(regularisation, float | int) and 0.0 < regularisation < 1e-2):
            raise ValueError(f"regularisation = {regularisation!r}: must be a number in (0, 0.01)")
        dofs = spec.controlled_dofs()
        rows = [THRUSTER_DOFS["free"].index(d) for d in dofs]
        B = np.ascontiguousarray(spec.allocation_matrix()[rows])
        Winv = np.diag(1.0 / w)
        pinv = Winv @ B.T @ np.linalg.inv(B @ Winv @ B.T)
        eps = regularisation * float(np.sum(B * B)) / n
        H = B.T @ B + eps * np.diag(w)
        curves = [spec.curves[t.curve] for t in spec.thrusters]
        lower = np.array([-c.max_reverse for c in curves])
        upper = np.array([c.max_forward for c in curves])
        return cls(dofs, B, np.ascontiguousarray(pinv), H, lower, upper, w, method)  # type: ignore[arg-type]

    def without(self, lost: int) -> Allocation:
        """The allocation that knows thruster ``lost`` (0-based) gives nothing: the others share its work.

        Its column of ``B_c`` is zeroed and its limits are 0; ``pinv`` is the weighted least-norm
        solution over the others, ``W^{-1/2} (B_c W^{-1/2})⁺`` (the Moore-Penrose inverse: the same
        as :meth:`of`'s formula while the others keep the rank, and the least-squares one where
        they do not), which commands it 0; ``H = B_cᵀ B_c + ε W`` with the same ``ε W``, so that
        the bounded problem's gradient on it is 0 and it stays at its 0 bound.
        """
        B = self.B.copy()
        B[:, lost] = 0.0
        s = 1.0 / np.sqrt(self.weights)
        pinv = s[:, None] * np.linalg.pinv(B * s[None, :])
        H = B.T @ B + (self.H - self.B.T @ self.B)
        lower = self.lower.copy()
        upper = self.upper.copy()
        lower[lost] = 0.0
        upper[lost] = 0.0
        return Allocation(
            self.dofs, B, np.ascontiguousarray(pinv), H, lower, upper, self.weights, self.method
        )

    def thrusts(self, tau: Any) -> Array:
        """The thrusts [N] for the wanted wrench ``tau`` on :attr:`dofs` (a new array)."""
        k, n = self.B.shape
        tau = np.asarray(tau, dtype=np.float64)
        if tau.shape != (k,) or not np.all(np.isfinite(tau)):
            raise ValueError(f"tau = {tau.tolist()}: must be {k} finite numbers ({', '.join(self.dofs)})")
        T = np.empty(n)
        clipped_pseudo_inverse(self.pinv, self.lower, self.upper, tau, T)
        if self.method == "bounded" and np.any(
            (self.pinv @ tau > self.upper) | (self.pinv @ tau < self.lower)
        ):
            c = self.B.T @ tau
            work = np.empty(n), np.zeros(n, np.int64), np.zeros(n, np.int64), np.zeros((n, n)), np.empty(n)
            its = box_least_squares(self.H, c, self.lower, self.upper, T, *work, 10 * n + 20)
            if its < 0:  # pragma: no cover - the method terminates on positive definite H
                raise RuntimeError(f"bounded allocation did not converge for tau = {tau.tolist()}")
        return T

    def wrench(self, thrusts: Any) -> Array:
        """The wrench on :attr:`dofs` that ``thrusts`` [N] give: ``B_c T``."""
        return np.asarray(self.B @ np.asarray(thrusts, dtype=np.float64))
