"""Shared fixtures: the default model, an asymmetric one that exercises every term, random states.

**Ctrl-C as a terminal gives it.** A test run started from a background job of a shell without
job control (``make faults &`` in a script, ``nohup``) inherits SIGINT *ignored*; Python then
installs no handler, and every process the tests start inherits the ignored signal. The
interrupt and fault cases send SIGINT as a terminal's Ctrl-C: in such a run a command would
ignore it and run to its end, which the fault suite counts as lost data or a hang (it did, ten
cases of a full ``make faults`` started so), or, worse, as a recovery. So the run takes SIGINT as
a terminal session does: Python's own handler here, and the default disposition in its children
(an exec resets a handled signal to its default; an ignored one it keeps).
"""

from __future__ import annotations

import signal
from collections.abc import Iterator
from dataclasses import replace

import numpy as np
import pytest

from uvms import LinkParams, PlanarUVMS, UVMSParams

if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(autouse=True)
def _strict_floating_point() -> Iterator[None]:
    """Floating-point invalid operations, division by zero and overflow raise in Python code."""
    with np.errstate(all="raise", under="ignore"):
        yield


def asymmetric_params() -> UVMSParams:
    """Every parameter distinct and nothing symmetric, so that no term can hide behind a zero."""
    p = UVMSParams.default()
    vehicle = replace(
        p.vehicle,
        added_mass_x=31.0,
        added_mass_y=57.0,
        added_inertia_z=2.3,
        linear_damping_x=12.0,
        linear_damping_y=17.0,
        quadratic_damping_x=120.0,
        quadratic_damping_y=160.0,
    )
    link1 = LinkParams(
        length=0.9,
        mass=7.0,
        inertia=0.5,
        com=0.35,
        radius=0.06,
        added_mass_normal=9.0,
        added_mass_axial=0.9,
        added_inertia=0.6,
        drag_coefficient=1.1,
        joint_friction=0.4,
    )
    link2 = LinkParams(
        length=1.2,
        mass=5.0,
        inertia=0.7,
        com=0.7,
        radius=0.04,
        added_mass_normal=6.0,
        added_mass_axial=0.5,
        added_inertia=0.8,
        drag_coefficient=1.3,
        joint_friction=0.3,
    )
    arm = replace(p.arm, base_offset=(0.32, -0.11), links=(link1, link2))
    return replace(p, vehicle=vehicle, arm=arm)


@pytest.fixture(params=["default", "asymmetric"])
def model(request: pytest.FixtureRequest) -> PlanarUVMS:
    """The model with the default parameters, then with :func:`asymmetric_params`."""
    return PlanarUVMS(UVMSParams.default() if request.param == "default" else asymmetric_params())


def random_states(seed: int, n: int = 10) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n`` seeded random states: positions in [-5, 5] m, angles in [-π, π], rates in [-2, 2]."""
    rng = np.random.default_rng(seed)
    states = []
    for _ in range(n):
        q = np.concatenate([rng.uniform(-5, 5, 2), rng.uniform(-np.pi, np.pi, 3)])
        dq = rng.uniform(-2, 2, 5)
        states.append((q, dq))
    return states
