"""Sweeps of the spatial scenario: fields, rows equal to ``simulate_general``, the store, resume, refusals."""

from __future__ import annotations

import json
import math
import os
import re
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import uvms
from tests.sweeps.conftest import Cluster
from uvms.io import load_sweep
from uvms.scenario import SensorNoise, spatial
from uvms.simulation.general import simulate_general
from uvms.sweeps import SPATIAL_FIELDS, SweepError, SweepSpec
from uvms.sweeps.runner import run_sweep
from uvms.sweeps.summary import spatial_summary

TINY = SweepSpec(
    grid={"current_direction": (0.0, 90.0)},
    labels=("nftsmc+do",),
    seeds=1,
    duration=1.0,
    trace_period=0.5,
    scenario="spatial",
)
"""2 points × 1 label × 1 seed, 1 s each."""


@pytest.fixture(scope="module")
def tiny() -> uvms.sweeps.SweepResult:
    return run_sweep(TINY)


def test_a_tiny_sweep_gives_the_rows_of_simulate_spatial_bit_for_bit(tiny: uvms.sweeps.SweepResult) -> None:
    table = tiny.table
    assert list(table["current_direction"]) == [0.0, 90.0]
    assert len(table) == TINY.n_runs == 2
    for i, row in table.iterrows():
        point = TINY.points()[int(row["point"])]
        scenario = spatial(duration=1.0).replace(current_direction=point["current_direction"])
        assert TINY.scenario_at(point) == scenario
        alone = simulate_general(scenario, str(row["label"]), seed=int(row["seed"]))
        m = alone.metrics
        for name in (
            "rms",
            "e_max",
            "thrust_energy",
            "saturation_share",
            "effort_saturation_share",
            "chattering",
            "tau_rms",
            "max_roll_pitch_deg",
            "max_posture_deviation_deg",
            "force_gap",
        ):
            assert row[name] == getattr(m, name), name  # the same floats, not approximately
        assert (row["rms_x"], row["rms_y"], row["rms_z"]) == m.rms_axes
        assert bool(row["completed"]) is m.completed is True
        assert bool(row["saturated"]) is m.saturated
        assert row["t_end"] == alone.t_end
        # the trace is ‖e‖ of the true error at the trace times (every 0.5 s = every 10th log row of 0.05 s)
        norm = np.sqrt((alone.error[::10] ** 2).sum(axis=1))
        np.testing.assert_array_equal(tiny.traces[i], norm[: tiny.traces.shape[1]])
    np.testing.assert_array_equal(tiny.times, [0.0, 0.5])
    # the current's direction is the swept one: 0° is north (x), 90° east (y)
    np.testing.assert_allclose(
        TINY.scenario_at({"current_direction": 90.0}).current(), [0.0, 0.3, 0.0], atol=1e-15
    )


def test_the_spatial_fields_set_the_scenario() -> None:
    base = spatial(duration=1.0, path="helix")
    spec = SweepSpec(
        grid={"current_speed": (0.2,)}, labels=("csmc",), seeds=1, duration=1.0, scenario="spatial"
    )
    at = spec.scenario_at
    assert at({"uncertainty": 0.4}).uncertainty == 0.4
    assert at({"current_speed": 0.5}).current_speed == 0.5
    assert at({"current_elevation": 30.0}).current()[2] == pytest.approx(-0.3 * math.sin(math.radians(30)))
    assert at({"path_period": 20.0}).path_spec().params["period"] == 20.0
    assert at({"path_radius": 0.15}).path_spec().params["r"] == 0.15
    assert at({"duration": 2.0}).duration == 2.0
    scaled = at({"disturbance_scale": 2.0})
    assert scaled.disturbance == tuple(2.0 * v for v in base.disturbance)
    assert scaled.joint_disturbance == 2.0 * base.joint_disturbance
    assert set(SPATIAL_FIELDS) >= {
        "uncertainty",
        "current_speed",
        "current_direction",
        "current_elevation",
        "path_period",
        "path_radius",
        "duration",
    }


