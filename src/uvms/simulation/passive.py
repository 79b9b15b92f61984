"""The passive system: the machine released in a current, no control input.

:func:`release_machine` releases any machine (a preset or a :class:`~uvms.models.ModelSpec`: a
free, planar or fixed base) through the general core: the replay's integrator
(:func:`uvms.simulation.prescribed_kernel.run`) with no coordinate prescribed, so that every
coordinate responds to weight, buoyancy, the water and the current alone. ``uvms release`` runs it.

:func:`release` is the paper's planar plant on its own hand-written dynamics, with a constant input
``tau`` besides: the test bed for energy and frame-invariance checks (``tests/model``,
``tests/simulation``). The time loops are compiled; the logs are decimated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms._jit import jit
from uvms.errors import SimulationDiverged, SimulationInterrupted
from uvms.model.dynamics import kinetic_energy
from uvms.model.kinematics import end_effector, frames_of
from uvms.model.plant import Record, plant, vec5
from uvms.model.system import NQ, as_vector
from uvms.models import ModelSpec
from uvms.params import UVMSParams
from uvms.scenario import Scenario
from uvms.simulation.budget import check_memory
from uvms.simulation.interrupt import STOP_POLL, call_interruptibly, stop_flag
from uvms.simulation.rk4 import rk4_of

Array = npt.NDArray[np.float64]


@jit
def _run(
    P: Record,
    q: Array,
    dq: Array,
    tau: Array,
    vcx: float,
    vcy: float,
    tau_ext: Array,
    dt: float,
    n_steps: int,
    log_every: int,
    log_q: Array,
    log_dq: Array,
    bound: float,
    stop: npt.NDArray[np.int64],
) -> tuple[int, int]:
    """Integrate ``n_steps`` RK4 steps from ``(q, q̇)`` (updated in place), logging every ``log_every``.

    Row 0 of the logs is the initial state. Returns ``(rows, steps)``: the log rows written and
    the steps completed. On a non-finite state, or one with some ``|q_i|`` or ``|q̇_i|`` above
    ``bound``, it stops there, leaving ``(q, q̇)`` at the last good state (then ``steps < n_steps``).
    It also stops, at a step of its own, when another thread sets ``stop[0]`` (looked at every
    ``STOP_POLL`` steps).
    """
    p = plant(P)
    qv = vec5(q)
    dqv = vec5(dq)
    tv = vec5(tau)
    ext = vec5(tau_ext)
    for i in range(5):
        log_q[0, i] = qv[i]
        log_dq[0, i] = dqv[i]
    rows = 1
    steps = n_steps
    for k in range(n_steps):
        if k % STOP_POLL == 0 and stop[0] != 0:
            steps = k
            break
        ok, qn, dqn, _ = rk4_of(p, qv, dqv, frames_of(p, qv), tv, vcx, vcy, ext, dt)
        for i in range(5):
            if not (abs(qn[i]) <= bound and abs(dqn[i]) <= bound):  # also false for NaN
                ok = False
        if not ok:  # keep the last good state
            steps = k
            break
        qv = qn
        dqv = dqn
        if (k + 1) % log_every == 0:
            for i in range(5):
                log_q[rows, i] = qv[i]
                log_dq[rows, i] = dqv[i]
            rows += 1
    for i in range(5):
        q[i] = qv[i]
        dq[i] = dqv[i]
    return rows, steps


@jit
def _observe(P: Record, log_q: Array, log_dq: Array, mu: Array, energy: Array) -> None:
    """Fill the end-effector positions and kinetic energies of the logged states."""
    M = np.empty((5, 5))
    h = np.empty(5)
    d = np.empty(5)
    for k in range(log_q.shape[0]):
        mu[k, 0], mu[k, 1] = end_effector(P, log_q[k])
        energy[k] = kinetic_energy(P, log_q[k], log_dq[k], M, h, d)


@dataclass(frozen=True)
class PassiveResult:
    """The decimated log of a passive run."""

    t: Array
    """Time [s], shape (n,)."""
    q: Array
    """Generalised positions ``[x, y, ψ, θ1, θ2]``, shape (n, 5)."""
    dq: Array
    """Generalised velocities, shape (n, 5)."""
    mu: Array
    """End-effector position [m], shape (n, 2)."""
    kinetic_energy: Array
    """``½ q̇ᵀ M q̇`` [J], shape (n,)."""


PAPER_START = (-3.507, -0.707, 0.0, math.pi / 4, -math.pi / 4)
"""The paper's machine's start, ``[x, y, ψ, θ1, θ2]`` [m, rad]: on the desired path at rest
(``substitute-parameters.md``); the coordinates of ``paper-planar`` in the general core too."""

STARTS: dict[str, tuple[float, ...]] = {"paper-planar": PAPER_START}
"""The start of a machine's release by preset name; any other starts at its neutral configuration
(:meth:`uvms.Multibody.neutral`: the base at the origin, level, the joints at zero)."""


def release_steps(duration: float, dt: float, log_dt: float, **positive: float) -> tuple[int, int]:
    """A release's RK4 steps ``round(duration / dt)`` and steps per log row ``log_dt / dt``.

    ``duration``, ``dt``, ``log_dt`` [s] and any ``positive`` (``divergence_bound``) must be finite
    and > 0, and ``log_dt`` a whole multiple of ``dt``; else a ``ValueError`` naming the first
    input that is not, its value and the rule (before any work starts).
    """
    for name, value in {"duration": duration, "dt": dt, "log_dt": log_dt, **positive}.items():
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} = {value!r}: must be a finite number > 0")
    log_every = round(log_dt / dt)
    if log_every < 1 or not math.isclose(log_every * dt, log_dt, rel_tol=1e-9):
        raise ValueError(f"log_dt = {log_dt!r}: must be a whole multiple of dt = {dt!r}")
    return round(duration / dt), log_every


def release(
    params: UVMSParams | None = None,
    q0: Any = PAPER_START,
    dq0: Any = (0.0, 0.0, 0.0, 0.0, 0.0),
    current: Any = (0.1, 0.2),
    duration: float = 20.0,
    dt: float = 1e-3,
    log_dt: float = 0.01,
    tau: Any = (0.0, 0.0, 0.0, 0.0, 0.0),
    tau_ext: Any = (0.0, 0.0, 0.0, 0.0, 0.0),
    divergence_bound: float = Scenario.divergence_bound,
) -> PassiveResult:
    """Simulate the system released from ``(q0, dq0)`` under a constant input ``tau`` (default none).

    Defaults: the substitute parameters, the start on the desired path of
    ``substitute-parameters.md``, the paper's current (0.1, 0.2) m/s, 20 s at a 1 ms RK4 step,
    logged at 100 Hz. Raises :class:`~uvms.errors.SimulationDiverged` (with the log so far) if the
    state stops being finite or some ``|q_i|`` or ``|q̇_i|`` exceeds ``divergence_bound`` (the
    closed loop's default, :attr:`uvms.scenario.Scenario.divergence_bound`: a coarse step that
    blows up is reported, not summarised), and :class:`~uvms.errors.SimulationInterrupted` (with
    the log so far) within about a second of Ctrl-C.
    """
    from uvms.model.system import PlanarUVMS

    model = PlanarUVMS(params)
    q = as_vector(q0, "q0", NQ).copy()
    dq = as_vector(dq0, "dq0", NQ).copy()
    vc = as_vector(current, "current", 2)
    tv = as_vector(tau, "tau", NQ)
    ext = as_vector(tau_ext, "tau_ext", NQ)
    n_steps, log_every = release_steps(duration, dt, log_dt, divergence_bound=divergence_bound)
    n_rows = n_steps // log_every + 1
    check_memory(
        n_rows * 2 * NQ * 8.0,
        f"the log of {n_rows:,} rows ({duration:g} s logged every {log_dt:g} s)",
        "shorten the duration or log less often",
    )
    log_q = np.empty((n_rows, NQ))
    log_dq = np.empty((n_rows, NQ))
    stop = stop_flag()
    (rows, steps), _ = call_interruptibly(
        _run,
        stop,
        model.packed,
        q,
        dq,
        tv,
        vc[0],
        vc[1],
        ext,
        dt,
        n_steps,
        log_every,
        log_q,
        log_dq,
        divergence_bound,
    )
    t = np.arange(rows, dtype=np.float64) * (log_every * dt)
    mu = np.empty((rows, 2))
    energy = np.empty(rows)
    _observe(model.packed, log_q[:rows], log_dq[:rows], mu, energy)
    result = PassiveResult(t=t, q=log_q[:rows], dq=log_dq[:rows], mu=mu, kinetic_energy=energy)
    if steps < n_steps and stop[0]:
        raise SimulationInterrupted(steps * dt, result)
    if steps < n_steps:
        raise SimulationDiverged(steps * dt, q, dq, result)
    return result


@dataclass(frozen=True)
class MachineRelease:
    """The decimated log of a machine's passive release (:func:`release_machine`).

    ``q`` (n × nq) and ``v`` (n × nv) in :class:`uvms.Multibody`'s conventions: the base's
    coordinates first (a free base ``x y z`` [m] earth frame, ``qw qx qy qz``, then ``u v w``
    [m/s], ``p q r`` [rad/s] in body axes, Fossen's η and ν; a planar base ``x y yaw`` in the earth
    frame; a fixed base none), then the joints [rad, m].
    """

    spec: ModelSpec
    t: Array
    """Time [s], shape (n,)."""
    q: Array
    v: Array
    end_effector: Array
    """The end effector's position [m], earth frame, shape (n, 3)."""
    kinetic_energy: Array
    """``½ vᵀ M(q) v`` [J] (the added mass's included), shape (n,)."""

    @property
    def base_q(self) -> int:
        """How many of ``q``'s entries are the base's (7 free, 3 planar, 0 fixed)."""
        return int(self.q.shape[1]) - (len(self.spec.bodies) - 1)

    @property
    def base_v(self) -> int:
        """How many of ``v``'s entries are the base's (6 free, 3 planar, 0 fixed)."""
        return int(self.v.shape[1]) - (len(self.spec.bodies) - 1)


