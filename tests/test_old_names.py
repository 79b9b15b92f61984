"""The old ``Spatial*``, ``*_spatial`` and ``spatial_*`` names are thin aliases of the one path (issue 20).

Users' scripts import them (docs of earlier versions show them): each must be the very object
of its new name, so that nothing can drift between the two.
"""

from __future__ import annotations

import importlib

import pytest

import uvms.io
import uvms.scenario
import uvms.scenario.from_planar
import uvms.scenario.general
import uvms.scenario.paths
import uvms.simulation.general
import uvms.simulation.kernel
import uvms.simulation.one_loop
import uvms.sweeps.base
import uvms.sweeps.loops

ALIASES = [
    (uvms.scenario, "SpatialScenario", "GeneralScenario"),
    (uvms.scenario.general, "SpatialScenario", "GeneralScenario"),
    (uvms.scenario.paths, "SpatialPath", "GeneralPath"),
    (uvms.simulation.general, "SpatialRun", "GeneralRun"),
    (uvms.simulation.general, "simulate_spatial", "simulate_general"),
    (uvms.simulation.general, "run_spatial", "run_general"),
    (uvms.simulation.general, "resolve_spatial", "resolve_general"),
    (uvms.simulation.general, "pack_spatial", "pack_general"),
    (uvms.sweeps.loops, "spatial_gains", "point_gains"),
    (uvms.sweeps.loops, "spatial_row", "result_row"),
    (uvms.sweeps.loops, "run_spatial_runs", "run_resolved"),
    (uvms.sweeps.base, "spatial_base", "general_base_scenario"),
    (uvms.sweeps.base, "spatial_plain_config", "general_plain_config"),
    (uvms.io, "load_spatial_comparison", "load_comparison_rows"),
    (uvms.simulation.one_loop, "spatial_run", "general_run_of"),
    (uvms.scenario.from_planar, "spatial_of", "general_scenario_of"),
]

UNLISTED = [
    (uvms.sweeps.loops, "spatial_gamma", "point_gamma"),
    (uvms.sweeps.loops, "spatial_observer_settings", "point_observer_settings"),
    (uvms.sweeps.loops, "spatial_observer_gain", "observer_gain_form"),
    (uvms.io, "is_spatial_run", "is_general_run"),
    (uvms.io, "read_spatial_run", "read_general_run"),
    (uvms.scenario.Scenario, "to_spatial", "to_general"),
    (uvms.scenario.GeneralScenario, "to_spatial", "to_general"),
]
"""Old names their module never listed in ``__all__`` (helpers, methods): aliases all the same."""


@pytest.mark.parametrize(("module", "old", "new"), ALIASES, ids=[a[1] + "-" + a[0].__name__ for a in ALIASES])
def test_an_old_name_is_its_new_names_object(module: object, old: str, new: str) -> None:
    assert getattr(module, old) is getattr(module, new)
    assert old in module.__all__  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    ("owner", "old", "new"), UNLISTED, ids=[a[1] + "-" + a[0].__name__ for a in UNLISTED]
)
def test_an_unlisted_old_name_is_its_new_names_object(owner: object, old: str, new: str) -> None:
    assert getattr(owner, old) is getattr(owner, new)


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("uvms.scenario.spatial_scenario", uvms.scenario.general),
        ("uvms.simulation.spatial", uvms.simulation.general),
        ("uvms.simulation.spatial_kernel", uvms.simulation.kernel),
        ("uvms.scenario.to_spatial", uvms.scenario.from_planar),
    ],
)
def test_an_old_module_path_is_the_new_module(old: str, new: object) -> None:
    assert importlib.import_module(old) is new
    names = {
        "uvms.simulation.spatial": "simulate_spatial",
        "uvms.simulation.spatial_kernel": "run",
        "uvms.scenario.to_spatial": "spatial_of",
    }
    name = names.get(old, "perturbed_spec")
    namespace: dict[str, object] = {}
    exec(f"from {old} import {name}", namespace)  # the form users' scripts have
    assert namespace[name] is getattr(new, name)
