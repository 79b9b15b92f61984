"""``uvms release`` through the general core: the paper's machine as its own hand-written dynamics."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from uvms.cli import app
from uvms.simulation import release
from uvms.simulation.passive import PAPER_START, release_machine

runner = CliRunner()


def test_the_general_release_of_the_paper_machine_is_its_planar_release() -> None:
    """The general core with nothing prescribed against the planar plant's own loop (the oracle)."""
    kw = {"duration": 0.3, "dt": 1e-3, "log_dt": 0.01}
    planar = release(q0=PAPER_START, current=(0.1, 0.2), **kw)
    general = release_machine("paper-planar", current=(0.1, 0.2, 0.0), **kw)
    np.testing.assert_allclose(general.t, planar.t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(general.q, planar.q, rtol=0, atol=1e-10)
    np.testing.assert_allclose(general.v, planar.dq, rtol=0, atol=1e-10)
    np.testing.assert_allclose(general.kinetic_energy, planar.kinetic_energy, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(general.end_effector[:, :2], planar.mu, rtol=0, atol=1e-10)
    assert general.kinetic_energy[-1] > 0.0  # the current moved it


def test_the_command_prints_the_release_it_ran() -> None:
    result = runner.invoke(app, ["release", "--duration", "0.2", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    planar = release(duration=0.2)
    assert data["vehicle_end"] == pytest.approx(planar.q[-1, :3].tolist(), abs=1e-10)
    assert data["joints_end"] == pytest.approx(planar.q[-1, 3:].tolist(), abs=1e-10)
    assert data["end_effector_end"] == pytest.approx(planar.mu[-1].tolist(), abs=1e-10)


def test_a_model_that_is_no_machine_is_refused_in_one_line() -> None:
    result = runner.invoke(app, ["release", "--model", "no-such-rov", "--duration", "0.1"])
    assert result.exit_code == 1
    (line,) = result.output.strip().splitlines()
    assert line.startswith("error: --model no-such-rov: neither a preset")


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"duration": 0.0}, "duration = 0.0: must be a finite number > 0"),
        ({"dt": float("nan")}, "dt = nan: must be a finite number > 0"),
        ({"log_dt": -0.01}, "log_dt = -0.01: must be a finite number > 0"),
        ({"log_dt": 0.0015}, "log_dt = 0.0015: must be a whole multiple of dt = 0.001"),
        ({"log_dt": 0.0004}, "log_dt = 0.0004: must be a whole multiple of dt = 0.001"),
    ],
)
def test_both_releases_refuse_a_bad_timing_alike_before_any_work(
    changes: dict[str, float], message: str
) -> None:
    """The planar release and the general one check duration, dt and log_dt by one rule, in one line."""
    kw = {"duration": 0.1, "dt": 1e-3, "log_dt": 0.01, **changes}
    for run in (lambda: release(**kw), lambda: release_machine("paper-planar", **kw)):
        with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
            run()
    with pytest.raises(ValueError, match=r"^divergence_bound = 0\.0: must be a finite number > 0$"):
        release(duration=0.1, divergence_bound=0.0)
