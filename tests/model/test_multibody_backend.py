"""The planar backend (the paper's closed forms) gives the general core's outputs, function by function.

The closed loop calls a model through :func:`uvms.model.multibody.backend.forward_dynamics` and
:func:`~uvms.model.multibody.backend.task_space` (and the core's ``frame_pose`` after them); with
the planar backend on, every output they write must be the core's with it off, to 1e-10 relative,
at random states, with and without a current: for ``paper-planar``, the asymmetric parameters of
``tests/conftest.py`` and a perturbed controller's model of each.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from tests.conftest import asymmetric_params
from uvms import UVMSParams
from uvms.model.multibody import algorithms as A
from uvms.model.multibody import backend as B
from uvms.model.multibody.tables import Tables, compile_spec, work_array
from uvms.model.plant import pack
from uvms.models import ModelSpec, Water, from_planar_params, preset
from uvms.scenario.general import perturbed_spec


def rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / max(1e-300, float(np.abs(b).max())))


def specs() -> dict[str, ModelSpec]:
    asym = from_planar_params(asymmetric_params())
    return {
        "paper-planar": preset("paper-planar"),
        "asymmetric": asym,
        "paper-perturbed": perturbed_spec(preset("paper-planar"), 0.4, np.random.default_rng(7)),
        "asymmetric-under": perturbed_spec(asym, 0.3, np.random.default_rng(8), "under"),
    }


SPECS = specs()


def both(spec: ModelSpec) -> tuple[Tables, Tables]:
    on = compile_spec(spec)
    off = compile_spec(spec, backend="core")
    assert on.info[0]["backend"] == B.PLANAR
    assert off.info[0]["backend"] == B.CORE
    return on, off


def states(seed: int, n: int) -> list[tuple[np.ndarray, ...]]:
    """Random ``(q, v, τ, τ_ext, V_c)``; every other one without a current, the rest with a vertical part."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        q = np.concatenate([rng.uniform(-5, 5, 2), rng.uniform(-np.pi, np.pi, 3)])
        current = np.zeros(3) if k % 2 == 0 else rng.uniform(-0.6, 0.6, 3)
        out.append((q, rng.uniform(-2, 2, 5), rng.uniform(-80, 80, 5), rng.uniform(-5, 5, 5), current))
    return out


@pytest.mark.parametrize("params", [UVMSParams.default(), asymmetric_params()], ids=["default", "asymmetric"])
def test_the_record_is_the_inverse_of_from_planar_params(params: UVMSParams) -> None:
    spec = from_planar_params(params)
    record, tip, why = B.planar_record(spec)
    assert record is not None, why
    assert why == ""
    assert spec.frame_names()[tip] == "end_effector"
    expected = pack(params)
    for name in expected.dtype.names or ():
        # the drag factor: ½ ρ C_d (2 r) here, ρ C_d r in pack (the same to rounding)
        assert record[name] == pytest.approx(expected[name], rel=1e-15, abs=0.0), name


def test_a_perturbed_spec_keeps_the_record_form_with_its_own_numbers() -> None:
    spec = preset("paper-planar")
    model = SPECS["paper-perturbed"]
    a, _, _ = B.planar_record(spec)
    b, _, why = B.planar_record(model)
    assert a is not None
    assert b is not None, why
    assert b["mass"] == model.bodies[0].mass != a["mass"]
    assert b["inertia2"] == model.bodies[2].inertia.izz != a["inertia2"]
    assert b["length1"] == a["length1"]  # the geometry stays exact


def _moved_joint(spec: ModelSpec, k: int, **changes: object) -> ModelSpec:
    bodies = list(spec.bodies)
    joint = bodies[k].joint
    assert joint is not None
    bodies[k] = replace(bodies[k], joint=replace(joint, **changes))
    return replace(spec, bodies=tuple(bodies))


def test_the_backend_is_off_for_anything_else() -> None:
    paper = preset("paper-planar")
    tilted = replace(paper.bodies[1], com=(0.5, 0.01, 0.0))
    damped = replace(paper.bodies[2], linear_damping=(0.0, 3.0, 0.0, 0.0, 0.0, 0.0))
    cases = {
        "base is 'free'": preset("bluerov2-heavy-alpha"),
        "drag_points = 4": replace(paper, water=Water(density=1000.0, drag_points=4)),
        "'link1': not a link": replace(paper, bodies=(paper.bodies[0], tilted, paper.bodies[2])),
        "'link2': not a link": replace(paper, bodies=(*paper.bodies[:2], damped)),
        "'link2': its joint is not at the end": _moved_joint(paper, 2, xyz=(0.9, 0.0, 0.0)),
    }
    for reason, spec in cases.items():
        record, tip, why = B.planar_record(spec)
        assert record is None
        assert tip == -1
        assert reason in why, (reason, why)
        assert compile_spec(spec).info[0]["backend"] == B.CORE
        with pytest.raises(ValueError, match=r"backend = 'planar'.*not the paper's planar plant"):
            compile_spec(spec, backend="planar")
    with pytest.raises(ValueError, match=r"backend = 'fast': must be one of auto, core, planar"):
        compile_spec(paper, backend="fast")


