"""The leaderboard's radar: each metric normalised per scenario against the best row, drawn per label."""

from __future__ import annotations

from typing import Any

import pytest

from uvms.report.radar import MIN_SCENARIOS, radar_figures, scores


def _row(
    scenario: str, label: str, rms: float | None, energy: float | None, completed: int
) -> dict[str, Any]:
    return {
        "scenario": scenario,
        "label": label,
        "tuned": False,
        "rms": rms,
        "control_energy": energy,
        "completed": completed,
        "seeds": 4,
    }


def _doc(names: list[str]) -> dict[str, Any]:
    rows = []
    for name in names:
        rows += [_row(name, "a", 1.0, 10.0, 4), _row(name, "b", 4.0, 5.0, 2)]
    rows.append(_row(names[0], "c", None, None, 0))  # nothing completed in the first scenario
    return {"suite": [{"name": n} for n in names], "rows": rows}


def test_each_metric_scores_the_best_rows_value_over_its_own() -> None:
    names, got = scores(_doc(["s1", "s2", "s3"]))
    assert names == ["s1", "s2", "s3"]
    assert got["a"] == {"rms": [1.0] * 3, "control_energy": [0.5] * 3, "completed": [1.0] * 3}
    assert got["b"] == {"rms": [0.25] * 3, "control_energy": [1.0] * 3, "completed": [0.5] * 3}
    # no median scores 0, and a label absent from a scenario scores 0 there too
    assert got["c"] == {"rms": [0.0] * 3, "control_energy": [0.0] * 3, "completed": [0.0] * 3}


def test_a_radar_per_label_from_three_scenarios_on() -> None:
    assert radar_figures(_doc(["s1", "s2"])) == []  # two spokes draw no area
    figures = radar_figures(_doc(["s1", "s2", "s3"]))
    assert MIN_SCENARIOS == 3
    assert [f.key for f in figures] == ["a", "b", "c"]
    for figure in figures:
        assert figure.uri.startswith("data:image/png;base64,iVBORw0KGgo")  # a PNG's signature


@pytest.mark.parametrize("tuned", [True, False])
def test_a_tuned_row_is_its_own_radar(tuned: bool) -> None:
    doc = _doc(["s1", "s2", "s3"])
    doc["rows"][0]["tuned"] = tuned
    _, got = scores(doc)
    assert ("a (tuned)" in got) is tuned
