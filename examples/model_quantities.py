"""The model on its own: mass matrix, task-space quantities and a passive drift in the current.

python examples/model_quantities.py
"""

from __future__ import annotations

import numpy as np

from uvms import PlanarUVMS, UVMSParams
from uvms.simulation import release


def main() -> None:
    params = UVMSParams.default()
    model = PlanarUVMS(params)
    q = np.array([-3.507, -0.707, 0.0, np.pi / 4, -np.pi / 4])  # x, y, ψ, θ1, θ2
    dq = np.array([0.1, 0.0, 0.05, 0.2, -0.1])
    print("end-effector [m]:", model.end_effector(q))
    print("mass matrix eigenvalues:", np.linalg.eigvalsh(model.mass_matrix(q)).round(3))
    ts = model.task_space(q, dq, current=(0.1, 0.2))
    print("task-space inertia Λ [kg]:\n", ts.Lambda.round(3))
    drift = release(params, duration=10.0, current=(0.1, 0.2))
    print(
        f"after 10 s in the current the vehicle moved {np.hypot(*(drift.q[-1, :2] - drift.q[0, :2])):.3f} m"
    )


if __name__ == "__main__":
    main()
