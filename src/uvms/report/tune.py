"""The report's tuning-study section: a study's facts, its fair Table 1 and its Pareto figure.

:func:`tune_part` reads a ``tune.json`` (:func:`uvms.tune.result.load_tune`): every label at its tuned
and at its default gains on the held-out seeds, and ``pareto.png`` if it carries the study's
fingerprint (:func:`uvms.plots.pareto.tune_run_set`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uvms.plots.pareto import tune_run_set
from uvms.report.cells import Fig, Num, figure, fmt, gains, num, number

__all__ = ["TunePart", "TuneRow", "tune_part"]


@dataclass(frozen=True)
class TuneRow:
    """One line of the fair Table 1: a label at its tuned or its default gains, on the test seeds."""

    label: str
    which: str
    gains: list[tuple[str, str]]
    cells: list[Num]
    budget: str


@dataclass(frozen=True)
class TunePart:
    """The tuning study's section: its facts, the fair Table 1 and the Pareto figure."""

    facts: list[tuple[str, str]]
    rows: list[TuneRow]
    figure: Fig


def tune_part(folder: Path, data: dict[str, Any]) -> TunePart:
    """The fair Table 1 of a study (``tune.json``) and its Pareto figure."""
    budget = data["budget"]
    limits = ", ".join(f"{m} ≤ {fmt(v)}" for m, v in budget["limits"].items()) or "none"
    if budget.get("reference"):
        limits += f" (from {budget['reference']} at its default gains on the training seeds)"
    facts = [
        ("directory", f"{folder} (given with --tune)"),
        ("labels", ", ".join(data["labels"])),
        ("trials per label", fmt(data.get("trials"))),
        ("training / test seeds", f"{len(data.get('train_seeds', []))} / {len(data.get('test_seeds', []))}"),
        ("seed", fmt(data.get("seed"))),
        ("duration", f"{fmt(data.get('duration'))} s"),
        ("budget", limits),
        ("within budget in the search", ", ".join(budget.get("met_by", [])) or "no label"),
        ("objective", fmt(data.get("objective", "-"))),
    ]
    rows = []
    for label, entry in data["labels"].items():
        for which, r in (("tuned", entry), ("default", entry["default"])):
            cells = [
                num(number(r.get(name)), name, 4, label=label)
                for name in (
                    "test_rms",
                    "test_rms_x",
                    "test_rms_y",
                    "control_energy",
                    "hf_share",
                    "chattering",
                )
            ]
            miss = ", ".join(f"{m} +{100 * v:.3g} %" for m, v in (r.get("budget_miss") or {}).items())
            text = "yes" if r.get("within_budget") else f"no ({miss})" if miss else "no"
            diverged = f"; {r['diverged']} diverged" if r.get("diverged") else ""
            rows.append(TuneRow(label, which, gains(r.get("gains") or {}), cells, text + diverged))
    shown = figure(
        folder / "pareto.png" if folder.is_dir() else folder.with_name("pareto.png"),
        "Pareto: RMS against control energy of every trial",
        "Each trial of the search, per label: the mean RMS tracking error [mm] against the mean control "
        "energy [N² s] over the training seeds; filled within the budget, hollow over it; the square is "
        "the default gains, the star the chosen ones, the dashed line the energy limit.",
        f"uvms tune ... --out {folder} (it draws pareto.png)",
        (tune_run_set(data), "the study's tune.json"),
    )
    return TunePart(facts, rows, shown)
