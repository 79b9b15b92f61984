"""One comparison for every scenario: the paper's is its general form, placed by its protocol.

``uvms.compare`` runs every scenario through the general face; the paper's planar scenario is
run as its :meth:`~uvms.scenario.Scenario.to_general`, its gains objects by name. Held here:
the planar scenario's comparison is its general form's to the last bit, whatever form its gains
are given in; the paper's protocol (Table 1 beside the rows, ``table1.json``, its labels) follows
the scenario's ``uncertainty_draw``, not its type; and every run records its gains by name in
the form that packs back to the kernel's rows.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

from uvms.comparison import compare, default_labels, follows_paper, loop_of
from uvms.controllers import REGISTRY, CSMCGains
from uvms.controllers.base import by_name, pack_axes
from uvms.observers import DOGains
from uvms.paper import TABLE1
from uvms.scenario import paper, spatial
from uvms.simulation.general import resolve_general

SHORT = 0.5
"""Simulated time of each run [s]: enough for the comparison's rows to differ by label."""


def test_the_papers_protocol_is_its_draw_not_its_type() -> None:
    planar = paper(duration=SHORT)
    general = planar.to_general()
    assert follows_paper(planar)
    assert follows_paper(general)
    assert follows_paper(general.to_dict())
    assert not follows_paper(spatial())
    assert not follows_paper(spatial().to_dict())
    paper_loop, other = loop_of(general), loop_of(spatial())
    assert paper_loop.table == "table1.json"
    assert paper_loop.reference == TABLE1
    assert paper_loop.labels == default_labels("paper") == tuple(TABLE1)
    assert other.table == "spatial.json"
    assert other.reference == {}


def test_the_planar_scenarios_comparison_is_its_general_forms_bit_for_bit() -> None:
    """The planar scenario and its general form, gains as objects and by name: one set of runs."""
    planar = paper(duration=SHORT)
    gains = CSMCGains(K=(3.0, 2.5))
    observer = DOGains(Gamma=(150.0, 120.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = compare(planar, ["csmc", "nftsmc+do"], seed=3, gains={"csmc": gains}, observer_gains=observer)
        b = compare(
            planar.to_general(),
            ["csmc", "nftsmc+do"],
            seed=3,
            gains={"csmc": by_name(gains)},
            observer_gains={"do": by_name(observer)},
        )
    for x, y in zip(a.results, b.results, strict=True):
        assert np.array_equal(x.log, y.log)
    assert pd.DataFrame(a.rows()).equals(pd.DataFrame(b.rows()))  # NaN (a time never reached) alike
    assert all(r["paper_rms_x"] == TABLE1[r["label"]]["rms_x"] for r in a.rows())
    # the settings were used: another Γ gives another run
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = compare(planar, ["nftsmc+do"], seed=3, observer_gains=DOGains(Gamma=(50.0, 50.0)))
    assert not np.array_equal(c.results[0].log, a.results[1].log)


def test_an_observer_gains_object_of_no_observer_is_refused() -> None:
    with pytest.raises(ValueError, match="observer_gains = a CSMCGains: must map observer keys"):
        compare(paper(duration=SHORT), ["csmc"], observer_gains=CSMCGains())


@pytest.mark.parametrize("scenario", [paper(duration=SHORT).to_general(), spatial(duration=SHORT)])
@pytest.mark.parametrize("controller", ["csmc", "nftsmc", "stsmc"])
def test_the_gains_by_name_pack_to_the_kernels_rows(scenario: object, controller: str) -> None:
    """``gain_values`` (what ``run.json`` records) holds every field and packs to ``gains``."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = resolve_general(scenario, controller)  # type: ignore[arg-type]
        gains_type = REGISTRY[controller].gains
        assert set(run.gain_values) == set(gains_type.__dataclass_fields__)
        packed = pack_axes(gains_type, run.gain_values, run.scenario.task_dim, "gains")
    assert np.array_equal(packed, run.gains)


def test_every_row_holds_every_measure_its_machine_has_and_none_it_lacks() -> None:
    """The paper's rows hold the general ones' measures too; no row holds a quantity its machine lacks."""
    from uvms.comparison import ROW_KEYS
    from uvms.metrics import FREE_BASE_MEASURES, PAPER_METRICS, THRUSTER_MEASURES

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        planar = compare(paper(duration=SHORT), ["csmc"], seed=1)
        vehicle = compare(spatial(duration=SHORT), ["csmc"], seed=1)
    (row,), (afloat,) = planar.rows(), vehicle.rows()
    assert set(PAPER_METRICS) <= set(row)
    assert {"e_max", "tau_rms", "max_posture_deviation_deg", "effort_saturation_share"} <= set(row)
    assert not set(THRUSTER_MEASURES + FREE_BASE_MEASURES) & set(row)  # direct actuation, a planar base
    assert set(THRUSTER_MEASURES + FREE_BASE_MEASURES) <= set(afloat)
    measured = planar.results[0].metrics.to_dict()  # the run measured them all: 0 where it lacks them
    assert all(measured[name] == 0 for name in THRUSTER_MEASURES + FREE_BASE_MEASURES)
    shown = [k for k in ROW_KEYS if k in row]
    np.testing.assert_equal([row[k] for k in shown], [measured[k] for k in shown])  # NaN alike
