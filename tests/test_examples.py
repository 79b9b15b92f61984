"""The scripts in examples/ run (on short horizons) and print what the library computes.

Each script runs as a user would run it (a fresh interpreter, warnings as errors); what it prints is
parsed and held against the same quantities computed here, in this process, from the library.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import uvms
from uvms import PlanarUVMS, UVMSParams
from uvms.comparison import compare
from uvms.controllers import GainWarning
from uvms.scenario import paper
from uvms.simulation import release
from uvms.simulation.closed_loop import PAPER_LABELS

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
DURATION = "3"
NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def run_example(name: str) -> str:
    """The standard output of ``examples/<name>.py``, run on a short horizon; it must succeed."""
    env = dict(os.environ, UVMS_EXAMPLE_DURATION=DURATION)
    done = subprocess.run(
        [sys.executable, "-W", "error", str(ROOT / "examples" / f"{name}.py")],
        env=env,
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""
    return done.stdout


def numbers(text: str) -> list[float]:
    return [float(v) for v in re.findall(NUMBER, text)]


def test_every_example_is_tested() -> None:
    tested = {"model_quantities", "paper_comparison", "python_csmc", "uncertainty_sweep"}
    assert {p.stem for p in EXAMPLES} == tested


def test_model_quantities_prints_the_models_numbers() -> None:
    lines = run_example("model_quantities").splitlines()
    model = PlanarUVMS(UVMSParams.default())
    q = np.array([-3.507, -0.707, 0.0, np.pi / 4, -np.pi / 4])
    dq = np.array([0.1, 0.0, 0.05, 0.2, -0.1])

    (ee_line,) = [line for line in lines if line.startswith("end-effector [m]:")]
    np.testing.assert_allclose(numbers(ee_line.split(":", 1)[1]), model.end_effector(q), rtol=1e-6)

    (eig_line,) = [line for line in lines if line.startswith("mass matrix eigenvalues:")]
    printed = numbers(eig_line.split(":", 1)[1])
    np.testing.assert_allclose(printed, np.linalg.eigvalsh(model.mass_matrix(q)).round(3), atol=1e-9)
    assert len(printed) == 5
    assert min(printed) > 0  # M(q) is positive definite

    start = lines.index("task-space inertia Λ [kg]:")
    Lambda = np.array([numbers(line) for line in lines[start + 1 : start + 3]])
    np.testing.assert_allclose(Lambda, model.task_space(q, dq, current=(0.1, 0.2)).Lambda.round(3), atol=1e-9)

    drift = release(UVMSParams.default(), duration=10.0, current=(0.1, 0.2))
    moved = float(np.hypot(*(drift.q[-1, :2] - drift.q[0, :2])))
    (drift_line,) = [line for line in lines if line.startswith("after 10 s in the current")]
    assert drift_line == f"after 10 s in the current the vehicle moved {moved:.3f} m"
    assert moved > 0.0


def test_paper_comparison_prints_table1s_rms_of_each_controller() -> None:
    out = run_example("paper_comparison")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        rows = compare(paper(noise="zero-mean", uncertainty=0.2, duration=float(DURATION)), seed=0).rows()
    expected = [f"{row['label']:10s} RMS x {row['rms_x']:.3e} m   y {row['rms_y']:.3e} m" for row in rows]
    assert out.splitlines() == expected
    assert [row["label"] for row in rows] == list(PAPER_LABELS)
    assert all(0 < row["rms_x"] < 1 and 0 < row["rms_y"] < 1 for row in rows)


@pytest.mark.slow
def test_uncertainty_sweep_prints_the_median_rms_per_label_and_value() -> None:
    out = run_example("uncertainty_sweep").splitlines()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        result = uvms.sweep({"uncertainty": "0.2:0.8:3"}, seeds=3, duration=float(DURATION))
    medians = result.table.groupby(["label", "uncertainty"])["rms_x"].median().unstack(0)
    assert out == medians.to_string(float_format=lambda v: f"{v:.3e}").splitlines()
    header = out[0].split()
    assert sorted(header[1:]) == sorted(PAPER_LABELS)  # one column per label
    values = [numbers(line) for line in out[2:]]
    assert [row[0] for row in values] == [0.2, 0.5, 0.8]  # one row per uncertainty
    assert all(0 < v < 1 for row in values for v in row[1:])


def test_python_csmc_prints_the_compiled_csmcs_metrics_on_both_scenarios() -> None:
    """Its largest relative metric difference from the compiled csmc, per scenario, is <= 1e-9."""
    lines = run_example("python_csmc").splitlines()
    assert [line.split()[0] for line in lines] == ["paper", "spatial"]
    for line in lines:
        worst = float(line.split("metrics: ")[1].split()[0])
        assert worst <= 1e-9, line
