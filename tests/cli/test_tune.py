"""``uvms tune`` through typer's runner: tables, JSON, the figure, and one-line refusals before any trial."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uvms.cli import app

runner = CliRunner()

TINY = ["tune", "--labels", "csmc,nftsmc+do", "--trials", "2", "--train-seeds", "1", "--test-seeds", "1",
        "--duration", "0.2"]  # fmt: skip


def _text(result) -> str:  # type: ignore[no-untyped-def]
    return " ".join(result.output.replace("│", " ").split())


def test_tune_writes_the_study_the_figure_and_prints_the_fair_table(tmp_path: Path) -> None:
    out = tmp_path / "t"
    result = runner.invoke(app, [*TINY, "--out", str(out)])
    assert result.exit_code == 0, result.output
    for name in ("tune.json", "study.json", "study.journal", "pareto.png", "pareto.svg"):
        assert (out / name).is_file(), name
    text = _text(result)
    assert "tuned gains" in text
    assert "Fair Table 1 on paper-planar" in text
    assert "from nftsmc+do at its default gains" in text
    stored = json.loads((out / "tune.json").read_text())
    assert set(stored["labels"]) == {"csmc", "nftsmc+do"}
    # a second run into the same folder is refused; --resume goes on (nothing left to do); --force replaces
    again = runner.invoke(app, [*TINY, "--out", str(out)])
    assert again.exit_code == 1
    assert "already holds a tuning study; give --resume" in again.output
    resumed = runner.invoke(app, [*TINY, "--out", str(out), "--resume", "--json", "-q"])
    assert resumed.exit_code == 0, resumed.output
    assert json.loads(resumed.stdout)["labels"]["csmc"]["gains"] == stored["labels"]["csmc"]["gains"]
    replaced = runner.invoke(app, [*TINY, "--seed", "3", "--out", str(out), "--force", "-q"])
    assert replaced.exit_code == 0, replaced.output
    assert json.loads((out / "tune.json").read_text())["seed"] == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t"]  # nothing left beside it


def test_tune_json_prints_the_outcome(tmp_path: Path) -> None:
    result = runner.invoke(app, [*TINY, "--labels", "csmc", "--out", str(tmp_path / "j"), "--json", "-q"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    row = data["labels"]["csmc"]
    assert {"gains", "test_rms", "control_energy", "hf_share", "within_budget", "budget_miss"} <= set(row)
    assert data["budget"]["reference"] == "nftsmc+do"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--trials", "0"], "error: --trials 0: must be an integer >= 1"),
        (["--range", "Kp=1:2"], "error: --range Kp: csmc, nftsmc+do has no gain 'Kp'"),
        (["--range", "K=5:1"], "error: --range K=5:1: the lower bound 5 is above the upper bound 1"),
        (["--range", "K"], "error: --range 'K': give GAIN=LOW:HIGH"),
        (["--range", "csmc.alpha=1:2"], "error: --range csmc.alpha: csmc has no gain 'alpha'"),
        (["--labels", "lqr"], "error: unknown controller 'lqr'"),
        (["--max-control-energy", "-1"], "error: --max-control-energy -1.0: must be a finite number > 0"),
        (["--budget-from", "foo"], "error: unknown controller 'foo'"),
        (["--uncertainty-model", "sideways"], "sideways"),
    ],
)
def test_bad_input_is_one_line_before_any_trial(tmp_path: Path, args: list[str], message: str) -> None:
    out = tmp_path / "bad"
    result = runner.invoke(app, [*TINY, *args, "--out", str(out)])
    assert result.exit_code == 1, result.output
    assert message in result.output
    assert "Traceback" not in result.output
    assert not out.exists()  # refused before the folder was touched


def test_resume_and_force_contradict(tmp_path: Path) -> None:
    result = runner.invoke(app, [*TINY, "--out", str(tmp_path / "x"), "--resume", "--force"])
    assert result.exit_code == 1
    assert "--resume and --force contradict each other" in result.output


def test_out_is_required() -> None:
    result = runner.invoke(app, TINY)
    assert result.exit_code == 2
    assert "--out" in result.output


def test_force_into_a_new_folder_is_a_plain_study(tmp_path: Path) -> None:
    out = tmp_path / "fresh"
    result = runner.invoke(app, [*TINY, "--labels", "csmc", "--out", str(out), "--force", "-q"])
    assert result.exit_code == 0, result.output
    assert (out / "tune.json").is_file()
    assert not (out / ".uvms.lock").exists()


def test_a_general_files_eso_table_is_the_base_of_its_study(tmp_path: Path) -> None:
    """``[observer.eso] omega`` of a general scenario file: the study's base ω_o, and its first trial's."""
    from uvms.cli.tune import build_spec
    from uvms.config import default_spatial_config, spatial_to_dict
    from uvms.config.toml import dumps

    data = spatial_to_dict(default_spatial_config())
    data["observer"]["eso"] = {"omega": [10.0, 20.0, 40.0]}
    path = tmp_path / "eso.toml"
    path.write_text(dumps(data), encoding="utf-8")
    spec = build_spec(
        "csmc+eso", 2, 1, 1, 0, 1.0, "zero-mean", None, None, path, [], None, None, "none", frozenset()
    )
    space = spec.spaces["csmc+eso"]
    assert space.observer_gains == {"omega": (10.0, 20.0, 40.0)}
    omega = next(r for r in space.ranges if r.param == "observer.omega")
    assert omega.base == pytest.approx(20.0)  # the geometric mean of the file's axes
    assert space.gains_at(space.base_params())[1]["omega"] == pytest.approx((10.0, 20.0, 40.0))
