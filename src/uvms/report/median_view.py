"""The leaderboard's 3-D views: each label's median run of a suite's first scenario, replayed.

A suite whose entries record their whole scenario (suite 2: ``suite[].scenario`` in
``benchmark.json``) can replay any run of it: for each label at its default gains, the run of the
median RMS over its completed seeds of the first scenario (the lower of the two middle ones for
an even count) is simulated again from its scenario (a drawn field at the run's own value, the
table's column) and seed with :func:`uvms.simulation.general.simulate_general`, and drawn by
:func:`uvms.report.view3d.fragment`. The replay must give the table's RMS bit for bit: a view whose
replay does not (a run the page cannot reproduce) is left out, and said so.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import markupsafe
import pandas as pd

from uvms import fields
from uvms.controllers import quiet_gains
from uvms.plots.motion import motion_of
from uvms.report.view3d import fragment
from uvms.scenario import GeneralScenario
from uvms.simulation.general import simulate_general

__all__ = ["MedianView", "median_run", "median_views"]


@dataclass(frozen=True)
class MedianView:
    """One label's view: the label, the run's seed index and RMS, the figure (None: left out, ``note``)."""

    label: str
    seed_index: int
    rms: float
    view: markupsafe.Markup | None
    note: str = ""


def median_run(runs: pd.DataFrame) -> pd.Series | None:
    """The completed run of the median RMS among ``runs`` (the lower middle one of an even count)."""
    done = runs[runs["completed"].astype(bool)].sort_values(["rms", "seed_index"], kind="stable")
    if done.empty:
        return None
    row: pd.Series = done.iloc[(len(done) - 1) // 2]
    return row


def median_views(doc: dict[str, Any], table: pd.DataFrame | None) -> list[MedianView]:
    """Each label's median run of the first scenario, replayed and drawn (none without the table).

    Only a document whose suite entries record their scenario (suite 2's) has them.
    """
    if table is None or not doc["suite"] or "scenario" not in doc["suite"][0]:
        return []
    entry = doc["suite"][0]
    base: GeneralScenario = fields.from_dict(GeneralScenario, entry["scenario"], "suite[0].scenario")
    drawn = list(entry.get("drawn") or {})
    out = []
    for label in doc["labels"]:
        runs = table[(table["scenario"] == entry["name"]) & (table["label"] == label) & ~table["tuned"]]
        run = median_run(runs)
        if run is None:
            continue
        scenario = base.replace(**{name: float(run[name]) for name in drawn})
        with quiet_gains():  # said once by the benchmark already
            result = simulate_general(scenario, label, seed=int(run["seed"]))
        j, rms = int(run["seed_index"]), float(run["rms"])
        if result.metrics.rms != rms:
            note = f"replayed RMS {result.metrics.rms:.6g} m is not the run's {rms:.6g} m: left out"
            out.append(MedianView(label, j, rms, None, note))
            continue
        title = f"{label}: {entry['name']}, seed index {j} (median RMS {rms * 1e3:.3g} mm)"
        element = "median-" + "".join(c if c.isalnum() else "-" for c in label)
        out.append(MedianView(label, j, rms, fragment(motion_of(result, title), element)))
    return out
