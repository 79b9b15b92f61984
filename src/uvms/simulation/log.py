"""The one log schema: every run's log names each quantity once (:data:`SCHEMA`), whatever machine.

The closed loops and the replay log the same quantities; a run's ``run.parquet`` (and a result's
frame) has one column per component, named ``<quantity>_<component>`` (``q_theta1``, ``nu_u``,
``tau_cmd_yaw``, ``e_x``), or ``<quantity>`` alone for a scalar (``t``, ``V``). The symbols are
Fossen's (2011) and the paper's:

============  ==========  ============================  ==================================================
name          symbol      unit                          meaning
============  ==========  ============================  ==================================================
t             t           s                             time of the sample (start of a control period)
q             q = (η, θ)  m, rad (quaternion -)         configuration: the base's pose, then the joints
nu            ν           m/s, rad/s                    velocity: the base's (a free base's body-frame
                                                        ν = (u, v, w, p, q, r); a planar base's ẋ, ẏ, ψ̇),
                                                        then the joint rates θ̇
mu            μ           m                             true end-effector position, earth frame (NED)
mu_d          μ_d         m                             desired end-effector position
e             e = μ_d−μ   m; rad (orientation rows)     true task error per task axis
e_meas        e_m         m; rad                        task error the controller saw (measured)
s             s           m (m/s for CSMC)              sliding variable per task axis
tau_cmd       τ_cmd       N, N m                        commanded generalized force (per velocity)
tau           τ           N, N m                        applied generalized force: what the plant got
                                                        (after lag and limits; in a replay the torques
                                                        the prescribed joints needed)
tau_hold      τ_hold      N, N m                        force a replay's hold put on held base coordinates
tau_dis       τ_dis       N; N m                        lumped task-space disturbance Λ̂ μ̈ + N̂_μ − F_μ
tau_dis_hat   τ̂_dis       N; N m                        the observer's estimate of τ_dis (19)
thrust_cmd    T_cmd       N                             allocated (limited) thrust per thruster
thrust        T           N                             achieved thrust (after the lag)
roll_deg      φ           deg                           the base's roll (ZYX angles, R = R_z R_y R_x)
pitch_deg     θ           deg                           the base's pitch
yaw_deg       ψ           deg                           the base's yaw
V             V           m² (and N²)                   Lyapunov function ½ sᵀs + ½ τ̃ᵀτ̃ (26)
============  ==========  ============================  ==================================================

Components are named by the machine's coordinates (:func:`coordinate_names`): ``paper-planar``'s
``x, y, yaw, link1, link2`` (a planar run folder of before named its joints ``theta1, theta2``); a
free base's ``x, y, z, qw, qx, qy, qz`` and ν's
``u, v, w, p, q, r``; joints by their body's name. The generalized forces take the name of the
velocity they act along (``tau_cmd_x`` is the force along x [N], ``tau_cmd_yaw`` the moment about
z [N m]). Task axes are ``x, y, z`` and a pose task's ``ox, oy, oz``; thrusters by their name.

**Old files.** Logs written before this schema named some quantities twice (the planar ``dq``
and ``tau``, the general ``v``, ``tau_ach``, ``tau_hat``, roll in rad). They keep loading:
:func:`upgrade`, applied by the one reader (:func:`uvms.io.load_log`), renames their columns by
:data:`ALIASES` (converting the units where they differ). The map is applied on read, never on
write, because the files are checksummed records of a run and a copy rewritten in place would no
longer be what the run wrote; and it is safe to apply to any file, because no new name is an old
name of another quantity (the old planar names are renamed only in a log that has the old
planar columns ``theta1`` and ``dx``).

The kernel's record (:data:`uvms.simulation.kernel.LOG`) keeps its compiled field names
(``v``, ``tau_ach``, ``tau_hat``); the names are given at the Python face, once:
:func:`general_frame`, every run's ``run.parquet`` (:meth:`uvms.simulation.result.Result.log_frame`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

    from uvms.models import ModelSpec

__all__ = [
    "ALIASES",
    "SCHEMA",
    "TASK_AXES",
    "Quantity",
    "columns_of",
    "general_frame",
    "quantity_of",
    "units",
    "upgrade",
]

F8 = np.float64


class Quantity(NamedTuple):
    """One logged quantity: its symbol, its unit and what it is."""

    symbol: str
    unit: str
    meaning: str


SCHEMA: Mapping[str, Quantity] = {
    "t": Quantity("t", "s", "time of the sample"),
    "q": Quantity("q", "m, rad (quaternion -)", "configuration: base pose, then joints"),
    "nu": Quantity("ν", "m/s, rad/s", "velocity: base's, then joint rates"),
    "mu": Quantity("μ", "m", "true end-effector position, earth frame"),
    "mu_d": Quantity("μ_d", "m", "desired end-effector position, earth frame"),
    "e": Quantity("e", "m; rad on orientation rows", "true task error μ_d − μ"),
    "e_meas": Quantity("e_m", "m; rad on orientation rows", "measured task error"),
    "s": Quantity("s", "controller's unit (m for the terminal surfaces, m/s for CSMC)", "sliding variable"),
    "tau_cmd": Quantity("τ_cmd", "N, N m", "commanded generalized force"),
    "tau": Quantity("τ", "N, N m", "applied generalized force (after lag and limits)"),
    "tau_hold": Quantity("τ_hold", "N, N m", "a replay's hold force on held base coordinates"),
    "tau_dis": Quantity("τ_dis", "N; N m", "lumped task-space disturbance seen by the observer"),
    "tau_dis_hat": Quantity("τ̂_dis", "N; N m", "observer's estimate of τ_dis (19)"),
    "thrust_cmd": Quantity("T_cmd", "N", "allocated (limited) thrust"),
    "thrust": Quantity("T", "N", "achieved thrust (after the lag)"),
    "roll_deg": Quantity("φ", "deg", "base roll (ZYX angles)"),
    "pitch_deg": Quantity("θ", "deg", "base pitch (ZYX angles)"),
    "yaw_deg": Quantity("ψ", "deg", "base yaw (ZYX angles)"),
    "V": Quantity("V", "-", "Lyapunov function ½ sᵀs + ½ τ̃ᵀτ̃ (26)"),
}
"""Every quantity a log may hold, by its one name (the table of the module's docstring)."""

SCALARS = frozenset({"t", "V", "roll_deg", "pitch_deg", "yaw_deg"})
"""The quantities that are one column (no component)."""

TASK_AXES = ("x", "y", "z", "ox", "oy", "oz")
"""Components of the task-space quantities: position x, y, z [m], a pose task's e_o [rad]."""

DEG = 180.0 / math.pi

ALIASES: Mapping[str, tuple[str, float]] = {
    # the general loop's and the replay's (prefixes: any component)
    "v_": ("nu_", 1.0),
    "tau_ach_": ("tau_", 1.0),
    "tau_hat_": ("tau_dis_hat_", 1.0),
    "roll": ("roll_deg", DEG),
    "pitch": ("pitch_deg", DEG),
}
"""Old column name (or prefix, ending in ``_``) → (schema name, factor to the schema's unit)."""

PLANAR_ALIASES: Mapping[str, str] = {
    "x": "q_x",
    "y": "q_y",
    "psi": "q_yaw",
    "theta1": "q_theta1",
    "theta2": "q_theta2",
    "dx": "nu_x",
    "dy": "nu_y",
    "dpsi": "nu_yaw",
    "dtheta1": "nu_theta1",
    "dtheta2": "nu_theta2",
    "tau_X": "tau_cmd_x",
    "tau_Y": "tau_cmd_y",
    "tau_N": "tau_cmd_yaw",
    "tau_1": "tau_cmd_theta1",
    "tau_2": "tau_cmd_theta2",
}
"""The planar loop's old names (exact), renamed only in a log with the old ``theta1`` and ``dx``."""


def quantity_of(column: str) -> str | None:
    """The schema quantity a column holds (``"tau_dis_hat_x"`` → ``"tau_dis_hat"``); None if none.

    A scalar's column is its name; a vector's is ``<quantity>_<component>``, the longest
    quantity that fits.
    """
    if column in SCALARS:
        return column
    fits = [n for n in SCHEMA if n not in SCALARS and column.startswith(n + "_") and len(column) > len(n) + 1]
    return max(fits, key=len) if fits else None


def columns_of(columns: Iterable[str], quantity: str) -> list[str]:
    """The columns of ``quantity`` among ``columns``, in their order (``q`` → ``q_x, q_y, …``)."""
    return [c for c in columns if quantity_of(c) == quantity]


def units(columns: Iterable[str]) -> dict[str, str]:
    """Each column's unit, by its quantity (:data:`SCHEMA`)."""
    out: dict[str, str] = {}
    for c in columns:
        q = quantity_of(c)
        if q is None:
            raise ValueError(f"log column {c!r}: not a quantity of the log schema ({', '.join(SCHEMA)})")
        out[c] = SCHEMA[q].unit
    return out


def old_name(column: str, planar: bool) -> tuple[str, float] | None:
    """The schema name of an old column and the factor to its unit; None if ``column`` is not old."""
    if planar and column in PLANAR_ALIASES:
        return PLANAR_ALIASES[column], 1.0
    if column in ALIASES:
        return ALIASES[column]
    for old, (new, factor) in ALIASES.items():
        if old.endswith("_") and column.startswith(old) and len(column) > len(old):
            return new + column[len(old) :], factor
    return None


def upgrade(frame: pd.DataFrame) -> pd.DataFrame:
    """A stored log with every column by its schema name: old names renamed (:data:`ALIASES`).

    ``frame`` itself if it has no old name (every file this version writes); else a copy with
    the old columns renamed and converted to the schema's unit (roll in rad → ``roll_deg``).
    The old planar names are renamed only in a log with the old planar columns ``theta1`` and
    ``dx``.
    """
    planar = "theta1" in frame.columns and "dx" in frame.columns
    renames: dict[str, str] = {}
    factors: dict[str, float] = {}
    for c in frame.columns:
        found = old_name(str(c), planar)
        if found is not None:
            renames[str(c)] = found[0]
            if found[1] != 1.0:
                factors[found[0]] = found[1]
    if not renames:
        return frame
    out = frame.rename(columns=renames)
    for c, f in factors.items():
        out[c] = out[c] * f
    return out


def coordinate_names(spec: ModelSpec) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Names of ``q``'s and ``ν``'s entries: the base's, then each joint (its child body's name)."""
    from uvms.simulation.prescribed import coordinate_names as names

    return names(spec)


def general_frame(result: Any) -> pd.DataFrame:  # a Result (which calls it: not imported)
    """The decimated log of a run as a frame of schema columns, sized to its model.

    ``t``; ``q_*`` and ``nu_*`` by coordinate (:func:`coordinate_names`); ``mu_*``, ``mu_d_*``
    (x, y, z); ``e_*``, ``e_meas_*``, ``s_*``, ``tau_dis_*``, ``tau_dis_hat_*`` per task axis
    (:data:`TASK_AXES`); ``tau_cmd_*``, ``tau_*`` by velocity; ``thrust_cmd_*``, ``thrust_*`` by
    thruster; ``roll_deg``, ``pitch_deg`` [deg]; ``V``. The kernel's record
    (:data:`uvms.simulation.kernel.LOG`) is read by its own field names here, its one
    Python face.
    """
    import pandas as pd

    log = result.log
    m = result.run.scenario.task_dim
    qn, vn = coordinate_names(result.spec)
    thrusters = tuple(t.name for t in result.spec.thrusters)
    task = TASK_AXES[:m]
    columns: dict[str, Any] = {"t": log["t"]}
    for name, field, tags in (
        ("q", "q", qn),
        ("nu", "v", vn),
        ("mu", "mu", TASK_AXES[:3]),
        ("mu_d", "mu_d", TASK_AXES[:3]),
        ("e", "e", task),
        ("e_meas", "e_meas", task),
        ("s", "s", task),
        ("tau_cmd", "tau_cmd", vn),
        ("tau", "tau_ach", vn),
        ("tau_dis", "tau_dis", task),
        ("tau_dis_hat", "tau_hat", task),
        ("thrust_cmd", "thrust_cmd", thrusters),
        ("thrust", "thrust", thrusters),
    ):
        for i, tag in enumerate(tags):
            columns[f"{name}_{tag}"] = log[field][:, i]
    columns["roll_deg"] = np.degrees(log["roll"])
    columns["pitch_deg"] = np.degrees(log["pitch"])
    columns["V"] = log["V"]
    return pd.DataFrame(columns)
