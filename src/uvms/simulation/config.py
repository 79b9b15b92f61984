"""The closed-loop kernel's configuration: one record (:data:`CONFIG`) composed of its components'.

Each component of a run owns the record it hands to the kernel, read there by field name
(``c["steps"]["dt"]``):

- the controller its kernel index and per-axis gain rows (:data:`uvms.controllers.base.CONFIG`);
- the disturbance observer its gains (:data:`uvms.observers.disturbance.CONFIG`);
- the scenario's parts below: the time steps, the water (current and disturbance), the start, the
  sensor noise, the desired trajectory, the null-space term, the actuators and the settings of the
  measures.

:func:`uvms.simulation.closed_loop.pack_config` fills one :data:`CONFIG` record from a resolved run;
the sweeps fill an array of them, one per run.
"""

from __future__ import annotations

import numpy as np

from uvms.controllers.base import CONFIG as CONTROLLER
from uvms.observers.disturbance import CONFIG as OBSERVER
from uvms.scenario.trajectories import TRAJECTORY_SLOTS

__all__ = [
    "ACTUATORS",
    "CONFIG",
    "CONTROLLER",
    "MEASURES",
    "NOISE",
    "NULL_SPACE",
    "OBSERVER",
    "START",
    "STEPS",
    "TRAJECTORY",
    "WATER",
]

F8 = np.float64
I8 = np.int64

STEPS = np.dtype(
    [
        ("dt", F8),  # integration step [s]
        ("n_sub", I8),  # integration steps per control period
        ("n_ctrl", I8),  # control periods in the run
        ("log_every", I8),  # control periods per log row
        ("bound", F8),  # divergence bound on |q_i|, |q̇_i| [m, rad, m/s, rad/s]
    ]
)
"""The time steps of a run and its divergence bound."""

WATER = np.dtype(
    [
        ("current", F8, (2,)),  # ocean current (V_cx, V_cy), earth frame [m/s]
        ("tau_ext", F8, (5,)),  # external disturbance on (X, Y, N, τ1, τ2) [N, N m]
    ]
)
"""The water's action: the current and the constant external disturbance."""

START = np.dtype([("q0", F8, (5,)), ("dq0", F8, (5,))])
"""The initial state ``q(0)``, ``q̇(0)``."""

NOISE = np.dtype(
    [
        ("mean", F8, (5,)),  # mean of the error of the measured q
        ("std", F8, (5,)),  # its standard deviation
        ("velocity_std", F8, (5,)),  # standard deviation of the error of the measured q̇
        ("velocity", I8),  # 1 if q̇ is measured with noise (then one more draw per coordinate)
    ]
)
"""The sensor noise."""

TRAJECTORY = np.dtype([("kind", I8), ("c", F8, (TRAJECTORY_SLOTS,))])
"""The desired trajectory: its kernel index and parameters (:meth:`uvms.scenario.Trajectory.pack`)."""

NULL_SPACE = np.dtype(
    [
        ("mode", I8),  # 0 none, 1 damping, 2 damping + posture (uvms.scenario.NULL_MODES)
        ("damping", F8, (5,)),
        ("stiffness", F8, (5,)),
        ("posture", F8, (5,)),
    ]
)
"""The null-space term ``τ0 = −D q̇_m − K (q_m − q_posture)`` projected through ``I − Jᵀ J̄ᵀ``."""

ACTUATORS = np.dtype(
    [
        ("tau_max", F8, (5,)),  # saturation of each component of τ (inf: unlimited)
        ("lag", F8),  # first-order time constant [s] (0: ideal)
    ]
)
"""The actuators: saturation and lag."""

MEASURES = np.dtype(
    [
        ("settle_tol", F8),  # |e| band of the settling time [m]
        ("trace_every", I8),  # control periods per point of the error-norm trace
        ("hf_cutoff", F8),  # cutoff of the high-frequency share of τ [Hz] (NaN: not measured)
    ]
)
"""The settings of the measures."""

CONFIG = np.dtype(
    [
        ("steps", STEPS),
        ("water", WATER),
        ("start", START),
        ("noise", NOISE),
        ("trajectory", TRAJECTORY),
        ("controller", CONTROLLER),
        ("observer", OBSERVER),
        ("null_space", NULL_SPACE),
        ("actuators", ACTUATORS),
        ("measures", MEASURES),
    ]
)
"""The configuration of one run, one field per component."""
