"""A controller in Python on the one loop (:class:`uvms.Simulator`, ``simulate(..., controller=obj)``).

The kernel cut into one call per control period is the kernel in one call: the plain-Python
``csmc`` of ``examples/python_csmc.py`` gives the compiled ``csmc``'s every metric (to 1e-9; in
fact bit for bit, its sums being in the compiled law's order) on the paper's scenario with noise
and on the spatial one. Bad commands and a raising controller stop the run in one line and keep
what was computed. Ctrl-C in the controller or in the compiled step keeps every period done; a
Python controller's run goes by its own name (``python:NAME``), never by the compiled label's.
"""

from __future__ import annotations

import importlib.util
import math
import signal
import time
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

import uvms
from uvms.comparison import Comparison
from uvms.errors import CommandError, SimulationInterrupted
from uvms.io import load_comparison, save_comparison, save_run
from uvms.scenario import paper, spatial

ROOT = Path(__file__).resolve().parents[2]


def example() -> ModuleType:
    spec = importlib.util.spec_from_file_location("python_csmc", ROOT / "examples" / "python_csmc.py")
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize(
    "scenario",
    [paper(noise="zero-mean", duration=2.0), spatial(duration=1.0)],
    ids=["paper", "spatial"],
)
def test_the_python_csmc_gives_the_compiled_csmcs_metrics(scenario: object) -> None:
    ex = example()
    compiled = uvms.simulate(scenario, "csmc", seed=1)
    python = uvms.simulate(scenario, "csmc", seed=1, controller=ex.PythonCSMC())
    worst, metric = ex.largest_difference(compiled, python)
    assert worst <= 1e-9, (worst, metric)
    assert python.completed
    assert python.t_end == compiled.t_end
    np.testing.assert_array_equal(python.log["e"], compiled.log["e"])  # and the log, row for row


def test_observations_are_named_and_shaped_and_a_generalized_command_is_applied_as_it_is() -> None:
    sim = uvms.Simulator(paper(noise="off", duration=0.01), 0, command="tau")
    ob = sim.reset()
    assert tuple(ob) == uvms.Simulator.observation_names
    m, nv = sim.m, sim.nv
    assert (m, nv) == (2, 5)
    assert ob["Lam"].shape == (m, m)
    assert ob["J"].shape == (m, nv)
    assert ob["P_N"].shape == (nv, nv)
    # P_N = I − Jᵀ J̄ᵀ annihilates Jᵀ (J J̄ = I), and e = μ_d − μ
    np.testing.assert_allclose(ob["J"] @ ob["Jbar"], np.eye(m), atol=1e-12)
    np.testing.assert_allclose(ob["P_N"] @ ob["J"].T, 0.0, atol=1e-12)
    np.testing.assert_array_equal(ob["e"], ob["mu_d"] - ob["mu"])
    tau = np.array([1.0, -2.0, 0.5, 0.25, -0.125])
    ob, done = sim.step(tau)
    assert float(ob["t"]) == pytest.approx(sim.control_period)
    assert not done
    assert sim.result().log["tau_cmd"][0, :nv].tolist() == tau.tolist()


@pytest.mark.parametrize("scenario", [paper(duration=0.05), spatial(duration=0.05)], ids=["paper", "spatial"])
def test_the_observed_restoring_forces_are_the_controller_models_at_the_measured_state(
    scenario: object,
) -> None:
    """``g`` is ĝ(q_m) of the controller's model: the true weight and buoyancy, at the measured state.

    The controller's model carries the parameter error in its inertia, added mass and damping, but
    the vehicle is weighed and trimmed (``simulation.spatial._trimmed``), so its restoring forces
    are the true model's: at every period, :meth:`uvms.Multibody.restoring_forces` of the
    scenario's machine at the observed ``q`` (sensor noise on, 20 % model error), on the planar
    backend's machine and on the core's.
    """
    sim = uvms.Simulator(scenario, 3)
    model = uvms.Multibody(sim.run.scenario.spec())
    ob, done, checked = sim.reset(), False, 0
    while not done:
        expected = model.restoring_forces(ob["q"])
        np.testing.assert_allclose(ob["g"], expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())
        checked += 1
        ob, done = sim.step(np.zeros(sim.m))
    assert checked >= 5
    if sim.run.scenario.task_dim == 2:  # the paper's machine moves in a horizontal plane: g = 0
        assert not np.any(expected)
    else:  # weight and buoyancy do not cancel on the arm: a real check
        assert np.abs(expected).max() > 1.0


