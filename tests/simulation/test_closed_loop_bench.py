"""``benchmarks/closed_loop.py --processes N``: the figures over fresh processes, and its refusal."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

from tests.scripts import ROOT, load_script

BENCH = load_script("benchmarks/closed_loop.py")


def test_the_figures_over_processes_are_their_median_least_and_largest() -> None:
    ratios = [1.31, 1.19, 1.07, 0.96, 1.16]
    runs = [
        {"ratio_to_c": r, "paper_200s_us_per_step": 1.5 * r, "c_us_per_step": 1.5, "spatial_us_per_step": 7.0}
        for r in ratios
    ]
    summary = BENCH.across(runs)
    assert summary["ratio_to_c"] == {"median": 1.16, "min": 0.96, "max": 1.31}
    assert summary["paper_200s_us_per_step"]["median"] == np.median([1.5 * r for r in ratios])
    assert summary["spatial_us_per_step"] == {"median": 7.0, "min": 7.0, "max": 7.0}


def test_a_figure_a_process_lacks_is_left_out() -> None:
    """Without the yardstick a process has no ratio: no median of it is made up."""
    runs = [
        {"ratio_to_c": None, "paper_200s_us_per_step": 1.6},
        {"ratio_to_c": 1.1, "paper_200s_us_per_step": 1.7},
    ]
    summary = BENCH.across(runs)
    assert "ratio_to_c" not in summary
    assert summary["paper_200s_us_per_step"]["max"] == 1.7


def test_no_processes_is_one_line() -> None:
    done = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks/closed_loop.py"), "--processes", "0"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 1
    assert done.stderr.strip().endswith("--processes 0: must be 1 or more")
    assert done.stderr.count("\n") == 1
