"""paper-planar through the general core gives today's planar model's numbers to 1e-10."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import asymmetric_params
from uvms import PlanarUVMS, UVMSParams
from uvms.model.multibody import Multibody
from uvms.models import from_planar_params, preset

ROOT = Path(__file__).resolve().parents[2]


def reference_file() -> Path | None:
    """``shared/reference/paper-planar-dynamics.json``: ``$UVMS_SHARED``, or ``shared/`` beside the clone."""
    candidates = [Path(os.environ["UVMS_SHARED"])] if "UVMS_SHARED" in os.environ else []
    candidates += [ROOT.parent / "shared", ROOT.parent.parent / "shared"]
    for folder in candidates:
        path = folder / "reference" / "paper-planar-dynamics.json"
        if path.is_file():
            return path
    return None


def rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / max(1e-300, float(np.abs(b).max())))


@pytest.mark.parametrize("params", [UVMSParams.default(), asymmetric_params()], ids=["default", "asymmetric"])
def test_matches_the_live_planar_model(params: UVMSParams) -> None:
    planar = PlanarUVMS(params)
    assert planar.spec == from_planar_params(params)
    mb = planar.multibody  # the general core's view of the same plant
    assert mb.nq == mb.nv == 5
    rng = np.random.default_rng(42)
    for _ in range(40):
        q = rng.uniform(-3.0, 3.0, 5)
        dq = rng.uniform(-1.5, 1.5, 5)
        tau = rng.uniform(-80.0, 80.0, 5)
        current = rng.uniform(-0.6, 0.6, 2)
        tau_ext = rng.uniform(-5.0, 5.0, 5)
        assert rel(mb.mass_matrix(q), planar.mass_matrix(q)) < 1e-10
        assert rel(mb.bias_forces(q, dq, current), planar.bias_forces(q, dq, current)) < 1e-10
        assert rel(mb.damping_forces(q, dq, current), planar.damping_forces(q, dq, current)) < 1e-10
        got = mb.forward_dynamics(q, dq, tau, current, tau_ext)
        assert rel(got, planar.forward_dynamics(q, dq, tau, current, tau_ext)) < 1e-10
        assert rel(mb.frame_position(q, "end_effector")[:2], planar.end_effector(q)) < 1e-12
        assert rel(mb.frame_jacobian(q, "end_effector")[:2], planar.jacobian(q)) < 1e-12
        assert (
            rel(mb.frame_jacobian_dot_v(q, dq, "end_effector")[:2], planar.jacobian_dot_qdot(q, dq)) < 1e-10
        )
        assert rel(mb.kinetic_energy(q, dq), planar.kinetic_energy(q, dq)) < 1e-12  # type: ignore[arg-type]


def test_task_space_matches_the_planar_model() -> None:
    params = asymmetric_params()
    planar = PlanarUVMS(params)
    mb = Multibody(from_planar_params(params))
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, dq, current = rng.uniform(-2, 2, 5), rng.uniform(-1, 1, 5), rng.uniform(-0.5, 0.5, 2)
        a = planar.task_space(q, dq, current)
        b = mb.task_space(q, dq, "end_effector", m=2, current=current)
        for name in ("Lambda", "N_mu", "J", "J_bar", "null_projector"):
            assert rel(getattr(b, name), getattr(a, name)) < 1e-10, name


def test_matches_the_frozen_reference_numbers() -> None:
    path = reference_file()
    if path is None:
        pytest.skip(
            "shared/reference/paper-planar-dynamics.json not found beside the clone (set UVMS_SHARED)"
        )
    cases = json.loads(path.read_text(encoding="utf-8"))["cases"]
    mb = Multibody(preset("paper-planar"))
    assert len(cases) >= 40
    for c in cases:
        got = mb.forward_dynamics(c["q"], c["dq"], c["tau"], c["current"])
        assert rel(got, np.array(c["ddq"])) < 1e-10
        assert rel(mb.mass_matrix(c["q"]), np.array(c["M"])) < 1e-10
        assert rel(mb.frame_position(c["q"], "end_effector")[:2], np.array(c["ee"])) < 1e-12