@pytest.mark.parametrize("scenario", ["spatial", "paper"])
def test_a_swept_duration_pads_the_shorter_traces_with_nan(scenario: str) -> None:
    spec = SweepSpec(
        grid={"duration": (0.5, 1.0)},
        labels=("csmc",),
        seeds=1,
        duration=1.0,
        trace_period=0.25,
        scenario=scenario,
    )
    result = run_sweep(spec)
    assert list(result.table["t_end"]) == [0.5, 1.0]
    np.testing.assert_array_equal(result.times, [0.0, 0.25, 0.5, 0.75])
    assert np.isfinite(result.traces[0, :2]).all()
    assert np.isnan(result.traces[0, 2:]).all()
    assert np.isfinite(result.traces[1]).all()


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        (
            {"grid": {"noise_std": (0.01,)}},
            "sweep field noise_std = [0.01]: applies only to a sensor noise of one std per measured "
            "coordinate",
        ),
        ({"grid": {"uncertanty": (0.2,)}}, "unknown sweep field 'uncertanty'; valid fields: uncertainty"),
        ({"grid": {"current_speed": (-0.1,)}}, "current_speed"),
        ({"grid": {"path_period": (0.0,)}}, "period"),
        ({"grid": {"K": (1.0,)}, "labels": ("ctc",)}, "label 'ctc' has no gain K"),
        ({"noise": "paper"}, "noise = 'paper': a free base takes zero-mean or off"),
        ({"grid": {"uncertainty": (1.5,)}}, "uncertainty"),
    ],
)
def test_bad_spatial_sweeps_are_refused_before_any_work(changes: dict[str, object], message: str) -> None:
    settings: dict[str, object] = {
        "grid": {"uncertainty": (0.2,)},
        "labels": ("csmc",),
        "seeds": 1,
        "duration": 1.0,
    }
    settings.update(changes)
    with pytest.raises(ValueError, match=re.escape(message)):
        SweepSpec(**settings, scenario="spatial")  # type: ignore[arg-type]


def test_the_kind_is_part_of_the_identity_and_a_planar_spec_is_unchanged() -> None:
    planar = SweepSpec(grid={"uncertainty": (0.2,)}, seeds=1, duration=1.0)
    assert "scenario" not in planar.to_dict()  # the fingerprints of the planar stores already made stay
    assert SweepSpec.from_dict(planar.to_dict()) == planar
    assert TINY.to_dict()["scenario"] == "spatial"
    again = SweepSpec.from_dict(TINY.to_dict())
    assert again.to_dict() == TINY.to_dict()
    assert again.scenario == "spatial"
    config = {"scenario": spatial(noise=SensorNoise.off()).to_dict()}
    other = SweepSpec(
        grid=TINY.grid,
        labels=TINY.labels,
        seeds=1,
        duration=1.0,
        noise=None,
        config=config,
        scenario="spatial",
    )
    assert TINY.differences(other)[0].startswith("noise:")
    assert other.scenario_at({"current_direction": 0.0}).noise == SensorNoise.off()


def test_planar_and_spatial_stores_refuse_each_other(tmp_path: Path) -> None:
    spatial_store, planar_store = tmp_path / "spatial", tmp_path / "planar"
    run_sweep(TINY, spatial_store)
    planar = SweepSpec(grid={"uncertainty": (0.2,)}, labels=("csmc",), seeds=1, duration=1.0)
    run_sweep(planar, planar_store)
    with pytest.raises(
        SweepError,
        match="requested a sweep of the paper scenario, the stored sweep is of the spatial scenario",
    ):
        run_sweep(planar, spatial_store, resume=True)
    as_spatial = SweepSpec(
        grid={"uncertainty": (0.2,)}, labels=("csmc",), seeds=1, duration=1.0, scenario="spatial"
    )
    with pytest.raises(
        SweepError,
        match="requested a sweep of the spatial scenario, the stored sweep is of the paper scenario",
    ):
        run_sweep(as_spatial, planar_store, resume=True)


def test_resume_after_a_partial_run_completes_the_same_table(
    tiny: uvms.sweeps.SweepResult, tmp_path: Path
) -> None:
    out = tmp_path / "s"
    run_sweep(TINY, out, chunk_size=1)
    (out / "runs.parquet").unlink()
    first = sorted((out / "chunks").glob("runs-*.parquet"))[0]
    first.unlink()  # as if the sweep had stopped while the first chunk was in flight
    resumed = run_sweep(TINY, out, resume=True, chunk_size=1)
    pd.testing.assert_frame_equal(resumed.table, tiny.table)
    np.testing.assert_array_equal(resumed.traces, tiny.traces)
    stored = load_sweep(out)
    pd.testing.assert_frame_equal(stored.table, tiny.table, check_dtype=False)


