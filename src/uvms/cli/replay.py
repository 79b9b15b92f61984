"""``uvms replay MODEL LOG --joint NAME=COLUMN ...``: a machine's joints follow a logged trajectory."""

from __future__ import annotations

import json
import math
import sys
import warnings
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from uvms.cli._common import (
    AsJson,
    Force,
    Quiet,
    UserError,
    add_commands,
    err,
    fail,
    new_table,
    run_failures,
    show_table,
    status,
    stdout,
    warn,
)

__all__ = ["register"]


def _pairs(option: str, items: list[str], number: bool) -> dict[str, Any]:
    """``NAME=VALUE`` items as a dict; one line naming the option and the item that is wrong."""
    out: dict[str, Any] = {}
    for item in items:
        name, eq, value = item.partition("=")
        name, value = name.strip(), value.strip()
        if not eq or not name or not value:
            raise UserError(
                f"{option} {item!r}: must be NAME=VALUE (a joint of the model = "
                f"{'a number' if number else 'a column of the log'})"
            )
        if name in out:  # the dict would keep the last one without a word
            raise UserError(f"{option}: joint {name!r} given twice")
        if number:
            try:
                x = float(value)
            except ValueError:
                raise UserError(f"{option} {item!r}: {value!r} is not a number") from None
            if not math.isfinite(x):
                raise UserError(f"{option} {item!r}: must be finite")
            out[name] = x
        else:
            out[name] = value
    return out