def test_thrusters_do_not_change_the_plant() -> None:
    """``paper-planar-thrusters`` has the paper's bodies: the backend is on for it too."""
    spec = preset("paper-planar-thrusters")
    assert compile_spec(spec).info[0]["backend"] == B.PLANAR
    a, _, _ = B.planar_record(spec)
    b, _, _ = B.planar_record(preset("paper-planar"))
    assert a is not None
    assert b is not None
    assert a.tobytes() == b.tobytes()


def _frame_poses(t: Tables, work: np.ndarray) -> np.ndarray:
    out = []
    for f in range(len(t.frames)):
        R = np.empty((3, 3))
        p = np.empty(3)
        A.frame_pose(t.bodies, t.frames, work, f, R, p)
        out.append(np.concatenate([R.ravel(), p]))
    return np.array(out)


@pytest.mark.parametrize("name", list(SPECS))
def test_forward_dynamics_equals_the_core(name: str) -> None:
    on, off = both(SPECS[name])
    w_on, w_off = work_array(on), work_array(off)
    M = np.zeros((6, 6))
    for q, v, tau, tau_ext, current in states(11, 30):
        a_on, a_off = np.full(5, np.nan), np.full(5, np.nan)
        assert B.forward_dynamics(on.info, on.bodies, w_on, q, v, tau, tau_ext, current, a_on, M)
        assert B.forward_dynamics(off.info, off.bodies, w_off, q, v, tau, tau_ext, current, a_off, M)
        assert rel(a_on, a_off) < 1e-10
        # the poses it leaves in the work array: every frame's pose, as after the core
        assert np.abs(_frame_poses(on, w_on) - _frame_poses(off, w_off)).max() < 1e-12


def _task_space(
    t: Tables, work: np.ndarray, q: np.ndarray, v: np.ndarray, current: np.ndarray, f: int
) -> tuple:
    rows = np.array([0, 1])
    nv, m = 5, 2
    out = {
        "Lam": np.full((m, m), np.nan),
        "N_mu": np.full(m, np.nan),
        "J": np.full((m, nv), np.nan),
        "J_bar": np.full((nv, m), np.nan),
        "P_N": np.full((nv, nv), np.nan),
        "M": np.full((6, 6), np.nan),
        "Y": np.full((nv, 6), np.nan),
        "Aw": np.full((6, 6), np.nan),
        "n": np.full(nv, np.nan),
        "J6": np.full((6, nv), np.nan),
        "jdv": np.full(6, np.nan),
    }
    ok = B.task_space(t.info, t.bodies, t.frames, work, q, v, current, f, rows, *out.values())
    out["M"] = np.tril(out["M"][:nv, :nv])  # the Cholesky factor L of M = L Lᵀ
    out["Y"] = out["Y"][:, :m]  # Y = M⁻¹ Jᵀ
    del out["Aw"]  # work only
    return ok, out


@pytest.mark.parametrize("name", list(SPECS))
def test_task_space_equals_the_core(name: str) -> None:
    on, off = both(SPECS[name])
    tip = on.frame_index["end_effector"]
    assert on.info[0]["planar_tip"] == tip
    w_on, w_off = work_array(on), work_array(off)
    for q, v, _, _, current in states(12, 20):
        ok_on, got = _task_space(on, w_on, q, v, current, tip)
        ok_off, want = _task_space(off, w_off, q, v, current, tip)
        assert ok_on
        assert ok_off
        for key in want:
            assert rel(got[key], want[key]) < 1e-10, key
        assert np.abs(_frame_poses(on, w_on) - _frame_poses(off, w_off)).max() < 1e-12


def test_task_space_of_another_frame_is_the_cores() -> None:
    """The closed forms serve the paper's end-effector only: link 2's own frame goes to the core."""
    on, off = both(SPECS["asymmetric"])
    f = on.frame_index["link2"]
    w_on, w_off = work_array(on), work_array(off)
    for q, v, _, _, current in states(13, 4):
        ok_on, got = _task_space(on, w_on, q, v, current, f)
        ok_off, want = _task_space(off, w_off, q, v, current, f)
        assert ok_on == ok_off
        for key in want:
            np.testing.assert_array_equal(got[key], want[key], err_msg=key)


def test_a_singular_plant_is_refused() -> None:
    """A record with no inertia at all has a singular mass matrix: both functions return ``False``."""
    on = compile_spec(preset("paper-planar"))
    info = on.info.copy()
    kept = ("length1", "length2", "base_x", "base_y", "com1", "com2", "drag_points")
    for name in info.dtype["planar"].names or ():
        if name not in kept:
            info[0]["planar"][name] = 0
    info.setflags(write=False)  # read-only as compiled tables are: no other compilation of the functions
    q, v, tau, tau_ext, current = states(14, 1)[0]
    work = work_array(on)
    assert not B.forward_dynamics(
        info, on.bodies, work, q, v, tau, tau_ext, current, np.zeros(5), np.zeros((6, 6))
    )
    singular = Tables(info, on.bodies, on.frames, on.frame_index)
    ok, _ = _task_space(singular, work, q, v, current, on.frame_index["end_effector"])
    assert not ok