def test_ctrl_c_mid_batch_keeps_the_finished_runs_and_resume_finishes(tmp_path: Path) -> None:
    # One chunk, one batch of 2 runs: a 0.5 s run (done in milliseconds) and a 600 s one (300,000
    # steps, seconds). SIGINT 1 s in stops the long run within a second; the short one's row is kept.
    spec = SweepSpec(
        grid={"duration": (0.5, 600.0)}, labels=("csmc",), seeds=1, duration=1.0, scenario="spatial"
    )
    out = tmp_path / "s"
    sent: list[float] = []
    run_sweep(TINY)  # the batch loaded from the cache first (it holds the GIL seconds under load)

    def interrupt_soon(done: int, total: int) -> None:
        if not sent:
            sent.append(0.0)
            threading.Timer(
                1.0, lambda: (sent.append(time.monotonic()), os.kill(os.getpid(), signal.SIGINT))
            ).start()

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, chunk_size=2, progress=interrupt_soon)
    latency = time.monotonic() - sent[1]
    assert latency < 2.0, latency
    kept = sorted(p.name for p in (out / "chunks").glob("runs-*.parquet"))
    assert kept == ["runs-0000000-0000001.parquet"]  # the short run, out of the interrupted chunk
    stored = pd.read_parquet(out / "chunks" / kept[0])
    alone = simulate_general(spec.scenario_at({"duration": 0.5}), "csmc", seed=int(stored["seed"][0]))
    assert stored["rms"][0] == alone.metrics.rms
    resumed = run_sweep(spec, out, resume=True, chunk_size=2)
    assert list(resumed.table["t_end"]) == [0.5, 600.0]
    assert resumed.table["rms"][0] == alone.metrics.rms


def test_the_summary_counts_saturated_and_diverged_runs() -> None:
    table = pd.DataFrame(
        {
            "current_direction": [0.0] * 4,
            "label": ["csmc"] * 4,
            "completed": [True, True, True, False],
            "saturated": [True, False, False, True],
            "rms": [1.0, 2.0, 3.0, 100.0],
            "thrust_energy": [10.0, 20.0, 30.0, 1e9],
            "max_roll_pitch_deg": [1.0, 1.0, 4.0, 90.0],
            "max_posture_deviation_deg": [5.0, 7.0, 9.0, 7200.0],
        }
    )
    (row,) = spatial_summary(table, ["current_direction"])
    assert row["max_posture_deviation_deg_median"] == 7.0  # a winding joint shows in a sweep too
    assert (row["runs"], row["completed"], row["diverged"], row["saturated"]) == (4, 3, 1, 2)
    assert (row["rms"], row["thrust_energy"], row["max_roll_pitch_deg"]) == (
        2.0,
        20.0,
        1.0,
    )  # the diverged left out
    assert row["rms_p05"] == pytest.approx(1.1)
    assert row["rms_p95"] == pytest.approx(2.9)
    assert "rms_z_median" not in row  # a column the table does not have is not summarised


@pytest.mark.slow
def test_dask_gives_the_local_table(
    tiny: uvms.sweeps.SweepResult, shared_cluster: Cluster, tmp_path: Path
) -> None:
    result = run_sweep(TINY, tmp_path / "s", backend="dask", scheduler=shared_cluster.address, chunk_size=1)
    pd.testing.assert_frame_equal(result.table, tiny.table)
    np.testing.assert_array_equal(result.traces, tiny.traces)


