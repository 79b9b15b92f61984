"""``uvms release``: a machine released in a current, no control input, and how it drifts.

One body for every machine (``--model``, a preset or a model file; ``paper-planar`` by default):
the options are checked first, then :func:`uvms.simulation.passive.release_machine` runs the
general core with nothing driven, and the summary is printed (a table and a sentence, or JSON
with ``--json``). What differs between machines is data: their coordinates' names and how many of
them are the base's.
"""

from __future__ import annotations

import json
import math
import sys
from typing import TYPE_CHECKING, Annotated

import typer
from rich.markup import escape

from uvms.cli._common import (
    PLANAR_MODEL,
    Interrupted,
    UserError,
    add_commands,
    fail,
    new_table,
    show_table,
    stdout,
    warn,
)

if TYPE_CHECKING:
    from uvms.simulation.passive import MachineRelease

LINEAR = {"free": 3, "planar": 2, "fixed": 0}
"""The base's position coordinates by base joint: the first entries of ``q`` (earth frame) and of
``v`` whose norm is the vehicle's speed (a free base's ``u v w``, a planar base's ``x y``)."""

PLANE = {"planar": 2}
"""The end effector's coordinates a summary gives by base joint: a planar base's in its plane (x, y),
every other's all three."""

UNITS = {"x": "[m]", "y": "[m]", "z": "[m]", "qw": "[-]", "qx": "[-]", "qy": "[-]", "qz": "[-]"}
"""The unit of a coordinate of ``q`` by name: positions [m], a free base's quaternion [-]; a joint
(or a planar base's yaw) [rad]."""


