"""The old ``Spatial*`` and ``*_spatial`` names are thin aliases of the one path (issue 20).

Users' scripts import them (docs of earlier versions show them): each must be the very object
of its new name, so that nothing can drift between the two.
"""

from __future__ import annotations

import importlib

import pytest

import uvms.scenario
import uvms.scenario.general
import uvms.scenario.paths
import uvms.simulation.general
import uvms.simulation.kernel

ALIASES = [
    (uvms.scenario, "SpatialScenario", "GeneralScenario"),
    (uvms.scenario.general, "SpatialScenario", "GeneralScenario"),
    (uvms.scenario.paths, "SpatialPath", "GeneralPath"),
    (uvms.simulation.general, "SpatialRun", "GeneralRun"),
    (uvms.simulation.general, "simulate_spatial", "simulate_general"),
    (uvms.simulation.general, "run_spatial", "run_general"),
    (uvms.simulation.general, "resolve_spatial", "resolve_general"),
    (uvms.simulation.general, "pack_spatial", "pack_general"),
]


@pytest.mark.parametrize(("module", "old", "new"), ALIASES, ids=[a[1] + "-" + a[0].__name__ for a in ALIASES])
def test_an_old_name_is_its_new_names_object(module: object, old: str, new: str) -> None:
    assert getattr(module, old) is getattr(module, new)
    assert old in module.__all__  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("uvms.scenario.spatial_scenario", uvms.scenario.general),
        ("uvms.simulation.spatial", uvms.simulation.general),
        ("uvms.simulation.spatial_kernel", uvms.simulation.kernel),
    ],
)
def test_an_old_module_path_is_the_new_module(old: str, new: object) -> None:
    assert importlib.import_module(old) is new
    names = {"uvms.simulation.spatial": "simulate_spatial", "uvms.simulation.spatial_kernel": "run"}
    name = names.get(old, "perturbed_spec")
    namespace: dict[str, object] = {}
    exec(f"from {old} import {name}", namespace)  # the form users' scripts have
    assert namespace[name] is getattr(new, name)
