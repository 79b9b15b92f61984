"""The figure of a replay: the base's attitude, the prescribed joints and the torques they need.

Three panels over the trajectory's clock: the base's roll, pitch and yaw [deg] (Fossen ZYX; a yaw
drawn relative to its start, so that the three share one axis), the prescribed joints' angles
[rad] and the joint torques [N m] the motion needs (``ReplayResult.tau_joint``), with each
joint's rated effort as a dotted line where the model gives one. A settle before the log is
shaded.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from uvms.plots.style import SPARE_COLOURS, save
from uvms.simulation.prescribed import ReplayResult, coordinate_names

__all__ = ["replay_figure", "save_replay_figure"]


def replay_figure(result: ReplayResult, title: str | None = None) -> Figure:
    """The three panels of ``result`` (see the module's docstring)."""
    fig = Figure(figsize=(8.0, 8.0), layout="constrained")
    ax_b, ax_q, ax_t = fig.subplots(3, 1, sharex=True)
    t = result.t
    colours = {j: SPARE_COLOURS[i % len(SPARE_COLOURS)] for i, j in enumerate(result.joints)}
    yaw = result.yaw - (result.yaw[0] if result.yaw.size else 0.0)
    for values, name, colour in (
        (result.roll, "roll", "#D55E00"),
        (result.pitch, "pitch", "#0072B2"),
        (yaw, "yaw − yaw₀", "#CC79A7"),
    ):
        ax_b.plot(t, values, color=colour, label=name, linewidth=1.2)
    ax_b.set_ylabel("base [deg]")
    ax_b.legend(loc="best", fontsize="small")
    joint_cols = {j: i for i, j in enumerate(result.joints)}
    qn = list(coordinate_names(result.spec)[0])
    bodies = {b.name: b for b in result.spec.bodies}
    for j, i in joint_cols.items():
        ax_q.plot(t, result.q[:, qn.index(j)], color=colours[j], label=j, linewidth=1.2)
        ax_t.plot(t, result.tau_joint[:, i], color=colours[j], label=j, linewidth=1.2)
        joint = bodies[j].joint
        if joint is not None and joint.effort is not None:
            for sign in (1.0, -1.0):
                ax_t.axhline(sign * joint.effort, color=colours[j], linestyle=":", linewidth=0.8)
    ax_q.set_ylabel("joints [rad]")
    ax_q.legend(loc="best", fontsize="small")
    ax_t.set_ylabel("joint torque [N m]")
    ax_t.set_xlabel("t [s]")
    start = float(result.settings.get("t_start", t[0] if t.size else 0.0))
    if t.size and t[0] < start:
        for ax in (ax_b, ax_q, ax_t):
            ax.axvspan(float(t[0]), start, color="#7F7F7F", alpha=0.15, linewidth=0)
        ax_b.text(
            float(t[0]), 1.0, " settle", transform=ax_b.get_xaxis_transform(), va="top", fontsize="small"
        )
    for ax in (ax_b, ax_q, ax_t):
        ax.grid(True, linewidth=0.3)
    fig.suptitle(title or f"replay on {result.spec.name}")
    return fig


def save_replay_figure(
    result: ReplayResult, path_without_suffix: str | Path, title: str | None = None
) -> list[Path]:
    """Write :func:`replay_figure` as PNG and SVG (:func:`uvms.plots.style.save`)."""
    return save(replay_figure(result, title), path_without_suffix)