@pytest.mark.parametrize(
    ("command", "words"),
    [
        (np.zeros(3), ["F_mu", "shape (2,)", "(3,)"]),
        (np.array([np.nan, 0.0]), ["F_mu", "nan", "finite"]),
        ({"F_mu": np.zeros(2), "s": [0.0, math.inf]}, ["command s", "inf", "finite"]),
        ({"F_mu": np.zeros(2), "gain": 1.0}, ["gain", "not an entry"]),
    ],
)
def test_a_bad_command_stops_the_run_in_one_line_and_keeps_its_result(
    command: object, words: list[str]
) -> None:
    sim = uvms.Simulator(paper(noise="off", duration=0.02), 0)
    ob = sim.reset()
    for _ in range(3):
        ob, _ = sim.step(np.array(ob["N_mu"]))
    with pytest.raises(CommandError) as info:
        sim.step(command)
    text = str(info.value)
    assert "\n" not in text
    assert "t = 0.003 s" in text
    assert "control period 3" in text
    assert all(w in text for w in words), text
    r = info.value.result
    assert r.status == "interrupted"
    assert r.t_end == pytest.approx(0.003)
    assert sim.done
    with pytest.raises(RuntimeError, match="over"):  # stopped: a good command does not go on
        sim.step(np.zeros(2))


class Raising:
    def reset(self, sim: uvms.Simulator) -> None:
        self.n = 0

    def __call__(self, ob: dict[str, np.ndarray]) -> np.ndarray:
        self.n += 1
        if self.n > 4:
            raise ZeroDivisionError("my controller's own error")
        return np.array(ob["N_mu"])


def test_a_raising_controller_gives_its_own_exception_with_the_time_and_the_partial_result() -> None:
    with pytest.raises(ZeroDivisionError) as info:
        uvms.simulate(paper(noise="off", duration=0.02), "csmc", controller=Raising())
    assert any("t = 0.004 s (control period 4)" in n for n in info.value.__notes__)
    r = info.value.result  # type: ignore[attr-defined]
    assert r.status == "interrupted"
    assert r.t_end == pytest.approx(0.004)


def test_a_controller_without_reset_and_a_step_before_reset_are_refused() -> None:
    with pytest.raises(ValueError, match=r"controller = .*reset"):
        uvms.simulate(paper(duration=0.01), "csmc", controller=lambda ob: ob["N_mu"])
    with pytest.raises(ValueError, match="command = 'torque'"):
        uvms.Simulator(paper(duration=0.01), 0, command="torque")
    with pytest.raises(RuntimeError, match="reset"):
        uvms.Simulator(paper(duration=0.01), 0).step(np.zeros(2))


SHORT = paper(noise="zero-mean", duration=0.03)  # 30 periods of 1 ms, a log row every 10 ms


