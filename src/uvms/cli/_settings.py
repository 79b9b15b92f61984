"""The help of every option that sets a described setting. Generated: do not edit.

Written by ``python -m uvms.config.help_text`` from the single description (``uvms.fields`` over
``uvms.scenario.Scenario``, and the sweep fields ``uvms.sweeps.SWEEP_FIELDS``). A plain module, so
that ``uvms --help`` does not import the library; a test regenerates it and fails if it differs.
"""

RUN: dict[str, str] = {
    "uncertainty": "Parameter uncertainty fraction of the controller's model, 0 <= f < 1 [-]; the paper's 20 %.",
    "uncertainty_model": "How the controller's model is drawn: uniform (each parameter independently within ±f), under (all at 1 − f), over (all at 1 + f) or normal (relative std f); leave it out for uniform, the paper preset's reading.",
    "duration": "Simulated time [s]; the paper's 200.",
    "dt": "RK4 integration step [s].",
    "control_period": "Controller and observer sample period [s]; a whole multiple of dt.",
}
"""Help of the run options (``simulate``, ``compare``), by ``Scenario`` field."""

SWEEP: dict[str, str] = {
    "uncertainty": "Parameter uncertainty fraction of the controller's model, 0 <= f < 1 [-]; the paper's 20 %: A:B:N or a,b,c.",
    "current_speed": "Current speed along the base scenario's current [m/s]: A:B:N or a,b,c.",
    "disturbance_scale": "Disturbance scale: a factor on the base scenario's disturbance (and on its joints') [-]: A:B:N or a,b,c.",
    "noise_std": "Position noise std on x and y; the yaw's scales with it (0.2°/0.01 m) [m]: A:B:N or a,b,c.",
    "K": "Switching gain K of every controller [m/s²]: A:B:N or a,b,c.",
    "Phi": "Boundary layer Φ of every controller [unit of s]: A:B:N or a,b,c.",
    "Gamma": "Observer gain Γ of the disturbance observer [kg/s]: A:B:N or a,b,c.",
}
"""Help of the sweep fields that are options of ``uvms sweep`` (the shortcuts of ``--grid``)."""

CHOICES: dict[str, tuple[str, ...]] = {
    "controller": ("csmc", "ntsmc", "nftsmc", "ctc", "stsmc", "pid"),
    "observer": ("none", "do", "eso"),
}
"""The registered controllers (``uvms.controllers.REGISTRY``) and observers (uvms.observers)."""

DEFAULTS: dict[str, float] = {
    "paper_duration": 200.0,
    "spatial_duration": 60.0,
}
"""Defaults that depend on the scenario: the paper's and the spatial scenario's duration [s]."""
