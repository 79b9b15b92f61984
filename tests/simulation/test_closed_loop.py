"""The compiled closed loop: the paper's figures of merit, reproducibility, divergence, bad input."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from uvms.controllers import GainWarning
from uvms.errors import SimulationDiverged
from uvms.metrics import rms
from uvms.scenario import paper
from uvms.simulation.closed_loop import PAPER_LABELS, parse_label, simulate

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _paper_gamma() -> Iterator[None]:
    """The paper's γ = 1.4 <= p/q warns by design; these tests are about other things."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        yield


def test_proposed_controller_without_noise_is_below_a_millimetre() -> None:
    """The issue's target from Table 1 (0.69 and 0.35 mm): at most 1e-3 m RMS on both axes."""
    r = simulate(paper(noise="off"), "nftsmc+do")
    m = r.metrics
    assert m.rms_x <= 1e-3
    assert m.rms_y <= 1e-3
    assert r.t_end == pytest.approx(200.0)


@pytest.mark.parametrize("seed", range(5))
def test_ranking_at_20_percent_with_zero_mean_noise(seed: int) -> None:
    """nftsmc+do < ntsmc < csmc on both axes, for each of seeds 0 to 4."""
    scenario = paper(noise="zero-mean", uncertainty=0.2)
    m = {label: simulate(scenario, label, seed=seed).metrics for label in PAPER_LABELS}
    for axis in ("x", "y"):
        values = [getattr(m[label], f"rms_{axis}") for label in ("nftsmc+do", "ntsmc", "csmc")]
        assert values[0] < values[1] < values[2], (axis, values)


@pytest.mark.parametrize("label", PAPER_LABELS)
def test_halving_the_integration_step_changes_the_rms_by_under_5_percent(label: str) -> None:
    coarse = simulate(paper(noise="off"), label).metrics
    fine = simulate(paper(noise="off", dt=5e-4), label).metrics  # the control period stays 1 ms
    for axis in ("x", "y"):
        a, b = getattr(coarse, f"rms_{axis}"), getattr(fine, f"rms_{axis}")
        assert abs(b - a) < 0.05 * a


def test_same_seed_same_run_bit_for_bit() -> None:
    scenario = paper(duration=5.0)
    a = simulate(scenario, "nftsmc+do", seed=7)
    b = simulate(scenario, "nftsmc+do", seed=7)
    c = simulate(scenario, "nftsmc+do", seed=8)
    np.testing.assert_array_equal(a.log, b.log)
    assert a.metrics == b.metrics
    assert not np.array_equal(a.log, c.log)


def test_noise_statistics_as_configured() -> None:
    """The measured error minus the true one is the sensor noise seen through the kinematics."""
    r = simulate(paper(noise="paper", duration=20.0), "csmc", seed=1)
    diff = r.column("e_meas_x") - r.column("e_x")  # = −(noise of x + lever arm × noise of ψ)
    assert np.mean(diff) == pytest.approx(-0.01, abs=1.5e-3)  # the printed 0.01 m mean
    assert 0.009 < np.std(diff) < 0.02
    off = simulate(paper(noise="off", duration=2.0), "csmc", seed=1)
    np.testing.assert_array_equal(off.column("e_meas_x"), off.column("e_x"))


def test_rms_and_l2_follow_table_1s_definitions() -> None:
    r = simulate(paper(duration=50.0, log_period=0.001), "ntsmc")
    m = r.metrics
    assert m.l2_x / m.rms_x == pytest.approx(math.sqrt(50.0))
    # The kernel integrates at every integration step; the 1 kHz log gives the same to < 1 %.
    assert rms(r.column("e_x"), 1e-3) == pytest.approx(m.rms_x, rel=0.01)
    assert np.abs(r.column("e_y")).max() <= m.max_y


