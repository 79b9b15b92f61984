"""``uvms identify``: the library's fit from the command line, and every bad input as one line, exit 1."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from tests.identify.helpers import SETTINGS, small_model
from tests.identify.test_fit import TRUE, logs
from uvms.cli import app
from uvms.models.files import to_toml


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The small model (start values) as a model file, and three logs made on the true one as CSV."""
    folder = tmp_path_factory.mktemp("identify")
    (folder / "small.toml").write_text(to_toml(small_model()), encoding="utf-8")
    for log in logs():
        q, _, _ = log.trajectory.evaluate(log.t)
        frame = pd.DataFrame({"t": log.t, "roll_deg": log.roll, "pitch_deg": log.pitch, "angle": q[:, 0]})
        frame.to_csv(folder / f"{log.name}.csv", index=False, float_format="%.17g")
    return folder


def invoke(folder: Path, *extra: str) -> object:
    args = [
        "identify", str(folder / "small.toml"), "--train", str(folder / "log[01].csv"),
        "--joint", "link=angle", "--dt", str(SETTINGS.dt), "--settle", str(SETTINGS.settle),
        "--start", "level", "--smoothing", "cubic", "--workers", "1", *extra,
    ]  # fmt: skip
    return CliRunner().invoke(app, args, terminal_width=100)


PARAMS = (
    "--param",
    "bodies.vehicle.cob[0]=0:-0.02:0.03",
    "--param",
    "bodies.vehicle.linear_damping[4]=1.2:0.1:2",
)


def test_identify_recovers_the_values_and_writes_the_result(files: Path, tmp_path: Path) -> None:
    out = tmp_path / "fit"
    result = invoke(files, *PARAMS, "--test", str(files / "log2.csv"), "--out", str(out), "--json")
    assert result.exit_code == 0, result.output  # type: ignore[attr-defined]
    printed = json.loads(result.stdout)  # type: ignore[attr-defined]
    stored = json.loads((out / "identify.json").read_text())
    for path, value in TRUE.items():
        assert stored["fitted"][path]["value"] == pytest.approx(value, abs=1e-6)
        assert printed["fitted"][path]["value"] == stored["fitted"][path]["value"]
    assert stored["split"] == {"train": ["log0", "log1"], "test": ["log2"]}
    assert stored["summary"]["test_median_pitch_rmse_deg"] < 1e-4


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (("--param", "bodies.vehicle.cobb[0]=0:-1:1"), "Body has no field 'cobb'; did you mean 'cob'?"),
        (
            ("--param", "bodies.vehicle.cob[0]=0.5:-0.02:0.02"),
            "start 0.5 is outside its bounds [-0.02, 0.02]",
        ),
        (("--param", "bodies.vehicle.cob[2]=:0:1"), "start -0.1 is outside its bounds [0, 1]"),
        (("--param", "bodies.vehicle.cob[0]=0:-1"), "must be PATH=START:LOWER:UPPER"),
        ((*PARAMS, "--test", "LOG1"), "is also a training log"),
        ((*PARAMS, "--test", "nothing*.csv"), "matches no file"),
        ((*PARAMS, "--joint", "elbow=angle"), "has no such joint"),
        ((*PARAMS, "--offset", "elbow=1"), "'elbow': the model 'small' has no such joint"),
        ((*PARAMS, "--offset", "link=x"), "'x' is not a number"),
        ((*PARAMS, "--pitch", "theta"), "no column 'theta'"),
    ],
)
def test_bad_input_is_one_line_before_any_work(files: Path, extra: tuple[str, ...], message: str) -> None:
    extra = tuple(str(files / "log1.csv") if e == "LOG1" else e for e in extra)
    result = invoke(files, *extra)
    assert result.exit_code == 1, result.output  # type: ignore[attr-defined]
    lines = result.output.strip().splitlines()  # type: ignore[attr-defined]
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: ")
    assert message in lines[0]
    assert "Traceback" not in result.output  # type: ignore[attr-defined]
