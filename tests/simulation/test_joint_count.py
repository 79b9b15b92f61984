"""Any number of joints in the spatial run (issue 24): 1, 2, 4, 6 and 7-joint arms, and the rexrov.

The arms are generated: ``bluerov2-heavy``'s vehicle and thrusters carrying a chain of ``n``
small neutrally buoyant links, pitch and yaw joints in turn, the last (for n >= 2) a roll about the
tool axis with the end-effector on it, and a prismatic joint in the 7-joint arm. The per-joint
settings must take one number or ``n``; the defaults must come from the machine (the servo on the
joints the position task does not move, by the rule on their own inertia; the rated speeds); a
list of another length is refused in one line naming the field, the value and the lengths allowed.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest

import uvms
from uvms.config import ConfigError
from uvms.config.spatial import default_spatial_config, spatial_from_dict, spatial_to_dict
from uvms.controllers import GainWarning
from uvms.errors import SimulationDiverged
from uvms.fields import NON_NEGATIVE, Invalid, PerJoint
from uvms.models import preset, to_toml
from uvms.models.spec import Body, Frame, Inertia, Joint
from uvms.scenario import spatial
from uvms.scenario.general import JOINT_SERVO_BANDWIDTH, JOINT_SERVO_GAINS, SERVO_REACH, SensorNoise
from uvms.simulation.general import StepWarning, pack_general, resolve_general, simulate_general

LINK = 0.12
"""Length of each generated link [m]."""
COUNTS = (1, 2, 4, 6, 7)
QUIET = {
    "current_speed": 0.0,
    "disturbance": (0.0,) * 6,
    "joint_disturbance": 0.0,
    "noise": SensorNoise.off(),
}


@pytest.fixture(autouse=True)
def _no_gain_warning() -> None:
    warnings.simplefilter("ignore", GainWarning)


def _axes(n: int) -> list[tuple[str, tuple[float, float, float]]]:
    """``(type, axis)`` per joint: pitch and yaw in turn, the last a roll about the tool axis."""
    out = [("revolute", (0.0, 1.0, 0.0) if i % 2 == 0 else (0.0, 0.0, 1.0)) for i in range(n)]
    if n >= 2:
        out[-1] = ("revolute", (1.0, 0.0, 0.0))
    if n == 7:
        out[3] = ("prismatic", (1.0, 0.0, 0.0))
    return out


def arm_model(n: int) -> uvms.models.ModelSpec:
    """``bluerov2-heavy`` with an ``n``-joint arm under its front; its tip frame ``end_effector``."""
    rov = preset("bluerov2-heavy")
    rho = rov.water.density
    bodies = [rov.bodies[0]]
    parent = rov.bodies[0].name
    m, r = 0.3, 0.02
    inertia = Inertia(0.5 * m * r * r, m * (3 * r * r + LINK**2) / 12, m * (3 * r * r + LINK**2) / 12)
    for i, (kind, axis) in enumerate(_axes(n)):
        xyz = (0.2, 0.0, 0.15) if i == 0 else (LINK, 0.0, 0.0)
        joint = Joint(type=kind, axis=axis, xyz=xyz, friction=0.02, effort=5.0, velocity=1.0)  # type: ignore[arg-type]
        name = f"link{i + 1}"
        bodies.append(
            Body(
                name=name,
                mass=m,
                inertia=inertia,
                com=(LINK / 2, 0.0, 0.0),
                parent=parent,
                joint=joint,
                added_mass=(0.1 * m, 0.5 * m, 0.5 * m, 0.0, 1e-5, 1e-5),
                linear_damping=(0.05, 0.5, 0.5, 0.0, 0.005, 0.005),
                volume=m / rho,
                cob=(LINK / 2, 0.0, 0.0),
            )
        )
        parent = name
    frame = Frame(name="end_effector", body=parent, xyz=(LINK, 0.0, 0.0))
    return dataclasses.replace(rov, name=f"arm{n}", bodies=tuple(bodies), frames=(frame,))


@pytest.fixture(scope="module")
def models(tmp_path_factory: pytest.TempPathFactory) -> dict[int, Path]:
    """A model file per joint count."""
    folder = tmp_path_factory.mktemp("arms")
    out = {}
    for n in COUNTS:
        path = folder / f"arm{n}.toml"
        path.write_text(to_toml(arm_model(n)), encoding="utf-8")
        out[n] = path
    return out


def _oracle_servo(model: Path, posture: np.ndarray, w: float) -> tuple[np.ndarray, np.ndarray]:
    """The rule, from Multibody directly: ``(J = M_jj, reach = |J_p column|)`` per joint at the posture."""
    body = uvms.Multibody(uvms.models.load_file(model))
    n = len(posture)
    q = body.neutral()
    q[7:] = posture
    M = body.mass_matrix(q)
    Jp = body.frame_jacobian(q, "end_effector")[:3, 6:]
    assert Jp.shape[1] == n
    return np.diag(M)[6:], np.linalg.norm(Jp, axis=0)


@pytest.mark.parametrize("n", COUNTS)
def test_an_arm_of_n_joints_takes_its_own_defaults_and_runs_closed_loop(
    models: dict[int, Path], n: int
) -> None:
    """Defaults from the machine, the servo on the roll joint alone, and a closed-loop run that tracks.

    The run is in still water with exact sensors, no disturbance and the 20 % model error: the
    generated arms are not tuned for the scenario's current (docs/spatial.md gives their runs in it).
    """
    sc = spatial(model=str(models[n]), duration=6.0, **QUIET)
    posture = sc.joint_posture()
    assert posture.shape == (n,)
    assert not posture.any()  # not a preset: the model's zero
    kp, kd, ki = sc.servo_gains()
    assert sc.joint_servo_bandwidth is None  # left out: the documented default, as old files have it
    w = JOINT_SERVO_BANDWIDTH
    J, reach = _oracle_servo(models[n], posture, w)
    outside = reach < SERVO_REACH
    assert outside.tolist() == [i == n - 1 and n >= 2 for i in range(n)]  # the tool roll alone
    for gain, rule in ((kp, 3 * J * w**2), (kd, 3 * J * w), (ki, J * w**3)):
        assert gain.shape == (n,)
        assert np.all(gain[~outside] == 0.0)
        assert gain[outside] == pytest.approx(rule[outside], rel=5e-3)  # three significant figures
    C = pack_general(resolve_general(sc, "nftsmc+do"))[0][0]
    nv = 6 + n
    assert int(C["nv"]) == nv
    assert C["joint_kp"][6:nv].tolist() == kp.tolist()
    assert C["inv_speed"][6:nv].tolist() == [1.0] * n  # the rated speeds are the model's
    assert C["effort"][6:nv].tolist() == [5.0] * n
    r = simulate_general(sc, "nftsmc+do", seed=0)
    assert r.completed
    assert r.q_end.shape == (7 + n,)
    # the 0.1 m helix tracked: 0.1-2 mm with two joints or more; the one pitch joint moves the tip in
    # z alone, so x and y are the vehicle's (Λ about its 13 kg, where K = 2 m/s² is thin): 8 cm
    assert r.metrics.rms < (0.1 if n == 1 else 0.01), r.metrics
    assert r.metrics.fastest_joint in {f"link{i + 1}" for i in range(n)}


def test_one_number_is_every_joint_s_and_a_list_is_one_per_joint(models: dict[int, Path]) -> None:
    n = 6
    sc = spatial(
        model=str(models[n]),
        posture=0.1,
        joint_damping=[1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        joint_stiffness=[7.0],
        joint_disturbance=0.01,
        joint_kp=0.5,
        joint_kd=[0.0, 0.1, 0.0, 0.1, 0.0, 0.1],
        joint_ki=0.0,
    )
    C = pack_general(resolve_general(sc, "ctc"))[0][0]
    nv = 6 + n
    assert C["q0"][7 : 7 + n].tolist() == [0.1] * n
    assert C["posture"][7 : 7 + n].tolist() == [0.1] * n
    assert C["null_damping"][6:nv].tolist() == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    assert C["null_stiffness"][6:nv].tolist() == [7.0] * n
    assert C["tau_ext"][6:nv].tolist() == [0.01] * n
    assert C["joint_kp"][6:nv].tolist() == [0.5] * n
    assert C["joint_kd"][6:nv].tolist() == [0.0, 0.1, 0.0, 0.1, 0.0, 0.1]
    assert C["joint_ki"][6:nv].tolist() == [0.0] * n
    # a gain given alone keeps the other two derived
    derived = spatial(model=str(models[n])).servo_gains()
    kp, kd, ki = spatial(model=str(models[n]), joint_kp=0.0).servo_gains()
    assert not kp.any()
    assert kd.tolist() == derived[1].tolist()
    assert ki.tolist() == derived[2].tolist()


@pytest.mark.parametrize(
    "name",
    ["posture", "joint_kp", "joint_kd", "joint_ki", "joint_damping", "joint_stiffness", "joint_disturbance"],
)
def test_a_per_joint_list_of_the_wrong_length_is_one_line_naming_field_value_and_lengths(
    models: dict[int, Path], name: str
) -> None:
    with pytest.raises(Invalid) as info:
        spatial(model=str(models[2]), **{name: [0.0, 0.0, 0.0]})
    text = str(info.value)
    assert len(text.splitlines()) == 1, text
    assert text == (
        f"GeneralScenario.{name} = [0.0, 0.0, 0.0]: must be one number (every joint) or a list of 1 or 2 "
        "(one per joint of 'arm2'); got 3"
    )


def test_a_file_gives_per_joint_settings_and_its_errors_name_the_key(models: dict[int, Path]) -> None:
    data = spatial_to_dict(default_spatial_config())
    data["scenario"].update(model=str(models[4]), posture=[0.1, 0.2, 0.3, 0.4], joint_kp=0.2)
    config = spatial_from_dict(data)
    assert config.scenario.joint_posture().tolist() == [0.1, 0.2, 0.3, 0.4]
    assert config.scenario.servo_gains()[0].tolist() == [0.2] * 4
    data["scenario"]["posture"] = [0.1, 0.2, 0.3, 0.4, 0.5]
    with pytest.raises(ConfigError) as info:
        spatial_from_dict(data, "f.toml")
    (line,) = str(info.value).splitlines()
    assert line.startswith("f.toml: scenario.posture = [0.1, 0.2, 0.3, 0.4, 0.5]: must be one number"), line
    assert "1 or 4" in line
    assert "got 5" in line


def test_the_alpha_keeps_its_posture_and_its_wrist_servo_and_nothing_of_it_goes_elsewhere(
    models: dict[int, Path],
) -> None:
    """The Alpha's defaults, derived from its model, are as they were; another 4-joint arm has its own."""
    alpha = spatial()
    assert alpha.joint_posture().tolist() == [0.0, -0.5, -0.5, 0.0]
    assert tuple(tuple(g.tolist()) for g in alpha.servo_gains()) == JOINT_SERVO_GAINS
    other = spatial(model=str(models[4]))
    assert not other.joint_posture().any()
    assert tuple(tuple(g.tolist()) for g in other.servo_gains()) != JOINT_SERVO_GAINS
    off = spatial(model=str(models[4]), joint_servo_bandwidth=5.0).servo_gains()[0]
    assert off[3] == pytest.approx(other.servo_gains()[0][3] / 16, rel=5e-3)  # K_p ∝ ω²


