"""The closed loop's fast paths give the slow paths' numbers bit for bit, not close.

- The RK4 step on the planar backend (:func:`uvms.simulation.kernel.rk4_step` through
  ``_rk4_planar``: the planar kernel's step on values) against the general step on the same
  backend (:func:`~uvms.simulation.kernel.rk4_general`: arrays, a call per stage), at
  random states, inputs and currents, step after step; and the general step taken when a stage
  meets a singular mass matrix.
- The outward pass with :data:`~uvms.model.multibody.algorithms.MOTION_ONLY` (the closed loop's
  measurement of the true end-effector acceleration for ``τ_dis``) against the full pass: the same
  velocities and accelerations, and the same ``[p̈; ω̇]`` of a frame.
- The closed loop, whose helpers borrow their arrays (no reference counts): it allocates nothing per
  step and frees all it allocates.

Each fast path is shown to have run (the rows it does not write keep a NaN sentinel), so that the
comparison is not of the slow path with itself.
"""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pytest

from tests.conftest import asymmetric_params
from uvms.model.multibody import algorithms as A
from uvms.model.multibody import backend as B
from uvms.model.multibody.tables import Tables, compile_spec, work_array
from uvms.models import from_planar_params, preset
from uvms.simulation import kernel as SK


def planar_models() -> dict[str, Tables]:
    models = {"paper-planar": compile_spec(preset("paper-planar"))}
    models["asymmetric"] = compile_spec(from_planar_params(asymmetric_params()))
    for tb in models.values():
        assert tb.info[0]["backend"] == B.PLANAR
    return models


def _step(step, tb: Tables, q, v, tau, tau_ext, current, dt):  # type: ignore[no-untyped-def]
    """One call of ``step`` (rk4_step or rk4_general): ``(ok, q_next, v_next, S, R, p)``; S starts NaN."""
    f = tb.frame_index["end_effector"]
    qn, vn = np.full(5, np.nan), np.full(5, np.nan)
    S = np.full((SK.STEP_ROWS, 6), np.nan)
    R, p = np.full((3, 3), np.nan), np.full(3, np.nan)
    ok = step(tb.info, tb.bodies, tb.frames, work_array(tb), q, v, tau, tau_ext, current, dt, qn, vn, S,
              np.empty((6, 6)), f, R, p)  # fmt: skip
    return bool(ok), qn, vn, S, R, p


@pytest.mark.parametrize("name", ["paper-planar", "asymmetric"])
def test_the_planar_rk4_path_is_the_general_step_bit_for_bit(name: str) -> None:
    tb = planar_models()[name]
    rng = np.random.default_rng(11)
    q = np.array([0.3, -0.2, 0.4, 0.7, -1.1])
    v = np.array([0.2, -0.1, 0.3, 0.5, -0.4])
    for k in range(300):
        tau = rng.normal(0.0, 20.0, 5)
        tau_ext = rng.normal(0.0, 5.0, 5)
        current = np.array([*rng.normal(0.0, 0.3, 2), 0.0]) if k % 2 else np.zeros(3)
        dt = (1e-3, 1e-2)[k % 2]
        fast = _step(SK.rk4_step, tb, q, v, tau, tau_ext, current, dt)
        slow = _step(SK.rk4_general, tb, q, v, tau, tau_ext, current, dt)
        assert fast[0]
        assert slow[0]
        assert np.isnan(fast[3][1:]).all()  # the fast path ran: only S[0] written
        assert not np.isnan(slow[3][:8, :5]).any()
        for a, b, what in zip(fast[1:], slow[1:], ("q_next", "v_next", "S", "R", "p"), strict=True):
            if what == "S":
                a, b = a[0, :5], b[0, :5]  # v̇(q, v)
            np.testing.assert_array_equal(a, b, err_msg=f"{what}, step {k}")
        q, v = fast[1], fast[2]  # on along the trajectory, and now and then a random state
        if k % 50 == 49:
            q = rng.normal(0.0, 1.0, 5)
            v = rng.normal(0.0, 0.5, 5)
    assert np.isfinite(q).all()
    assert np.abs(v).max() > 0.0


