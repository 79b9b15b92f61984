"""Packing of a run (scenario, controller, observer) into the flat arrays of the closed-loop kernel.

The module that knows the layouts of

- the *configuration* ``C`` (float64): steps, current, disturbance, start, noise, path, gains,
  null-space term, actuators — see :func:`uvms.simulation.closed_loop.pack_config`;
- the *accumulators* ``OUT`` the kernel fills: error integrals, extrema, energy, total variation,
  reaching and settling times, the final state and the status;
- the *log* columns.

Integer settings are stored as floats (exact below 2^53). The accumulators begin with those of the
metrics, whose layout :mod:`uvms.metrics` owns; the simulation's own slots (status, final state,
log rows) follow them.
"""

from __future__ import annotations

from uvms import metrics as M

# --- configuration C ------------------------------------------------------------------------
DT = 0  # integration step [s]
N_SUB = 1  # integration steps per control period
N_CTRL = 2  # control periods in the run
LOG_EVERY = 3  # control periods per log row
BOUND = 4  # divergence bound on |q_i|, |q̇_i|
CURRENT = 5  # 2: ocean current [m/s]
TAU_EXT = 7  # 5: external disturbance
Q0 = 12  # 5
DQ0 = 17  # 5
NOISE_MEAN = 22  # 5
NOISE_STD = 27  # 5
VEL_STD = 32  # 5
VEL_NOISE = 37  # 1 if any velocity noise
TRAJ_KIND = 38
TRAJ = 39  # 6 trajectory parameters
CTRL = 45  # controller kernel index
GAINS = 46  # 2 x 8 per-axis gains, row-major
GAIN_ROW = 8
OBSERVER = 62  # 0 none, 1 disturbance observer
GAMMA = 63  # 2
COUPLING = 65  # 1 keeps the −(∂s/∂ė) s term of eq. 20
NULL_MODE = 66  # 0 none, 1 damping, 2 damping + posture
NULL_D = 67  # 5
NULL_K = 72  # 5
POSTURE = 77  # 5
TAU_MAX = 82  # 5 (inf = unlimited)
LAG = 87  # actuator time constant [s] (0 = ideal)
SETTLE_TOL = 88  # |e| band for the settling time [m]
TRACE_EVERY = 89  # control periods per point of the error-norm trace (sweeps, Fig. 5)
HF_CUTOFF = 90  # cutoff of the high-frequency share of τ [Hz]
CONFIG_SIZE = 91

# --- accumulators OUT -----------------------------------------------------------------------
# The metrics' accumulators come first; their layout is the metrics' own (uvms.metrics).
E2 = M.E2  # 2: ∫ e_i² dt on the true error (trapezoid over integration steps)
EMAX = M.EMAX  # 2: max |e_i|
EM2 = M.EM2  # 2: ∫ e_meas,i² dt (control samples)
EMMAX = M.EMMAX  # 2: max |e_meas,i|
ENERGY = M.ENERGY  # ∫ ‖τ‖² dt of the applied τ
TV = M.TV  # 5: Σ |Δτ_i| of the commanded τ
REACH = M.REACH  # 2: first time |s_i| <= Φ_i (−1: never)
SETTLE = M.SETTLE  # 2: time after which |e_i| <= tol
OBS2 = M.OBS2  # 2: ∫ τ̃_dis,i² dt (control samples)
IAE = M.IAE  # 2: ∫ |e_i| dt on the true error (trapezoid over integration steps)
PEAK2 = M.PEAK2  # max ‖τ‖² of the applied τ
HF2 = M.HF2  # Σ_i ∫ hp(τ_i)² dt of the commanded τ (control samples)
TAU2 = M.TAU2  # Σ_i ∫ τ_i² dt of the commanded τ (control samples)
T_END = M.T_END  # time reached [s]
STATUS = M.SIZE  # 0 completed, 1 diverged, 2 interrupted
Q_END = STATUS + 1  # 5: last finite state
DQ_END = Q_END + 5  # 5
ROWS = DQ_END + 5  # log rows written
OUT_SIZE = ROWS + 1

STATUS_OK = 0
STATUS_DIVERGED = 1
STATUS_INTERRUPTED = 2
STOP_POLL = 1024
"""Integration steps between two looks at the stop flag (about two milliseconds of work); the kernel
looks at the start of a control period, so at least once a period."""

# --- log columns ----------------------------------------------------------------------------
LOG_COLUMNS = (
    "t",
    "x", "y", "psi", "theta1", "theta2",
    "dx", "dy", "dpsi", "dtheta1", "dtheta2",
    "mu_x", "mu_y",
    "mu_d_x", "mu_d_y",
    "e_x", "e_y",
    "e_meas_x", "e_meas_y",
    "s_x", "s_y",
    "tau_X", "tau_Y", "tau_N", "tau_1", "tau_2",
    "tau_dis_hat_x", "tau_dis_hat_y",
    "tau_dis_x", "tau_dis_y",
    "V",
)  # fmt: skip
L_T = 0
L_Q = 1
L_DQ = 6
L_MU = 11
L_MU_D = 13
L_E = 15
L_E_MEAS = 17
L_S = 19
L_TAU = 21
L_TAU_HAT = 26
L_TAU_DIS = 28
L_V = 30
LOG_WIDTH = len(LOG_COLUMNS)