def _warned(caught: list[warnings.WarningMessage], quiet: bool) -> None:
    """The engine's warnings, folded to the terminal: the joints above their rated speed in one line."""
    from uvms.simulation.joint_trajectory import GapWarning
    from uvms.simulation.prescribed import JointSpeedWarning

    fast = {w.message.joint: w.message.ratio for w in caught if isinstance(w.message, JointSpeedWarning)}
    notes = []
    if fast:
        worst = sorted(fast.items(), key=lambda item: -item[1])
        notes.append(
            f"{len(worst)} joint{'s' if len(worst) > 1 else ''} above the rated speed: "
            + ", ".join(f"{name} {ratio:.2f}x" for name, ratio in worst)
            + "; replayed as given (the plant does not limit joint speeds)"
        )
    for w in caught:
        if issubclass(w.category, GapWarning):
            notes.append(str(w.message))
        elif not issubclass(w.category, JointSpeedWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    warn(dict.fromkeys(notes), quiet)


def replay(
    model: Annotated[str, typer.Argument(help="A preset name (uvms model list) or a model file (TOML).")],
    log: Annotated[
        Path, typer.Argument(help="The joint log: .csv, .parquet, or a ROS 2 bag (folder, .db3, .mcap).")
    ],
    joint: Annotated[
        list[str],
        typer.Option(
            "--joint",
            "-j",
            help="NAME=COLUMN: the model's joint NAME follows the log's COLUMN (a bag: the joint's name "
            "in its JointState messages). Repeat for each joint.",
        ),
    ],
    offset: Annotated[
        list[str] | None,
        typer.Option(
            help="NAME=VALUE: add VALUE [rad or m] to the joint's logged angle "
            "(model = scale * log + offset)."
        ),
    ] = None,
    scale: Annotated[
        list[str] | None,
        typer.Option(
            help="NAME=VALUE: multiply the joint's logged angle by VALUE (e.g. -1 for the opposite sense)."
        ),
    ] = None,
    time: Annotated[
        str, typer.Option("--time", help="The log's time column [s] (tables; a bag uses the header stamps).")
    ] = "t",
    topic: Annotated[
        str | None, typer.Option(help="A bag's sensor_msgs/msg/JointState topic; default its only one.")
    ] = None,
    smoothing: Annotated[
        str,
        typer.Option(
            help="The spline: smooth (a smoothing spline, lambda by GCV), cubic (through every sample), "
            "or a number lambda >= 0."
        ),
    ] = "smooth",
    t_start: Annotated[
        float | None, typer.Option(help="Replay from this time of the log [s]; default its first sample.")
    ] = None,
    t_end: Annotated[
        float | None, typer.Option(help="Replay up to this time [s]; default the last sample.")
    ] = None,
    settle: Annotated[
        float,
        typer.Option(
            min=0.0, help="Seconds before the log with the arm held at its first sample, the base settling."
        ),
    ] = 0.0,
    hold: Annotated[
        str,
        typer.Option(
            help="Base coordinates held exactly (comma-separated): free base u,v,w,p,q,r (or surge, "
            "sway, heave, roll, pitch, yaw); planar x,y,yaw."
        ),
    ] = "",
    rpy: Annotated[
        str, typer.Option(help="Initial roll,pitch,yaw of the base [deg] (Fossen ZYX).")
    ] = "0,0,0",
    dt: Annotated[float, typer.Option(help="RK4 step [s].")] = 0.004,
    log_period: Annotated[float, typer.Option(help="Spacing of the written log [s].")] = 0.04,
    out_dir: Annotated[
        Path | None,
        typer.Option("--out", help="Write run.parquet, run.json, replay.png/svg and view.html here."),
    ] = None,
    force: Force = False,
    as_json: AsJson = False,
    quiet: Quiet = False,
) -> None:
    """Replay a joint log on a model: the joints follow it, the vehicle responds; the torques they need.

    The logged angles become a spline (docs/replay.md: the smoothing); the chosen joints follow it
    exactly, the rest of the machine (the vehicle, any joint not named) moves as the model's
    dynamics make it, and the joint torques the motion needs are reported. A log without a named
    column, time that does not increase, missing angles, an angle beyond a joint's limits or a
    bag without the topic is refused in one line before any work; a joint faster than its rated
    speed is warned. With --out, writes run.parquet (the log), run.json (settings, versions),
    replay.png/svg (base attitude, joints, torques) and view.html (3-D).

    Examples
    --------
        uvms replay bluerov2-heavy-alpha traj.csv --joint m2_1_1_link=axis_e_rad --offset m2_1_1_link=-3.07

        uvms replay bluerov2-heavy-alpha run.mcap --joint m1_link=axis_b --topic /alpha/joint_states --json

        uvms replay rov.toml log.parquet -j m2_joint_link=d --settle 10 --hold u,v,w --out rep
    """
    try:
        run_replay(
            model, log, joint, offset or [], scale or [], time, topic, smoothing, t_start, t_end, settle,
            hold, rpy, dt, log_period, out_dir, force, as_json, quiet,
        )  # fmt: skip
    except UserError as exc:
        raise fail(str(exc), exc.code) from None
    except KeyboardInterrupt:
        raise fail("interrupted before the replay started; nothing was computed", 130) from None


def _smoothing(text: str) -> str | float:
    try:
        return float(text)
    except ValueError:
        return text


def run_replay(
    model: str,
    log: Path,
    joint: list[str],
    offset: list[str],
    scale: list[str],
    time: str,
    topic: str | None,
    smoothing: str,
    t_start: float | None,
    t_end: float | None,
    settle: float,
    hold: str,
    rpy: str,
    dt: float,
    log_period: float,
    out_dir: Path | None,
    force: bool,
    as_json: bool,
    quiet: bool,
) -> None:
    """Body of ``uvms replay``: check everything, replay, report, write."""
    from uvms.cli._output import Output
    from uvms.cli.model import _load
    from uvms.logs import read_joint_log
    from uvms.models import ModelSpec
    from uvms.simulation.budget import MemoryBudgetError
    from uvms.simulation.prescribed import initial_pose
    from uvms.simulation.prescribed import replay as run

    spec = _load(model)
    assert isinstance(spec, ModelSpec)
    columns = _pairs("--joint", joint, number=False)
    offsets = _pairs("--offset", offset, number=True)
    scales = _pairs("--scale", scale, number=True)
    joints = tuple(b.name for b in spec.bodies[1:])
    for option, names in (("--joint", columns), ("--offset", offsets), ("--scale", scales)):
        for name in names:
            if name not in joints:
                raise UserError(
                    f"{option} {name}: the model {spec.name!r} has no such joint; joints: {', '.join(joints)}"
                )
    for option, names in (("--offset", offsets), ("--scale", scales)):
        for name in names:
            if name not in columns:
                raise UserError(f"{option} {name}: not a joint given with --joint ({', '.join(columns)})")
    try:
        angles = [float(a) for a in rpy.split(",")]
        if len(angles) != 3:
            raise ValueError
    except ValueError:
        raise UserError(f"--rpy {rpy!r}: must be three numbers roll,pitch,yaw [deg]") from None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            joint_log = read_joint_log(log, columns, time=time, offset=offsets, scale=scales, topic=topic)
            traj = joint_log.trajectory(_smoothing(smoothing))
            q0 = initial_pose(spec, rpy_deg=angles) if spec.base.joint != "fixed" else None
        except ValueError as exc:
            raise UserError(str(exc)) from None
        source = {
            "log": str(log),
            "columns": columns,
            "time": time,
            "offset": offsets,
            "scale": scales,
            "topic": topic,
        }
        with Output(out_dir, force, "uvms replay") as output:

            def keep(partial: Any) -> str:
                if output.folder is None:
                    return "; nothing is written without --out"
                if partial.t.size == 0:
                    return "; it stopped before its first log row, so nothing is written"
                if partial.status != "interrupted":  # diverged: no Ctrl-C waits for it
                    _save(partial, output, source)
                    return f"; the run up to then is written to {output.folder}"
                _save(partial, output, source, figures=False)  # a Ctrl-C ends within 2 s
                return (
                    f"; the run up to then is written to {output.folder} (replay.png/svg and view.html "
                    "are left out to stop at once)"
                )

            with status(f"replaying {log.name} on {spec.name}", quiet), run_failures(keep):
                try:
                    result = run(spec, traj, t_start=t_start, t_end=t_end, dt=dt, settle=settle, hold=hold,
                                 q0=q0, log_period=log_period)  # fmt: skip
                except MemoryBudgetError:
                    raise
                except ValueError as exc:
                    raise UserError(f"{log}: {exc}") from None
            if output.folder is not None:
                _save(result, output, source)
                if not quiet:
                    err.print(
                        f"wrote {output.folder}/run.parquet, run.json, replay.png, replay.svg, view.html",
                        highlight=False,
                    )
    _warned(caught, quiet)
    summary = _summary(result, columns)
    if as_json:
        sys.stdout.write(json.dumps(summary) + "\n")
        return
    show_table(
        _table(
            summary, f"Replay of {log.name} on {spec.name}: {summary['t_start']:g} to {summary['t_end']:g} s"
        )
    )
    r, p = summary["roll_deg"], summary["pitch_deg"]
    stdout.print(
        f"base roll {r['min']:.2f} to {r['max']:.2f} deg (end {r['end']:.2f}), "
        f"pitch {p['min']:.2f} to {p['max']:.2f} deg (end {p['end']:.2f})",
        highlight=False,
    )


def _save(result: Any, output: Any, source: dict[str, Any], figures: bool = True) -> None:
    """The run files (``run.parquet``, ``run.json``), then, unless ``figures=False``, the figures.

    After a Ctrl-C (``figures=False``) only the run files are written: the figures and the 3-D
    view take seconds (the plots' import alone a second or more), and a Ctrl-C ends within 2 s.
    """
    from uvms.logs import save_replay

    assert output.folder is not None
    with output.saving():
        save_replay(result, output.folder, source)
        if not figures:
            output.commit()
            return
        from uvms.plots.motion import Motion
        from uvms.plots.replay import save_replay_figure
        from uvms.report.view3d import write_view

        save_replay_figure(
            result, output.folder / "replay", title=f"{Path(source['log']).name} on {result.spec.name}"
        )
        current = tuple(float(c) for c in result.settings.get("current", (0.0, 0.0, 0.0)))
        write_view(
            Motion(
                result.spec,
                result.t,
                result.q,
                current=current,
                title=f"replay of {Path(source['log']).name}",
            ),
            output.folder / "view.html",
        )
    output.commit()


def _summary(result: Any, columns: dict[str, str]) -> dict[str, Any]:
    import numpy as np

    from uvms.atomic import json_safe

    bodies = {b.name: b for b in result.spec.bodies}
    rows = []
    for i, j in enumerate(result.joints):
        joint = bodies[j].joint
        tau = result.tau_joint[:, i]
        rows.append(
            {
                "joint": j,
                "column": columns[j],
                "tau_max_abs": float(np.abs(tau).max()),
                "effort": joint.effort,
                "velocity": joint.velocity,
            }
        )
    out: dict[str, Any] = {
        "model": result.spec.name,
        "status": result.status,
        "t_start": float(result.t[0]),
        "t_end": float(result.t[-1]),
        "rows": int(result.t.size),
        "max_speed_ratio": result.max_speed_ratio,
        "roll_deg": {
            "min": float(result.roll.min()),
            "max": float(result.roll.max()),
            "end": float(result.roll[-1]),
        },
        "pitch_deg": {
            "min": float(result.pitch.min()),
            "max": float(result.pitch.max()),
            "end": float(result.pitch[-1]),
        },
        "joints": rows,
        "settings": dict(result.settings),
    }
    return json_safe(out)  # type: ignore[no-any-return]


def _table(summary: dict[str, Any], title: str) -> Table:
    table = new_table(title)
    for name in ("joint", "column", "max |τ| [N m]", "effort [N m]"):
        table.add_column(escape(name), justify="left" if name in ("joint", "column") else "right")
    for row in summary["joints"]:
        effort = "-" if row["effort"] is None else f"{row['effort']:g}"
        table.add_row(escape(row["joint"]), escape(row["column"]), f"{row['tau_max_abs']:.3g}", effort)
    return table


def register(app: typer.Typer) -> None:
    """Add ``replay`` to ``app``."""
    add_commands(app, replay)
