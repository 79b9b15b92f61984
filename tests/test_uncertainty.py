"""Uncertainty models of the controller's model: uniform, under, over, normal, with group weights."""

from __future__ import annotations

import numpy as np
import pytest

from uvms.params import (
    NORMAL_FLOOR,
    UNCERTAIN_FIELDS,
    UNCERTAIN_GROUPS,
    UncertaintyWeights,
    UVMSParams,
)
from uvms.scenario import planar_paper
from uvms.simulation.closed_loop import nominal_params

TRUE = UVMSParams.default()


def _factors(p: UVMSParams) -> dict[str, float]:
    out = {}
    for name in UNCERTAIN_FIELDS["vehicle"]:
        true = getattr(TRUE.vehicle, name)
        if true:
            out[f"vehicle.{name}"] = getattr(p.vehicle, name) / true
    for i, link in enumerate(p.arm.links):
        for name in UNCERTAIN_FIELDS["link"]:
            out[f"link{i}.{name}"] = getattr(link, name) / getattr(TRUE.arm.links[i], name)
    return out


def test_every_uncertain_field_is_in_exactly_one_group() -> None:
    for owner, names in UNCERTAIN_FIELDS.items():
        for name in names:
            groups = [g for g, members in UNCERTAIN_GROUPS.items() if name in members.get(owner, ())]
            assert len(groups) == 1, (owner, name, groups)


@pytest.mark.parametrize(("model", "factor"), [("under", 0.7), ("over", 1.3)])
def test_under_and_over_scale_every_parameter_alike(model: str, factor: float) -> None:
    factors = _factors(TRUE.perturbed(0.3, rng=1, model=model))
    assert factors
    assert all(k == pytest.approx(factor, rel=1e-15) for k in factors.values())
    assert TRUE.perturbed(0.3, rng=1, model=model) == TRUE.perturbed(0.3, rng=2, model=model)  # no draw


def test_uniform_stays_within_the_fraction_and_is_the_default() -> None:
    p = TRUE.perturbed(0.2, rng=3)
    assert p == TRUE.perturbed(0.2, rng=3, model="uniform")
    factors = np.array(list(_factors(p).values()))
    assert np.all(np.abs(factors - 1) <= 0.2)
    assert factors.min() < 1 < factors.max()  # too heavy for some parameters, too light for others


def test_normal_has_the_fraction_as_its_spread_and_keeps_every_parameter_positive() -> None:
    draws = np.array(
        [list(_factors(TRUE.perturbed(0.2, rng=s, model="normal")).values()) for s in range(300)]
    )
    assert draws.std() == pytest.approx(0.2, rel=0.05)
    assert draws.mean() == pytest.approx(1.0, abs=0.01)
    extreme = np.array(list(_factors(TRUE.perturbed(0.99, rng=0, model="normal")).values()))
    assert extreme.min() >= NORMAL_FLOOR


def test_weights_scale_the_fraction_per_group() -> None:
    weights = UncertaintyWeights(vehicle_inertia=0.0, added_mass=1.0, damping=2.0, links=0.5)
    factors = _factors(TRUE.perturbed(0.2, model="under", weights=weights))
    assert factors["vehicle.mass"] == 1.0
    assert factors["vehicle.added_mass_x"] == pytest.approx(0.8)
    assert factors["vehicle.quadratic_damping_x"] == pytest.approx(0.6)
    assert factors["link1.drag_coefficient"] == pytest.approx(0.6)
    assert factors["link0.mass"] == pytest.approx(0.9)


def test_the_scenario_chooses_the_model_of_the_nominal_parameters() -> None:
    under = nominal_params(planar_paper(uncertainty=0.5, uncertainty_model="under"), seed=0)
    assert under.vehicle.mass == pytest.approx(0.5 * TRUE.vehicle.mass)
    weighted = nominal_params(
        planar_paper(uncertainty=0.5, uncertainty_model="under", uncertainty_weights=(0.0, 1.0, 1.0, 1.0)),
        seed=0,
    )
    assert weighted.vehicle.mass == TRUE.vehicle.mass
    assert nominal_params(planar_paper(), seed=4) == nominal_params(
        planar_paper(uncertainty_model="uniform"), seed=4
    )


def test_bad_models_and_weights_are_refused_naming_them() -> None:
    with pytest.raises(ValueError, match="model = 'sideways': must be one of uniform, under, over, normal"):
        TRUE.perturbed(0.2, model="sideways")
    with pytest.raises(ValueError, match="uncertainty_model"):
        planar_paper(uncertainty_model="sideways")
    with pytest.raises(ValueError, match=r"uncertainty_weights\[2\] = -1"):
        planar_paper(uncertainty_weights=(1.0, 1.0, -1.0, 1.0))
    with pytest.raises(ValueError, match="damping"):
        UncertaintyWeights(damping=-0.5)
