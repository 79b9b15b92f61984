"""``none``: no observer. The controller is told ``τ̂_dis = 0`` on every axis; nothing is kept.

A registered observer like any other (:mod:`uvms.observers`), so that the kernel calls an observer
every period without asking whether there is one: a bare label ``csmc`` is ``csmc+none``.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_inline

__all__ = ["GAINS", "KEY", "estimate", "init", "step"]

Array = npt.NDArray[np.float64]

KEY = "none"

GAINS = None
"""No gains: the label takes none (``observer_gains`` given for it is refused)."""


@jit_inline
def init(
    p: Array,
    x: Array,
    Tc: float,
    mu: Array,
    mu_dot: Array,
    m: int,
    Lam: Array,
    J: Array,
    Y: Array,
    nv: int,
) -> None:
    """Nothing to start."""


@jit_inline
def estimate(p: Array, x: Array, mu: Array, mu_dot: Array, m: int, Lam: Array, tau_hat: Array) -> None:
    """``τ̂_dis = 0`` [N; N m] on every axis."""
    for a in range(m):
        tau_hat[a] = 0.0


@jit_inline
def step(
    p: Array,
    x: Array,
    Tc: float,
    F: Array,
    tau_hat: Array,
    N_mu: Array,
    Lam: Array,
    J: Array,
    Y: Array,
    mu: Array,
    mu_dot: Array,
    s: Array,
    ds: Array,
    m: int,
    nv: int,
    w: Array,
    y: Array,
) -> None:
    """Nothing to advance."""
