"""``eso`` on any controller through ``uvms compare`` and ``uvms simulate``, on both scenarios (short)."""

from __future__ import annotations

import json
import math

import pytest
from typer.testing import CliRunner

from uvms.cli import app
from uvms.observers import ESOGains
from uvms.scenario import planar_paper, spatial
from uvms.simulation.closed_loop import simulate
from uvms.simulation.general import simulate_general

runner = CliRunner()
LABELS = ["csmc", "csmc+eso", "stsmc+eso"]


@pytest.mark.parametrize("scenario", [[], ["--scenario", "spatial"]], ids=["paper", "spatial"])
def test_compare_runs_the_eso_on_any_controller(scenario: list[str]) -> None:
    args = ["compare", *scenario, "--duration", "0.5", "--labels", ",".join(LABELS), "--json", "-q"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    rows = json.loads(result.stdout)["rows"]
    assert [(r["label"], r["observer"]) for r in rows] == [
        ("csmc", "none"),
        ("csmc+eso", "eso"),
        ("stsmc+eso", "eso"),
    ]
    assert all(r["completed"] for r in rows)
    assert rows[0]["rms"] != rows[1]["rms"]  # the estimate reached the law
    assert math.isfinite(rows[1]["observer_rms_x"])


def test_simulate_takes_the_eso_as_its_observer() -> None:
    args = ["simulate", "--scenario", "spatial", "--controller", "stsmc", "--observer", "eso"]
    result = runner.invoke(app, [*args, "--duration", "0.3", "--json", "-q"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["label"] == "stsmc+eso"
    assert math.isfinite(doc["metrics"]["rms"])


def test_a_bandwidth_at_nyquist_is_refused_before_the_run_on_both_faces() -> None:
    with pytest.raises(
        ValueError, match=r"^observer_bandwidth\[2\] = 400 rad/s: must be below .* 314\.159 rad/s"
    ):
        simulate_general(spatial(duration=0.1), "csmc+eso", observer_bandwidth=(20.0, 20.0, 400.0))
    nyquist = math.pi / planar_paper().control_period
    with pytest.raises(ValueError, match=r"^observer_gains\.omega\[0\] = 3141\.59 rad/s: must be below"):
        simulate(planar_paper(), "csmc+eso", observer_gains=ESOGains(omega=(nyquist, 10.0)))
