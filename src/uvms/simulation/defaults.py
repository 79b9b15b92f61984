"""What a run takes from its machine for what it leaves out: the gains, Γ, the observer's form, the coupling.

One table, :data:`MACHINE_DEFAULTS`, one entry per machine family, keyed by the machine's name
(:attr:`uvms.models.ModelSpec.name`: a preset's, or the name a spec was given); a machine without
an entry takes :data:`SPATIAL`. The paper's family, ``paper-planar`` (the preset, and every
:func:`~uvms.models.from_planar_params` machine, which bears that name unless told otherwise:
what :meth:`uvms.scenario.Scenario.to_general` makes of other parameters), takes :data:`PAPER`:
the paper's gains (the controllers' gains types' own defaults), the observer's diagonal form with
:class:`~uvms.observers.DOGains`' Γ and coupling. So the general face on the paper's machine runs
the planar face's run bit for bit (``tests/simulation/test_one_loop.py``).
:func:`uvms.simulation.general.resolve_general` reads it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from uvms.observers import DOGains
from uvms.scenario.general import (
    SPATIAL_GAINS,
    SPATIAL_OBSERVER_GAMMA,
    SPATIAL_OBSERVER_GAMMA_ORIENTATION,
    SPATIAL_ORIENTATION_GAINS,
)

__all__ = ["MACHINE_DEFAULTS", "PAPER", "SPATIAL", "MachineDefaults", "machine_defaults"]


@dataclass(frozen=True)
class MachineDefaults:
    """The defaults of a run on one machine family (each used where the run leaves the setting out)."""

    gains: Mapping[str, Mapping[str, Any]]
    """Per controller, per gain name: one number (every position axis); a name left out takes the
    gains type's own default."""
    orientation_gains: Mapping[str, Mapping[str, Any]]
    """The same on a pose task's orientation rows (3-5)."""
    observer_gamma: tuple[float, ...]
    """The diagonal form's Γ per position axis (x, y, z) [kg/s]."""
    observer_gamma_orientation: tuple[float, float, float]
    """The diagonal form's Γ on a pose task's orientation rows [kg m²/s]."""
    observer_gain: str | None
    """The observer gain's form (:data:`uvms.observers.do.GAIN_MODES`); None: by the task
    (:func:`uvms.simulation.general.default_observer_gain`)."""
    coupling: bool
    """Keep the observer's −(∂s/∂ė) ∘ s term (eq. 20)."""


SPATIAL = MachineDefaults(
    gains=SPATIAL_GAINS,
    orientation_gains=SPATIAL_ORIENTATION_GAINS,
    observer_gamma=SPATIAL_OBSERVER_GAMMA,
    observer_gamma_orientation=SPATIAL_OBSERVER_GAMMA_ORIENTATION,
    observer_gain=None,
    coupling=True,
)
"""The general machines' defaults (tuned on :func:`uvms.scenario.spatial`, docs/spatial.md)."""

_DO = DOGains()
PAPER = MachineDefaults(
    gains={},
    orientation_gains={},
    observer_gamma=(*_DO.Gamma, _DO.Gamma[0]),  # z (a 3-axis task on the plane) as x
    observer_gamma_orientation=SPATIAL_OBSERVER_GAMMA_ORIENTATION,
    observer_gain="diagonal",
    coupling=_DO.coupling,
)
"""The paper's: its gains (the gains types' defaults), Γ = 200 kg/s per axis, the coupling, the
diagonal form (Table 1's runs)."""

MACHINE_DEFAULTS: Mapping[str, MachineDefaults] = {"paper-planar": PAPER}
"""Machine name → its family's defaults; every other machine takes :data:`SPATIAL`."""


def machine_defaults(machine: str) -> MachineDefaults:
    """The defaults of the machine named ``machine`` (:data:`MACHINE_DEFAULTS`, else :data:`SPATIAL`)."""
    return MACHINE_DEFAULTS.get(machine, SPATIAL)