def release(
    duration: Annotated[float, typer.Option(help="Simulated time [s].")] = 20.0,
    dt: Annotated[float, typer.Option(help="RK4 integration step [s].")] = 1e-3,
    current_x: Annotated[float, typer.Option(help="Ocean current along earth x [m/s].")] = 0.1,
    current_y: Annotated[float, typer.Option(help="Ocean current along earth y [m/s].")] = 0.2,
    current_z: Annotated[float, typer.Option(help="Ocean current along earth z (down) [m/s].")] = 0.0,
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON only.")] = False,
    model: Annotated[
        str | None,
        typer.Option(
            "--model",
            help=f"The machine: a preset (uvms model list; {PLANAR_MODEL} by default) or a model file.",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Release a machine at rest in a current, with no control, and report how it drifts.

    The paper's machine starts on its desired path (docs/model.md), any other at its neutral
    configuration (the base at the origin, level, the joints at zero); the paper's current. Every
    coordinate responds to weight, buoyancy, the water and the current alone (the general core).

    Examples
    --------
        uvms release

        uvms release --duration 60 --current-x 0 --current-y 0.5 --json

        uvms release --model bluerov2-heavy-alpha --duration 10
    """
    from uvms.cli._source import resolve_model

    for name, value in (("--duration", duration), ("--dt", dt)):
        if not (math.isfinite(value) and value > 0):
            raise fail(f"{name} = {value!r}: must be a finite number > 0")
    if dt > duration:
        raise fail(
            f"--dt = {dt:g} s: longer than the run (--duration = {duration:g} s); give --dt <= --duration"
        )
    current = (current_x, current_y, current_z)
    if not all(math.isfinite(v) for v in current):
        raise fail(f"current = ({', '.join(map(repr, current))}): must be finite")
    try:
        machine = resolve_model(model or PLANAR_MODEL)
    except UserError as exc:
        raise fail(str(exc)) from None
    log_dt = round(max(dt, 0.01) / dt) * dt
    end = round(duration / dt) * dt
    notes = []
    if not math.isclose(log_dt, 0.01, rel_tol=1e-9):
        notes.append(f"the log period is {log_dt:g} s, not 0.01 s: the nearest whole number of --dt steps")
    if not math.isclose(end, duration, rel_tol=1e-9):
        notes.append(
            f"the run ends at {end:.6g} s, not {duration:g} s: the nearest whole number of --dt = {dt:g} s "
            "steps (give a duration that is a multiple of it)"
        )
    warn(notes, quiet=False)  # standard error: --json keeps standard output clean
    result = _run(machine, current, duration, dt, log_dt)
    nqb, nvb = result.base_q, result.base_v
    tip = result.end_effector[:, : PLANE.get(result.spec.base.joint, 3)]
    summary = {
        "model": result.spec.name,
        "duration_s": float(result.t[-1]),
        "current": list(current),
        "vehicle_start": result.q[0, :nqb].tolist(),
        "vehicle_end": result.q[-1, :nqb].tolist(),
        "vehicle_velocity_end": result.v[-1, :nvb].tolist(),
        "joints_end": result.q[-1, nqb:].tolist(),
        "end_effector_start": tip[0].tolist(),
        "end_effector_end": tip[-1].tolist(),
        "kinetic_energy_end_J": float(result.kinetic_energy[-1]),
    }
    if as_json:
        sys.stdout.write(json.dumps(summary) + "\n")
        return
    _show(result, current)


def _run(
    machine: str, current: tuple[float, ...], duration: float, dt: float, log_dt: float
) -> MachineRelease:
    """The release, or a one-line failure (a diverged run, a model that does not load, Ctrl-C)."""
    from uvms.errors import SimulationDiverged, SimulationInterrupted
    from uvms.models import PRESETS, ModelError, load_file
    from uvms.simulation.passive import release_machine

    try:
        spec = machine if machine in PRESETS else load_file(machine)
        return release_machine(spec, current=current, duration=duration, dt=dt, log_dt=log_dt)
    except SimulationDiverged as exc:
        hint = (
            f" (the RK4 step --dt = {dt:g} s may be too coarse: the default is 1e-3 s)" if dt > 1e-3 else ""
        )
        raise fail(f"{exc}{hint}") from None
    except ModelError as exc:
        raise fail(f"--model {machine}: " + "; ".join(exc.messages)) from None
    except ValueError as exc:
        raise fail(str(exc)) from None
    except SimulationInterrupted as exc:
        raise fail(f"{exc}; release prints no summary of a part", Interrupted.code) from None
    except KeyboardInterrupt:
        raise fail("interrupted before the run started; nothing was computed", Interrupted.code) from None


def _show(result: MachineRelease, current: tuple[float, ...]) -> None:
    """The table of a few logged states and the sentence on the drift."""
    import numpy as np

    from uvms.simulation.prescribed import coordinate_names

    names, _ = coordinate_names(result.spec)
    base = result.spec.base.joint
    linear = LINEAR[base]
    shown = ", ".join(f"{v:g}" for v in (current if current[2] else current[:2]))
    table = new_table(f"Passive release of {result.spec.name} in a current of ({shown}) m/s")
    headers = [f"{SYMBOLS.get(n, n)} {UNITS.get(n, '[rad]')}" for n in names]
    for col in ("t [s]", *headers, "|v| [m/s]", "T [J]"):
        table.add_column(escape(col), justify="right")
    n = len(result.t)
    for i in sorted({0, n // 8, n // 4, n // 2, 3 * n // 4, n - 1}):
        speed = float(np.linalg.norm(result.v[i, :linear]))
        row = [f"{result.t[i]:.2f}", *(f"{v:.4f}" for v in result.q[i]), f"{speed:.4f}"]
        table.add_row(*row, f"{result.kinetic_energy[i]:.4f}")
    show_table(table)
    moved = result.q[:, :linear] if linear else result.end_effector
    what = "vehicle" if linear else "end effector (a fixed base)"
    drift = moved[-1] - moved[0]
    water = math.hypot(*current) * float(result.t[-1])
    velocity = ", ".join(f"{v:.4f}" for v in result.v[-1, :linear])
    stdout.print(
        f"The {what} drifted {np.linalg.norm(drift):.3f} m along ({', '.join(f'{d:.3f}' for d in drift)}) m; "
        f"the water moved {water:.3f} m." + (f" Its final velocity is ({velocity}) m/s." if linear else "")
    )


SYMBOLS = {"yaw": "ψ", "link1": "θ1", "link2": "θ2"}
"""The paper's symbols of its machine's coordinates (the others keep their names)."""


def register(app: typer.Typer) -> None:
    """Add ``release`` to ``app``."""
    add_commands(app, release)
