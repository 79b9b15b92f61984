"""The paper's plant through the general closed loop: the planar backend against the general core.

Three figures on ``paper-planar`` (nv = 5), each the minimum over alternating rounds:

1. one RK4 step of the general kernel (:func:`uvms.simulation.spatial_kernel.rk4_step`, in a
   compiled loop) with the planar backend (the paper's closed forms,
   :mod:`uvms.model.multibody.backend`), with the general core (the ABA), and the planar kernel's
   own step (:func:`uvms.simulation.rk4.rk4_of`), in µs per step;
2. the general kernel's closed-loop step (:func:`uvms.simulation.spatial_kernel.run`,
   ``nftsmc+do``) on ``paper-planar`` with direct actuation, both backends, in µs per step;
3. the plain-C yardstick of the paper's closed loop (:mod:`benchmarks.yardstick`) in the same
   rounds, and the ratio of figure 2 (planar backend) to it: issue 20 asks for at most 1.2×.

The general scenario does not yet take a planar base, so the closed loop is set up here
(:func:`paper_planar_loop`): the paper's plant and initial state, the planar stack's nominal
model for the seed (``UVMSParams.perturbed``, as :func:`uvms.simulation.closed_loop.nominal_params`),
the paper's current and disturbance, RK4 at 1 ms with control every step, the general kernel's
own path (a horizontal circle through the start), null-space command and noise. It is the loop
whose speed the figure measures, not Table 1's run (docs/one-loop.md lists what differs).

``--json`` prints the figures as JSON. ``--quick``: 3 rounds of 20 s runs (default 5 of 200 s).
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository: benchmarks/


PAPER = "nftsmc+do"
CIRCLE_RADIUS = 0.5  # m
CIRCLE_PERIOD = 50.0  # s
NULL_DAMPING = (1.0, 1.0, 1.0, 1.0, 1.0)  # 1/s
NULL_STIFFNESS = (0.0, 0.0, 1.0, 1.0, 1.0)  # 1/s²
NOISE_STD = 1e-4  # m, rad; m/s, rad/s


def paper_planar_loop(
    backend: str = "auto", duration: float = 20.0, label: str = PAPER, seed: int = 0
) -> tuple[Callable[[], tuple[int, Any, Any]], int]:
    """A function that runs ``paper-planar`` once through the general kernel, and its step count.

    ``backend`` is :func:`~uvms.model.multibody.tables.compile_spec`'s, for the true and the
    controller's model alike. The function returns ``(status, out, log)``: the kernel's status,
    its :data:`~uvms.simulation.spatial_kernel.OUT` record and its log rows.
    """
    from uvms.model.multibody.tables import compile_spec, work_array
    from uvms.models import from_planar_params, preset
    from uvms.rng import seed_state
    from uvms.scenario import paper, spatial
    from uvms.simulation import spatial_kernel as SK
    from uvms.simulation.closed_loop import nominal_params
    from uvms.simulation.spatial import resolve_spatial

    sc = paper(noise="zero-mean", duration=duration)
    spec = preset("paper-planar")
    true = compile_spec(spec, backend)
    model = compile_spec(from_planar_params(nominal_params(sc, seed)), backend)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = resolve_spatial(spatial(task_dim=2), label, seed=seed)
    q0, v0 = sc.initial_state()
    C = np.zeros(1, SK.CONFIG)
    c = C[0]
    n_ctrl = round(duration / sc.dt)
    c["dt"] = sc.dt
    c["n_sub"] = 1
    c["n_ctrl"] = n_ctrl
    c["log_every"] = 10
    c["bound"] = 1e6
    c["nq"] = c["nv"] = 5
    c["q0"][:5] = q0
    c["v0"][:5] = v0
    c["current"][:2] = sc.current
    c["tau_ext"][:5] = sc.disturbance
    c["noise_on"] = 1
    c["q_std"][:5] = NOISE_STD
    c["v_std"][:5] = NOISE_STD
    tip = true.frame_index["end_effector"]
    c["frame"] = tip
    c["m"] = 2
    c["rows"][:2] = (0, 1)
    R = np.empty((3, 3))
    p = np.empty(3)
    work = work_array(true)
    SK.backend.forward_dynamics(true.info, true.bodies, work, q0, v0, np.zeros(5), np.zeros(5), np.zeros(3),
                          np.zeros(5), np.zeros((6, 6)))  # fmt: skip
    SK.A.frame_pose(true.bodies, true.frames, work, tip, R, p)
    c["path_kind"] = 0  # a helix with no rise: a circle in the plane z = 0, starting at the end-effector
    c["path"][:6] = (p[0] - CIRCLE_RADIUS, p[1], 0.0, CIRCLE_RADIUS, 0.0, CIRCLE_PERIOD)
    c["control"] = 1
    c["ctrl"] = _ctrl(run.controller)
    c["gains"][:2] = run.gains
    c["obs_on"] = 1 if run.observer != "none" else 0
    c["obs_mode"] = _gain_mode(run.observer_gain)
    c["obs_gamma"][:2] = run.gamma
    c["obs_coupling"] = 1.0 if run.coupling else 0.0
    c["null_damping"][:5] = NULL_DAMPING
    c["null_stiffness"][:5] = NULL_STIFFNESS
    c["posture"][:5] = q0
    c["effort"][:] = np.inf
    n_rows = n_ctrl // 10 + 1
    tables = (true.info, true.bodies, true.frames, work_array(true))
    tables += (model.info, model.bodies, model.frames, work_array(model))
    _, noise = np.random.SeedSequence(seed).spawn(2)

    def once() -> tuple[int, Any, Any]:
        log = np.zeros(n_rows, SK.LOG)
        out = np.zeros(1, SK.OUT)
        status = SK.run(*tables, C, np.zeros(1, SK.WORK), seed_state(noise), log, out, np.zeros(1, np.int64))
        return int(status), out[0], log[: int(out[0]["rows"])]

    return once, n_ctrl


def _ctrl(controller: str) -> int:
    from uvms.controllers import REGISTRY

    return int(REGISTRY[controller].index)


def _gain_mode(name: str) -> int:
    from uvms.observers.spatial import GAIN_MODES

    return int(GAIN_MODES[name])