def release_machine(
    model: ModelSpec | str = "paper-planar",
    q0: Any = None,
    v0: Any = None,
    current: Any = (0.1, 0.2, 0.0),
    duration: float = 20.0,
    dt: float = 1e-3,
    log_dt: float = 0.01,
) -> MachineRelease:
    """Release ``model`` from ``(q0, v0)`` (default :data:`STARTS`, at rest) in the current ``current``.

    No coordinate is driven or held: the replay's compiled RK4 integrator of the general core
    (:func:`uvms.simulation.prescribed_kernel.run`; RKMK on a free base's attitude) with nothing
    prescribed. ``current`` is ``V_c`` [m/s], earth frame (the paper's (0.1, 0.2) by default).
    Raises :class:`ValueError` (one line naming the input), and, with the log so far,
    :class:`~uvms.errors.SimulationDiverged` and :class:`~uvms.errors.SimulationInterrupted`.
    """
    from uvms.model.multibody.system import Multibody
    from uvms.models import preset
    from uvms.simulation import prescribed_kernel as PK
    from uvms.simulation.prescribed import BOUND, STATUSES

    spec = preset(model) if isinstance(model, str) else model
    mb = Multibody(spec)
    n_steps, log_every = release_steps(duration, dt, log_dt)
    start = STARTS.get(spec.name) if q0 is None else q0
    q = mb.neutral() if start is None else mb.check_q(start)
    v = np.zeros(mb.nv) if v0 is None else mb.check_v(v0, "v0")
    n_rows = n_steps // log_every + 2
    check_memory(
        n_rows * (1 + mb.nq + mb.nv) * 8.0,
        f"the log of {n_rows:,} rows ({duration:g} s logged every {log_dt:g} s)",
        "shorten the duration or log less often",
    )
    config = np.zeros(1, dtype=PK.CONFIG)
    c = config[0]
    c["dt"], c["n_steps"], c["log_every"], c["bound"] = dt, n_steps, log_every, BOUND
    c["t0"], c["n_joint"], c["current"] = 0.0, 0, Multibody.check_current(current)
    none = np.zeros(0, dtype=np.int64)  # nothing prescribed: every coordinate is free
    free = np.arange(mb.nv, dtype=np.int64)
    samples = np.zeros((2 * n_steps + 1, 0))
    state = np.concatenate([q, v])
    log_t, log_q, log_v = np.empty(n_rows), np.empty((n_rows, mb.nq)), np.empty((n_rows, mb.nv))
    out = np.zeros(3)
    tb = mb.tables
    _, interrupted = call_interruptibly(
        PK.run, stop_flag(), tb.info, tb.bodies, mb._work, config, none, free, none, samples,
        samples, samples, state, log_t, log_q, log_v, np.empty((n_rows, 0)), out,
    )  # fmt: skip
    rows = int(out[2])
    qs, vs = log_q[:rows].copy(), log_v[:rows].copy()
    tip = "end_effector" if "end_effector" in mb.frame_names else mb.frame_names[-1]
    result = MachineRelease(
        spec=spec,
        t=log_t[:rows].copy(),
        q=qs,
        v=vs,
        end_effector=np.array([mb.frame_position(qk, tip) for qk in qs]).reshape(rows, 3),
        kinetic_energy=np.array([mb.kinetic_energy(qk, vk) for qk, vk in zip(qs, vs, strict=True)]),
    )
    status = STATUSES[int(out[0])]
    if status == "diverged":
        raise SimulationDiverged(float(out[1]), state[: mb.nq], state[mb.nq :], result)
    if status == "interrupted" or interrupted:
        raise SimulationInterrupted(float(out[1]), result)
    return result