def test_divergence_stops_with_time_state_and_partial_result() -> None:
    with pytest.raises(SimulationDiverged) as info:
        simulate(paper(dt=0.2, control_period=0.2, log_period=0.2, duration=50.0), "csmc")
    exc = info.value
    assert 0.0 < exc.time < 50.0
    assert np.all(np.isfinite(exc.q))
    partial = exc.result
    assert not partial.completed
    assert partial.t[-1] <= exc.time  # the last row: the sample at the start of the period it diverged in
    assert partial.t_end == exc.time
    assert np.all(np.isfinite(partial.q))
    assert np.all(np.isfinite(partial.error))


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"dt": 0.0}, r"Scenario\.dt = 0\.0"),
        ({"dt": -1e-3}, r"Scenario\.dt"),
        ({"control_period": 1.5e-3}, r"control_period = 0\.0015: must be a whole multiple of dt"),
        ({"uncertainty": 1.0}, r"uncertainty"),
        ({"duration": math.inf}, r"Scenario\.duration"),
        ({"current": (0.1,)}, r"Scenario\.current"),
    ],
)
def test_bad_scenarios_are_refused_before_the_run(changes: dict[str, object], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        paper(**changes)  # type: ignore[arg-type]


def test_unknown_labels_list_the_known_names() -> None:
    with pytest.raises(ValueError, match="unknown controller 'lqr'; known: csmc, ntsmc, nftsmc"):
        parse_label("lqr")
    with pytest.raises(ValueError, match="unknown observer 'ekf'; known: none, do, eso"):
        parse_label("nftsmc+ekf")
    assert parse_label("nftsmc+do") == ("nftsmc", "do")
    assert parse_label("csmc") == ("csmc", "none")


SCRIPT = """
import sys, warnings
import numpy as np
warnings.simplefilter("ignore")
from uvms.scenario import paper
from uvms.simulation.closed_loop import simulate
r = simulate(paper(duration=0.05, log_period=0.001), "nftsmc+do", seed=3)
np.save(sys.argv[1], r.log_frame().to_numpy())
"""


def test_compiled_and_interpreted_closed_loop_agree(tmp_path: Path) -> None:
    logs = []
    for disable in ("0", "1"):
        env = dict(os.environ, NUMBA_DISABLE_JIT=disable)
        path = tmp_path / f"log{disable}.npy"
        subprocess.run([sys.executable, "-c", SCRIPT, str(path)], env=env, cwd=ROOT, check=True)
        logs.append(np.load(path))
    np.testing.assert_allclose(logs[0], logs[1], rtol=1e-10, atol=1e-12)


def test_gains_objects_on_a_general_scenario_are_taken_by_name_not_dropped() -> None:
    """The general face takes the paper's gains objects by name: the planar face's run, bit for bit.

    On a 3-axis task the paper's (x, y) Γ has the wrong length: refused in one line, not dropped.
    """
    from uvms.controllers import CSMCGains
    from uvms.observers import DOGains
    from uvms.scenario import spatial

    planar = paper(duration=0.2)
    gains, observer = CSMCGains(K=3.0, lam=(0.5, 2.0)), DOGains(Gamma=(120.0, 300.0), coupling=False)
    general = simulate(planar.to_general(), "csmc+do", seed=4, gains=gains, observer_gains=observer)
    alone = simulate(planar, "csmc+do", seed=4, gains=gains, observer_gains=observer)
    assert np.array_equal(general.log["e"], alone.log["e"])
    assert np.array_equal(general.log["tau_cmd"], alone.log["tau_cmd"])
    with pytest.raises(ValueError, match=r"Gamma = \[200\.0, 200\.0\]: must be one number or 3 numbers"):
        simulate(spatial(duration=0.1), "csmc+do", observer_gains=DOGains())
    with pytest.raises(ValueError, match=r"^gains = CSMCGains\(.*\): label 'nftsmc' takes a NFTSMCGains"):
        simulate(spatial(duration=0.1), "nftsmc", gains=CSMCGains())
