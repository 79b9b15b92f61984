"""The one sweep summary: diverged runs are excluded from medians and bands, and counted."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from uvms.cli import app
from uvms.sweeps.summary import EFFORT, summarise


def _table() -> pd.DataFrame:
    rng = np.random.default_rng(7)
    rows = []
    for value in (0.2, 0.8):
        for label in ("csmc", "nftsmc+do"):
            for seed in range(9):
                diverged = label == "csmc" and value == 0.8 and seed < 3
                rms = 1e6 if diverged else float(rng.uniform(1e-3, 2e-3))  # a diverged run's partial RMS
                rows.append(
                    {"uncertainty": value, "label": label, "seed_index": seed, "completed": not diverged}
                    | {"rms_x": rms, "rms_y": rms / 2}
                )
    for seed in range(2):  # a point where every run diverged
        rows.append(
            {
                "uncertainty": 0.9,
                "label": "csmc",
                "seed_index": seed,
                "completed": False,
                "rms_x": 5.0,
                "rms_y": 5.0,
            }
        )
    return pd.DataFrame(rows)


def test_diverged_runs_are_excluded_and_counted() -> None:
    table = _table()
    rows = {(r["uncertainty"], r["label"]): r for r in summarise(table, ["uncertainty"])}
    hit = rows[(0.8, "csmc")]
    assert (hit["runs"], hit["completed"], hit["diverged"]) == (9, 6, 3)
    kept = table[(table.uncertainty == 0.8) & (table.label == "csmc") & table.completed]["rms_x"]
    assert hit["rms_x_median"] == pytest.approx(float(np.median(kept)), rel=1e-15)
    assert hit["rms_x_p95"] == pytest.approx(float(np.quantile(kept, 0.95)), rel=1e-15)
    assert hit["rms_x_p95"] < 1.0  # the partial 1e6 never enters the band
    clean = rows[(0.2, "csmc")]
    assert (clean["diverged"], clean["completed"]) == (0, 9)


def test_a_point_where_all_runs_diverged_has_no_median() -> None:
    rows = {(r["uncertainty"], r["label"]): r for r in summarise(_table(), ["uncertainty"])}
    dead = rows[(0.9, "csmc")]
    assert (dead["completed"], dead["diverged"]) == (0, 2)
    assert all(math.isnan(dead[f"rms_{a}_{s}"]) for a in "xy" for s in ("median", "p05", "p95"))


def test_the_cli_table_and_json_show_the_same_honest_summary() -> None:
    args = [
        "sweep",
        "--disturbance-scale",
        "1,1000000",
        "--labels",
        "csmc",
        "--seeds",
        "2",
        "--duration",
        "2",
    ]
    runner = CliRunner()
    shown = runner.invoke(app, [*args, "--json", "--quiet"])
    assert shown.exit_code == 0, shown.output
    rows = {r["disturbance_scale"]: r for r in json.loads(shown.stdout)["summary"]}
    assert rows[1e6]["diverged"] == 2
    assert rows[1e6]["rms_x_median"] is None  # no partial RMS passed off as a median
    assert rows[1.0]["diverged"] == 0
    assert rows[1.0]["rms_x_median"] > 0
    for name in EFFORT:  # the effort metrics, with their bands, beside the RMS
        assert rows[1e6][f"{name}_median"] is None
        assert 0 < rows[1.0][f"{name}_p05"] <= rows[1.0][f"{name}_median"] <= rows[1.0][f"{name}_p95"], name
    table = runner.invoke(app, [*args, "--quiet"], env={"COLUMNS": "120"})
    assert "all diverged" in table.stdout
    assert "2 of 2" in table.stdout


def test_grid_values_are_the_numbers_the_user_wrote() -> None:
    from uvms.sweeps.spec import parse_values

    values = parse_values("--uncertainty", "0.2:0.8:7")
    assert values == (0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8)  # not 0.30000000000000004
    table = pd.DataFrame({"uncertainty": values})
    assert (table.uncertainty == 0.3).sum() == 1
    assert parse_values("--K", "0:1:4") == (0.0, 1 / 3, 2 / 3, 1.0)  # the nearest floats, as ever
