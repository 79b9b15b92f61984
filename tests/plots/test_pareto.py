"""The Pareto figure of a tuning study: its front, and the figure drawn from a tune.json."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from uvms.atomic import write_json_checked
from uvms.plots.pareto import _front, pareto, write_pareto


def test_the_front_keeps_the_points_no_other_beats_on_both_coordinates() -> None:
    points = [(3.0, 1.0), (1.0, 5.0), (2.0, 2.0), (2.5, 3.0), (4.0, 1.0), (1.5, 5.0)]
    assert _front(points) == [(1.0, 5.0), (2.0, 2.0), (3.0, 1.0)]
    assert _front([]) == []


def _result() -> dict[str, Any]:
    def trials(scale: float) -> list[dict[str, Any]]:
        return [
            {"number": n, "rms": scale * (n + 1) * 1e-3, "control_energy": 100.0 / (n + 1), "hf_share": None,
             "feasible": n % 2 == 0, "params": {}}
            for n in range(6)
        ]  # fmt: skip

    labels = {label: {"trials": trials(s), "trial": 2} for label, s in (("csmc", 1.0), ("nftsmc+do", 0.1))}
    labels["csmc"]["trials"][3]["rms"] = None  # a diverged trial without a finite RMS is left out
    return {"labels": labels, "budget": {"limits": {"control_energy": 40.0}}, "seed": 0, "versions": {}}


def test_one_panel_per_label_with_every_finite_trial(tmp_path: Path) -> None:
    fig = pareto(_result())
    axes = fig.get_axes()
    assert [ax.get_title() for ax in axes] == ["CSMC", "NFTSMC+DO"]
    drawn = sum(len(c.get_offsets()) for c in axes[0].collections)
    assert drawn == 5 + 2  # five finite trials, the default (trial 0) and the chosen one
    write_json_checked(tmp_path / "tune.json", _result())
    png, svg = write_pareto(tmp_path)
    assert png.name == "pareto.png"
    assert png.stat().st_size > 0
    assert svg.is_file()