def test_the_rexrov_is_accepted_with_its_six_joints() -> None:
    """The shipped 6-joint rexrov: six numbers or one, never a list of 4."""
    sc = spatial(model="rexrov")
    assert sc.joint_posture().shape == (6,)
    spatial(model="rexrov", posture=[0.0, 0.2, -0.2, 0.0, 0.3, 0.0], joint_kp=0.0)
    with pytest.raises(Invalid, match=r"posture = \[0.0, -0.5, -0.5, 0.0\]: .* 1 or 6 .* got 4"):
        spatial(model="rexrov", posture=(0.0, -0.5, -0.5, 0.0))
    quiet = spatial(model="rexrov", duration=0.5, dt=2e-4, noise=SensorNoise.off())
    with warnings.catch_warnings():
        warnings.simplefilter("error", StepWarning)
        assert simulate_general(quiet, "ctc", seed=0).completed


def test_a_step_too_long_for_a_joint_s_friction_is_said_before_the_run() -> None:
    """The rexrov's forearm roll: 300 N m s/rad on 0.043 kg m² is 7e3 1/s, beyond RK4 at 2 ms."""
    body = uvms.Multibody(preset("rexrov"))
    q = body.neutral()
    rate = 300.0 * np.linalg.inv(body.mass_matrix(q))[9, 9]  # joint 4 (forearm), at the zero posture
    assert 2.785 / 2e-3 < rate < 2.785 / 2e-4
    with pytest.warns(StepWarning, match=r"joint 'forearm' .* set dt <= 0\.0004 s") as record:
        pack_general(resolve_general(spatial(model="rexrov"), "ctc"))
    assert len(record) == 1  # the other joints are slower
    with pytest.raises(SimulationDiverged) as info, pytest.warns(StepWarning):  # and it does, at once
        simulate_general(spatial(model="rexrov", duration=0.1), "ctc", seed=0)
    assert info.value.result.t_end < 0.01