def test_ctrl_c_in_a_python_controller_stops_at_once_and_keeps_the_periods_before_it() -> None:
    ex = example()

    class CtrlC(ex.PythonCSMC):  # type: ignore[name-defined,misc]
        def __call__(self, ob: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
            if float(ob["t"]) >= 0.0125:  # period 13: Ctrl-C, as the terminal sends it
                self.sent = time.perf_counter()
                signal.raise_signal(signal.SIGINT)
            return super().__call__(ob)  # type: ignore[no-any-return]

    compiled = uvms.simulate(SHORT, "csmc", seed=1)
    law = CtrlC()
    with pytest.raises(SimulationInterrupted) as info:
        uvms.simulate(SHORT, "csmc", seed=1, controller=law)
    assert time.perf_counter() - law.sent < 1.0
    r = info.value.result
    assert r.status == "interrupted"
    assert not r.completed
    assert r.t_end == pytest.approx(0.013) == info.value.time  # periods 0-12 done, 13 not applied
    before = compiled.t < 0.0125  # the log rows of the periods before 13, as the compiled csmc's
    assert before.sum() == 2
    np.testing.assert_array_equal(r.t, compiled.t[before])
    np.testing.assert_array_equal(r.log["e"], compiled.log["e"][before])


def test_ctrl_c_inside_the_compiled_step_loses_nothing_and_the_run_goes_on() -> None:
    ex = example()
    compiled = uvms.simulate(SHORT, "csmc", seed=1)
    law = ex.PythonCSMC()
    sim = uvms.Simulator(SHORT, 1)
    law.reset(sim)
    ob = sim.reset()
    for _ in range(6):
        ob, _ = sim.step(law(ob))
    kernel = sim._kernel

    def interrupted(*args: object) -> int:
        status = kernel(*args)
        # Ctrl-C while the compiled period ran: Python sees it as the call returns, before the step
        # has its status (the kernel runs on this thread and finishes its period first)
        signal.raise_signal(signal.SIGINT)
        return int(status)

    sim._kernel = interrupted
    with pytest.raises(KeyboardInterrupt):
        sim.step(law(ob))
    sim._kernel = kernel
    assert sim.time == pytest.approx(0.007)  # period 6 was applied; period 7's observation is ready
    assert float(ob["t"]) == pytest.approx(0.007)
    assert sim.result().status == "interrupted"
    done = sim.done
    assert not done
    while not done:  # going on: the run is the one without the interrupt, bit for bit
        ob, done = sim.step(law(ob))
    r = sim.result()
    assert r.completed
    assert ex.largest_difference(compiled, r)[0] == 0.0
    np.testing.assert_array_equal(r.log["e"], compiled.log["e"])


class Named:
    name = "my-csmc.v2"

    def reset(self, sim: uvms.Simulator) -> None:
        pass

    def __call__(self, ob: dict[str, np.ndarray]) -> np.ndarray:
        return np.array(ob["N_mu"])


def test_a_python_controllers_run_goes_by_its_name_and_is_kept_apart_from_the_compiled_one(
    tmp_path: Path,
) -> None:
    ex = example()
    scenario = paper(noise="off", duration=0.01)
    compiled = uvms.simulate(scenario, "csmc", seed=0)
    python = uvms.simulate(scenario, "csmc", seed=0, controller=ex.PythonCSMC())
    assert ex.largest_difference(compiled, python)[0] == 0.0  # the same numbers, not the same run
    assert (python.label, python.controller, python.observer) == (
        "python:PythonCSMC",
        "python:PythonCSMC",
        "none",
    )
    assert python.run.label == "python:PythonCSMC"
    assert (python.settings_from, compiled.settings_from) == ("csmc", None)
    assert compiled.label == "csmc"
    named = uvms.simulate(scenario, "csmc+do", controller=Named())
    assert (named.label, named.settings_from) == ("python:my-csmc.v2+do", "csmc+do")
    assert uvms.Simulator(scenario, 0, label="csmc+do").result().label == "python:Simulator+do"
    assert uvms.Simulator(scenario, 0, name="by_hand").result().label == "python:by_hand"
    with pytest.raises(ValueError, match=r"^name = 'by hand': must be letters"):
        uvms.Simulator(scenario, 0, name="by hand")
    with pytest.raises(ValueError, match=r"^controller.name = 'a\+b': must be letters") as refused:
        uvms.simulate(scenario, "csmc", controller=type("Plus", (Named,), {"name": "a+b"})())
    assert "\n" not in str(refused.value)
    # a comparison: its own row (no Table 1 numbers beside it), its own folder, read back apart
    rows = Comparison((compiled, python)).rows()
    assert [r["label"] for r in rows] == ["csmc", "python:PythonCSMC"]
    assert "paper_rms_x" in rows[0]
    assert not any(k.startswith("paper_") for k in rows[1])
    save_comparison(Comparison((compiled, python)), tmp_path / "both")
    assert {p.name for p in (tmp_path / "both").iterdir() if p.is_dir()} == {"csmc", "python-PythonCSMC"}
    runs = load_comparison(tmp_path / "both").runs
    assert (runs["csmc"].controller, runs["csmc"].settings_from) == ("csmc", None)
    back = runs["python:PythonCSMC"]
    assert (back.label, back.controller, back.observer, back.settings_from) == (
        "python:PythonCSMC",
        "python:PythonCSMC",
        "none",
        "csmc",
    )
    one = load_comparison(save_run(named, tmp_path / "one"))  # a single run's folder
    assert one.rows[0]["label"] == "python:my-csmc.v2+do"
    assert not any(k.startswith("paper_") for k in one.rows[0])
