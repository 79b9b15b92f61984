"""The reaching condition checked before a spatial run: ``K_a`` against the disturbances' ``J M⁻¹ τ_dis``."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import uvms
from uvms.controllers import GainWarning
from uvms.model.multibody.system import TASK_ROWS
from uvms.model.multibody.tables import compile_spec
from uvms.scenario import spatial
from uvms.simulation.general import (
    disturbance_acceleration,
    initial_state,
    pack_general,
    resolve_general,
)


def _reaching(run: object) -> list[str]:
    """The reaching-condition warnings that packing ``run`` gives (the others are the gains')."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", GainWarning)
        pack_general(run)  # type: ignore[arg-type]
    return [str(w.message) for w in caught if "cannot be reached" in str(w.message)]


def _run(label: str, **kw: object) -> object:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return resolve_general(spatial(**kw.pop("scenario", {})), label, **kw)  # type: ignore[arg-type]


@pytest.mark.parametrize("m", [3, 6])
def test_disturbance_acceleration_is_forward_dynamics_difference(m: int) -> None:
    """``Λ⁻¹ J̄ᵀ τ_dis`` from the task space equals ``J (v̇(τ_dis) − v̇(0))`` by the forward dynamics."""
    sc = spatial(task_dim=m)
    spec = sc.spec()
    tables = compile_spec(spec)
    q0, v0 = initial_state(sc, tables)
    body = uvms.Multibody(spec)
    tau = np.concatenate([sc.disturbance, np.full(body.nv - 6, sc.joint_disturbance)])
    dv = body.forward_dynamics(q0, v0, tau) - body.forward_dynamics(q0, v0, np.zeros(body.nv))
    J = body.frame_jacobian(q0, sc.end_effector)[list(TASK_ROWS[m])]
    a = disturbance_acceleration(sc, spec, q0)
    np.testing.assert_allclose(a, J @ dv, rtol=1e-9, atol=1e-12)
    assert np.all(a != 0.0)


def test_pose_task_warns_on_the_wrist_row() -> None:
    """The Alpha's wrist (8.7e-5 kg m²) under 0.05 N m: about 575 rad/s² on ω_z, far above K = 2."""
    msgs = _reaching(_run("nftsmc", scenario={"task_dim": 6}))
    assert len(msgs) == 1
    assert "task row ω_z is 2 rad/s²" in msgs[0]
    assert "below the 575 rad/s²" in msgs[0]
    with_observer = _reaching(_run("nftsmc+do", scenario={"task_dim": 6}))
    assert len(with_observer) == 1
    assert "until the observer's estimate covers it" in with_observer[0]


def test_no_warning_where_the_gain_reaches() -> None:
    """The position task's rows need about 1 m/s² (K = 4); a K above 575 on ω_z silences the pose task."""
    for label in ("csmc", "ntsmc", "nftsmc", "nftsmc+do"):
        assert _reaching(_run(label)) == []
    high = _run("nftsmc", scenario={"task_dim": 6}, orientation_gains={"K": (2.0, 2.0, 600.0)})
    assert _reaching(high) == []
    low = _run("nftsmc", scenario={"task_dim": 6}, orientation_gains={"K": (2.0, 2.0, 570.0)})
    assert len(_reaching(low)) == 1
    quiet = _run("nftsmc", scenario={"task_dim": 6, "joint_disturbance": 0.0})
    assert _reaching(quiet) == []


def test_a_controller_without_a_switching_gain_is_not_checked() -> None:
    """CTC has no K (a PD on the task error); the condition is the sliding mode's."""
    assert _reaching(_run("ctc", scenario={"task_dim": 6})) == []