def test_a_singular_planar_model_takes_the_general_step() -> None:
    tb = planar_models()["paper-planar"]
    info = tb.info.copy()
    info[0]["planar"]["mass"] = -1e3  # M[0, 0] < 0: the first stage's Cholesky factorisation fails
    info.setflags(write=False)  # read-only as compiled tables are: no other compilation of the steps
    bad = replace(tb, info=info)
    q = np.array([0.3, -0.2, 0.4, 0.7, -1.1])
    v = np.array([0.2, -0.1, 0.3, 0.5, -0.4])
    args = (q, v, np.ones(5), np.zeros(5), np.zeros(3), 1e-3)
    fast = _step(SK.rk4_step, bad, *args)
    slow = _step(SK.rk4_general, bad, *args)
    assert not fast[0]
    assert not slow[0]
    assert not np.isnan(fast[3][:8, :5]).all()  # the general step ran: its stage rows written
    for a, b in zip(fast[1:], slow[1:], strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("name", ["paper-planar", "bluerov2-heavy-alpha"])
def test_the_outward_pass_of_the_motion_alone_gives_the_same_motion(name: str) -> None:
    tb = compile_spec(preset(name), "core")
    i0 = tb.info[0]
    nq, nv, nb = int(i0["nq"]), int(i0["nv"]), int(i0["nb"])
    rng = np.random.default_rng(5)
    f = len(tb.frames) - 1
    for _ in range(20):
        q = rng.normal(0.0, 1.0, nq)
        if i0["base"] == A.FREE:
            q[3:7] /= np.linalg.norm(q[3:7])
        v, vdot = rng.normal(0.0, 1.0, nv), rng.normal(0.0, 1.0, nv)
        current = rng.normal(0.0, 0.3, 3)
        full, motion = work_array(tb), work_array(tb)
        motion["pb"] = np.nan
        motion["f"] = np.nan
        A.kinematics(tb.info, tb.bodies, full, q)
        A.kinematics(tb.info, tb.bodies, motion, q)
        A.outward(tb.info, tb.bodies, full, v, vdot, current, 1)
        A.outward(tb.info, tb.bodies, motion, v, vdot, current, 1 | A.MOTION_ONLY)
        assert np.isnan(motion["f"]).all()  # the forces left out
        assert not np.isnan(full["f"]).any()
        for field in ("v", "a", "c"):
            np.testing.assert_array_equal(motion[field], full[field], err_msg=field)
        a_full, a_motion = np.empty(6), np.empty(6)
        A.frame_bias_acceleration(tb.bodies, tb.frames, full, f, a_full)
        A.frame_bias_acceleration(tb.bodies, tb.frames, motion, f, a_motion)
        np.testing.assert_array_equal(a_motion, a_full)
    assert nb >= 3


def test_the_closed_loop_allocates_nothing_per_step_and_frees_all_it_allocates() -> None:
    """The kernel's helpers compiled without reference counting (``uvms._jit.jit_borrowed``) only borrow.

    Numba's runtime counts its allocations: a run of the paper's loop through the general kernel
    allocates its work arrays once, whatever its length (nothing per step), and frees every one of
    them and every array handed in from Python by the end of the call. A helper that kept or
    returned an array it had not counted would leave one unfreed or free one twice.
    """
    from numba.core.runtime import _nrt_python, rtsys

    from uvms.controllers.base import GainWarning
    from uvms.scenario import planar_paper
    from uvms.simulation.closed_loop import resolve
    from uvms.simulation.general import pack_general, run_kernel
    from uvms.simulation.one_loop import general_run_of

    counts = []
    for duration in (0.05, 0.2):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GainWarning)  # the paper's own gains, γ <= p/q
            run = resolve(planar_paper(duration=duration), "nftsmc+do", seed=0)
        C, true, model = pack_general(general_run_of(run))
        log = np.zeros(int(C[0]["n_ctrl"]) // int(C[0]["log_every"]) + 1, SK.LOG)
        out = np.zeros(1, SK.OUT)
        assert run_kernel(C, true, model, 0, log, out) == 0  # compiled before counting
        was_on = _nrt_python.memsys_stats_enabled()
        _nrt_python.memsys_enable_stats()
        try:
            before = rtsys.get_allocation_stats()
            assert run_kernel(C, true, model, 0, log, out) == 0
            after = rtsys.get_allocation_stats()
        finally:
            if not was_on:
                _nrt_python.memsys_disable_stats()
        made = after.alloc - before.alloc
        assert made > 0  # the counters see the kernel's work arrays
        assert after.free - before.free == made
        assert after.mi_free - before.mi_free == after.mi_alloc - before.mi_alloc
        counts.append(made)
    assert counts[0] == counts[1]  # 50 and 200 steps: the same allocations