def test_the_per_joint_shape_takes_one_number_or_a_list_and_names_a_bad_item() -> None:
    shape = PerJoint(NON_NEGATIVE)
    assert shape.check(2) == 2.0
    assert shape.check([1, 2.5, 0]) == (1.0, 2.5, 0.0)
    assert shape.check(np.array([0.5])) == (0.5,)
    for bad in ([], "1.0", True, {"a": 1.0}):
        with pytest.raises(Invalid, match="must be a finite number >= 0, or a list of one per joint"):
            shape.check(bad)
    with pytest.raises(Invalid) as info:
        shape.check([0.0, -1.0])
    (problem,) = info.value.problems
    assert problem.path == (1,)
    assert "must be greater than or equal to 0" in problem.rule


def test_the_command_line_says_the_step_warning_before_the_divergence(tmp_path: Path) -> None:
    """``uvms simulate`` on the rexrov at the default 2 ms: one warning line, then the divergence, exit 1."""
    from typer.testing import CliRunner

    from uvms.cli import app
    from uvms.config.toml import dumps

    data = spatial_to_dict(default_spatial_config())
    data["scenario"].update(model="rexrov", duration=0.1)
    path = tmp_path / "rex.toml"
    path.write_text(dumps(data), encoding="utf-8")
    result = CliRunner().invoke(
        app, ["simulate", "--scenario", str(path), "--controller", "ctc", "--observer", "none"]
    )
    assert result.exit_code == 1, result.output
    text = " ".join(result.stderr.split())  # the console wraps at its width
    warning = text.index("warning: model 'rexrov': joint 'forearm' (friction 300 N m s/rad")
    assert text.count("warning:") == 1, text
    assert "set dt <= 0.0004 s" in text[warning:]
    assert warning < text.index("error: ctc: simulation diverged at t = 0.002 s"), text