def test_a_scenario_files_gains_and_gamma_reach_every_run_of_its_sweep(tmp_path: Path) -> None:
    # uvms sweep --scenario FILE of a spatial file: the file's gains and Γ, not the defaults, run.
    from uvms.cli.sweep import build_spec
    from uvms.config import default_spatial_config, to_toml

    config = default_spatial_config()
    changed = config.replace(
        scenario=config.scenario.replace(duration=1.0),
        gains={**config.gains, "nftsmc": {**config.gains["nftsmc"], "K": (1.0, 1.5, 2.0)}},
        observer_gamma=(20.0, 25.0, 30.0),
    )
    path = tmp_path / "sp.toml"
    path.write_text(to_toml(changed), encoding="utf-8")
    spec = build_spec(
        {}, ["current_direction=0,90"], "nftsmc+do", 1, 0, 60.0, "zero-mean", path, given={"labels"}
    )
    assert spec.scenario == "spatial"
    assert spec.duration == 1.0  # the file's
    again = SweepSpec.from_dict(spec.to_dict())  # as sweep.json keeps it: a resume sees no change
    assert again.differences(spec) == []
    assert again == spec
    result = run_sweep(spec)
    for _, row in result.table.iterrows():
        scenario = spec.scenario_at(spec.points()[int(row["point"])])
        gains = {"K": (1.0, 1.5, 2.0)}
        alone = simulate_general(
            scenario, "nftsmc+do", seed=int(row["seed"]), gains=gains, observer_gamma=(20.0, 25.0, 30.0)
        )
        default = simulate_general(scenario, "nftsmc+do", seed=int(row["seed"]))
        assert row["rms"] == alone.metrics.rms != default.metrics.rms


def test_a_pose_files_observer_form_reaches_its_sweep_and_its_store(tmp_path: Path) -> None:
    # uvms sweep --scenario FILE of a pose file with form = "rate": every run takes the rate form and
    # its γ, as simulate_general does given them, and sweep.json keeps the form (a resume sees no change).
    from uvms.cli.sweep import build_spec
    from uvms.config import SpatialConfig, to_toml

    scenario = spatial(task_dim=6, joint_disturbance=0.0, duration=0.3)
    config = SpatialConfig(scenario=scenario, observer_gain="rate", observer_gamma=(3.0,) * 6)
    path = tmp_path / "pose.toml"
    path.write_text(to_toml(config), encoding="utf-8")
    spec = build_spec(
        {}, ["current_direction=0,90"], "nftsmc+do", 1, 0, 60.0, "zero-mean", path, given={"labels"}
    )
    assert spec.config is not None
    assert spec.config["observer_gain"] == "rate"
    assert spec.config["observer_gamma"] == [3.0] * 6
    again = SweepSpec.from_dict(spec.to_dict())
    assert again.differences(spec) == []
    result = run_sweep(spec)
    for _, row in result.table.iterrows():
        at = spec.scenario_at(spec.points()[int(row["point"])])
        try:
            alone = simulate_general(
                at, "nftsmc+do", seed=int(row["seed"]), observer_gain="rate", observer_gamma=3.0
            ).metrics
        except uvms.errors.SimulationDiverged as exc:
            alone = exc.result.metrics
        assert row["rms"] == alone.rms
        assert row["rms_orientation_deg"] == alone.rms_orientation_deg
        scheduled = simulate_general(at, "nftsmc+do", seed=int(row["seed"])).metrics  # the default form
        assert row["rms"] != scheduled.rms


def test_a_store_made_before_the_form_resumes_as_the_diagonal_form(tmp_path: Path) -> None:
    # sweep.json of a position task's file from before: Γ and no form. It reads as the form that
    # Γ ran with (diagonal), so the same sweep requested now (which names it) resumes.
    from uvms.config import default_spatial_config
    from uvms.sweeps.base import general_plain_config

    config = default_spatial_config()
    now = {
        "scenario": config.scenario.to_dict(),
        "gains": {k: dict(v) for k, v in config.gains.items()},
        "observer_gamma": [20.0, 25.0, 30.0],
        "observer_gain": config.observer_gain,
    }
    spec = SweepSpec(
        grid={"current_direction": (0.0,)},
        labels=("nftsmc+do",),
        seeds=1,
        duration=1.0,
        config=now,
        scenario="spatial",
    )
    before = json.loads(json.dumps(spec.to_dict()))  # as sweep.json holds it
    assert before["config"].pop("observer_gain") == "diagonal"
    stored = SweepSpec.from_dict(before)
    assert stored.differences(spec) == []
    assert stored.config is not None
    assert stored.config["observer_gain"] == "diagonal"
    # a pose task's Γ without its form is no old store (a file could not hold one): refused by name
    pose = {"scenario": spatial(task_dim=6).to_dict(), "observer_gamma": [3.0] * 6}
    assert "observer_gain" not in general_plain_config(pose, spatial(task_dim=6))
    with pytest.raises(ValueError, match="needs observer_gain"):
        SweepSpec(
            grid={"current_direction": (0.0,)},
            labels=("nftsmc+do",),
            seeds=1,
            duration=1.0,
            config=pose,
            scenario="spatial",
        )
