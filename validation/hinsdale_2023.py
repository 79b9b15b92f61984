"""Hold uvms against the Hinsdale 2023 pool trials: a BlueROV2 + Reach Alpha 5 whose arm moves.

Runs every log of the pack (``--data``, default ``../shared/reference/hinsdale-2023``) on the trial
machine (:func:`uvms.models.hinsdale.build_model`), the arm prescribed from the logged joint angles
(or, with ``--joints hers``, from her simulated ones) and the vehicle free in all six degrees of
freedom, as she left it; settles ``--settle`` seconds (10, as she did) at the first sample first.
Writes to ``--out DIR``:

- ``runs/<log>.csv``: ``t, roll_deg, pitch_deg`` in the pack's conventions (z up: roll > 0
  starboard down, pitch > 0 nose down; ``roll = roll_NED``, ``pitch = −pitch_NED``) on the log's clock;
- ``summary.json``: per log the pitch and roll RMSE against the IMU over the IMU log, the static
  start and end attitude (median over the first and last 1.5 s, as the pack's) beside the IMU's and
  beside the hydrostatic rest of the model at those joints, her simulator's RMSE and ours against
  hers where she ran it; then the figures over the logs;
- ``figures/<log>.png`` (IMU, ours, hers, the joints), ``three_logs.png`` and ``index.html``, one
  page with the table and every figure.

Usage::

    python validation/hinsdale_2023.py --out hinsdale-out                      # published parameters
    python validation/hinsdale_2023.py --out same --parameters as-applied --joints hers   # her model
    python validation/hinsdale_2023.py --out fit --parameters identified --identified fit/identify.json

See ``docs/validation.md``.
"""

from __future__ import annotations

import argparse
import html
import json
import math
import os
import shutil
import sys
import time
import warnings
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from uvms.atomic import atomic_write, write_json
from uvms.model.equilibrium import resting_attitude
from uvms.model.multibody import Multibody
from uvms.models import ModelError, ModelSpec, to_toml
from uvms.models.hinsdale import ARM_JOINTS, DEFAULT_PACK, build_model, parameter_paths, trial_parameters

STATIC_WINDOW = 1.5
"""The pack's static window [s]: medians over the first and last 1.5 s of each log."""
SIGN_THRESHOLD = 1.5
"""The pack's threshold [deg] for the sign of a static change (42 changes exceed it)."""
THREE_LOGS = ("traj_alt_009-0", "traj_alt_008-2", "traj_alt_011-0")
"""The logs of the docs' figure: the pack plotted the same three."""


def _fail(message: str) -> None:
    print(f"error: {message}", file=sys.stderr)
    raise SystemExit(1)


def _arguments(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter
    )
    p.add_argument("--data", type=Path, default=DEFAULT_PACK, help="the pack (default %(default)s)")
    p.add_argument("--out", type=Path, help="output folder (required unless --write-model)")
    p.add_argument(
        "--write-model",
        type=Path,
        metavar="FILE",
        help="write the trial machine (with --parameters) as a uvms model file (TOML) and stop",
    )
    p.add_argument("--force", action="store_true", help="replace an --out that holds results")
    p.add_argument(
        "--parameters",
        default="published",
        choices=("published", "as-applied", "identified"),
        help="published: hers as meant (damping on the right axes); as-applied: what her code applied;\n"
        "identified: --identified FILE's fitted values on top of its base set",
    )
    p.add_argument(
        "--identified", type=Path, help="the JSON of `uvms identify` (with --parameters identified)"
    )
    p.add_argument(
        "--joints",
        default="logged",
        choices=("logged", "hers"),
        help="logged: the Reach driver's angles;\n"
        "hers: her simulated joints (sim/, 13 logs), the same-model check",
    )
    p.add_argument(
        "--logs", default="", help="comma-separated log names (default: all, or all 13 with --joints hers)"
    )
    p.add_argument("--settle", type=float, default=10.0, help="settling time before the log [s] (default 10)")
    p.add_argument(
        "--start",
        default="rest",
        choices=("rest", "imu"),
        help="the attitude the settling starts from: rest = the model's hydrostatic rest at the first\n"
        "joints (default); imu = the first IMU sample, as she did",
    )
    p.add_argument(
        "--smoothing",
        default="smooth",
        help="the joint spline: smooth (GCV smoothing spline, default), cubic (through every sample),\n"
        "or a number lambda (see uvms.simulation.joint_trajectory)",
    )
    p.add_argument("--dt", type=float, default=0.004, help="RK4 step [s] (default 0.004)")
    p.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    return p.parse_args(argv)


def _overrides(args: argparse.Namespace) -> tuple[str, dict[str, float]]:
    """The base parameter set and the overrides of ``--parameters``."""
    if args.parameters != "identified":
        if args.identified is not None:
            _fail(f"--identified {args.identified}: only with --parameters identified")
        return args.parameters, {}
    if args.identified is None:
        _fail("--parameters identified: needs --identified FILE (the JSON `uvms identify` writes)")
    from uvms.identify import read_identification

    try:  # verified against its checksum record: a damaged or hand-edited file is refused
        data = read_identification(args.identified)
    except ValueError as exc:
        _fail(f"--identified {exc}")
    fitted = data["fitted"]
    base = data.get("base_parameters", "published")
    if base not in ("published", "as-applied"):
        _fail(f"--identified {args.identified}: base_parameters = {base!r}: must be published or as-applied")
    values = {k: (v["value"] if isinstance(v, dict) else v) for k, v in fitted.items()}
    known = set(parameter_paths(trial_parameters(args.data, base)))
    unknown = [k for k in values if k not in known]
    if unknown:
        _fail(
            f"--identified {args.identified}: fitted parameter {unknown[0]!r} "
            "is not a parameter of the trial machine"
        )
    return base, values


def _check(args: argparse.Namespace) -> None:
    if not (math.isfinite(args.settle) and args.settle >= 0.0):
        _fail(f"--settle {args.settle}: must be a finite number >= 0 [s]")
    if not (
        math.isfinite(args.dt)
        and 0.0 < args.dt <= 0.04
        and abs(0.04 / args.dt - round(0.04 / args.dt)) < 1e-9
    ):
        _fail(f"--dt {args.dt}: must divide the logs' 0.04 s grid (e.g. 0.004, 0.002)")
    if args.smoothing not in ("smooth", "cubic"):
        try:
            lam = float(args.smoothing)
        except ValueError:
            lam = -1.0
        if not (math.isfinite(lam) and lam >= 0.0):
            _fail(f"--smoothing {args.smoothing}: must be smooth, cubic or a number lambda >= 0")
        args.smoothing = lam
    if args.workers < 1:
        _fail(f"--workers {args.workers}: must be at least 1")
    if args.out.exists() and any(args.out.iterdir()) and not args.force:
        _fail(f"--out {args.out}: holds earlier results; give --force to replace them")


def _model_joints(frame: pd.DataFrame) -> dict[str, np.ndarray]:
    """The model's joint angles [rad] from a log's axis columns (``MainPitchValidation.jl:115-118``)."""
    return {body: frame[col].to_numpy(dtype=np.float64) + off for body, (_, col, off) in ARM_JOINTS.items()}


def _static(t: np.ndarray, x: np.ndarray) -> tuple[float, float]:
    """Median over the first and the last :data:`STATIC_WINDOW` seconds."""
    start = x[t <= t[0] + STATIC_WINDOW]
    end = x[t >= t[-1] - STATIC_WINDOW]
    return float(np.median(start)), float(np.median(end))


def _rmse(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)))


def _run(job: tuple[ModelSpec, str, dict[str, Any]]) -> dict[str, Any]:
    """One log: replay it, compare with the IMU and with her simulator."""
    from uvms.simulation.joint_trajectory import JointTrajectory
    from uvms.simulation.prescribed import initial_pose, replay

    spec, log, o = job
    data = Path(o["data"])
    trial = pd.read_csv(data / "trials" / f"{log}.csv")
    sim_path = data / "sim" / f"{log}.csv"
    hers = pd.read_csv(sim_path) if sim_path.is_file() else None
    source = hers if o["joints"] == "hers" else trial
    assert source is not None
    joints = _model_joints(source)
    t = source["t"].to_numpy(dtype=np.float64)
    traj = JointTrajectory.from_samples(t, joints, smoothing=o["smoothing"])
    mb = Multibody(spec)
    q_first = np.array([joints[b][0] for b in ARM_JOINTS])
    if o["start"] == "rest":
        roll0, pitch0 = (math.degrees(x) for x in resting_attitude(mb, q_first))
    else:  # the first IMU sample, in NED
        roll0, pitch0 = float(trial["roll_deg"].iloc[0]), -float(trial["pitch_deg"].iloc[0])
    q0 = initial_pose(spec, position=(0.0, 0.0, 0.0), rpy_deg=(roll0, pitch0, 0.0))
    started = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = replay(spec, traj, dt=o["dt"], settle=o["settle"], q0=q0, log_period=0.04)
    wall = time.perf_counter() - started
    keep = res.t >= t[0] - 1e-9
    t_run = res.t[keep]
    roll = np.asarray(res.roll)[keep]
    pitch = -np.asarray(res.pitch)[keep]  # pack: nose down positive
    out: dict[str, Any] = {"log": log, "t": t_run, "roll": roll, "pitch": pitch, "wall_s": wall}
    out["warnings"] = [f"{w.category.__name__}: {w.message}" for w in caught]
    out["steps"] = round((t_run[-1] - t_run[0] + o["settle"]) / o["dt"])
    # against the IMU, over the IMU log
    t_imu = trial["t"].to_numpy(dtype=np.float64)
    inside = (t_imu >= t_run[0] - 1e-9) & (t_imu <= t_run[-1] + 1e-9)
    ours_p = np.interp(t_imu[inside], t_run, pitch)
    ours_r = np.interp(t_imu[inside], t_run, roll)
    out["pitch_rmse_deg"] = _rmse(ours_p, trial["pitch_deg"].to_numpy()[inside])
    out["roll_rmse_deg"] = _rmse(ours_r, trial["roll_deg"].to_numpy()[inside])
    ps, pe = _static(t_imu[inside], ours_p)
    rs, re_ = _static(t_imu[inside], ours_r)
    out.update(pitch_start_deg=ps, pitch_end_deg=pe, roll_start_deg=rs, roll_end_deg=re_)
    # the hydrostatic rest at the first and last logged joints (no dynamics)
    tj = _model_joints(trial)
    for when, i in (("start", 0), ("end", -1)):
        r, p = resting_attitude(mb, np.array([tj[b][i] for b in ARM_JOINTS]))
        out[f"rest_roll_{when}_deg"] = math.degrees(r)
        out[f"rest_pitch_{when}_deg"] = -math.degrees(p)
    if hers is not None:
        th = hers["t"].to_numpy(dtype=np.float64)
        within = (th >= t_run[0] - 1e-9) & (th <= t_run[-1] + 1e-9)
        if o["joints"] == "logged":
            within &= th <= t_imu[-1] + 1e-9  # her rows inside the IMU log
        out["vs_hers_pitch_rmse_deg"] = _rmse(
            np.interp(th[within], t_run, pitch), hers["pitch_deg"].to_numpy()[within]
        )
        out["vs_hers_roll_rmse_deg"] = _rmse(
            np.interp(th[within], t_run, roll), hers["roll_deg"].to_numpy()[within]
        )
    _figure(Path(o["out"]) / "figures" / f"{log}.png", log, trial, out, hers)
    return out


def _write_csv(path: Path, frame: pd.DataFrame) -> None:
    atomic_write(path, lambda tmp: frame.to_csv(tmp, index=False, float_format="%.4f"))


def _figure(
    path: Path, log: str, trial: pd.DataFrame, ours: Mapping[str, Any], hers: pd.DataFrame | None
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 7.0), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for ax, key, name in (
        (axes[0], "pitch", "pitch [deg] (nose down +)"),
        (axes[1], "roll", "roll [deg] (starboard down +)"),
    ):
        ax.plot(trial["t"], trial[f"{key}_deg"], color="black", lw=1.2, label="IMU")
        ax.plot(ours["t"], ours[key], color="#0072B2", lw=1.2, label="uvms")
        if hers is not None:
            ax.plot(
                hers["t"], hers[f"{key}_deg"], color="#D55E00", lw=1.0, ls="--", label="Kolano's simulator"
            )
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title(log)
    for i, (_, (her_name, col, _)) in enumerate(ARM_JOINTS.items()):
        colour = ("#009E73", "#E69F00", "#56B4E9", "#CC79A7")[i]
        axes[2].plot(trial["t"], trial[col], color=colour, lw=1.2, label=f"{col} ({her_name})")
        if hers is not None:
            axes[2].plot(hers["t"], hers[col], color=colour, lw=0.9, ls="--")
    axes[2].set_ylabel("joints [rad] (dashed: hers)")
    axes[2].set_xlabel("t [s], the log's clock")
    axes[2].legend(loc="best", fontsize=7, ncol=2)
    axes[2].grid(alpha=0.3)
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110))


def _three_logs(path: Path, data: Path, runs: Mapping[str, Mapping[str, Any]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    logs = [log for log in THREE_LOGS if log in runs]
    if not logs:
        return
    fig = Figure(figsize=(8.0, 2.4 * len(logs)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(logs), 1))
    for ax, log in zip(axes, logs, strict=True):
        trial = pd.read_csv(data / "trials" / f"{log}.csv")
        ax.plot(trial["t"], trial["pitch_deg"], color="black", lw=1.2, label="IMU")
        ax.plot(runs[log]["t"], runs[log]["pitch"], color="#0072B2", lw=1.2, label="uvms")
        sim = data / "sim" / f"{log}.csv"
        if sim.is_file():
            hers = pd.read_csv(sim)
            ax.plot(
                hers["t"], hers["pitch_deg"], color="#D55E00", lw=1.0, ls="--", label="Kolano's simulator"
            )
        ax.set_title(log, fontsize=9)
        ax.set_ylabel("pitch [deg]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t [s], the log's clock")
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110))


def _median(values: Sequence[float]) -> float | None:
    arr = np.array([v for v in values if v is not None and math.isfinite(v)])
    return float(np.median(arr)) if arr.size else None


def _figures(per_log: Mapping[str, Mapping[str, Any]], trials: pd.DataFrame) -> dict[str, Any]:
    """The issue's figures over the logs."""
    alt = [k for k in per_log if k.startswith("traj_alt_")]
    segments = [k for k in per_log if not k.startswith("baseline")]
    out: dict[str, Any] = {
        "logs": len(per_log),
        "median_pitch_rmse_deg": _median([per_log[k]["pitch_rmse_deg"] for k in per_log]),
        "median_pitch_rmse_traj_alt_deg": _median([per_log[k]["pitch_rmse_deg"] for k in alt]),
        "median_roll_rmse_traj_alt_deg": _median([per_log[k]["roll_rmse_deg"] for k in alt]),
        "hers_median_pitch_rmse_traj_alt_deg": _median([per_log[k].get("hers_pitch_rmse_deg") for k in alt]),
        "median_pitch_rmse_vs_hers_deg": _median([per_log[k].get("vs_hers_pitch_rmse_deg") for k in per_log]),
        "traj_alt_logs": len(alt),
    }
    for kind in ("run", "rest"):
        d_ours, d_imu = [], []
        for k in segments:
            row = trials.loc[k]
            s = per_log[k]
            if kind == "run":
                d_ours.append(s["pitch_end_deg"] - s["pitch_start_deg"])
            else:
                d_ours.append(s["rest_pitch_end_deg"] - s["rest_pitch_start_deg"])
            d_imu.append(float(row["dpitch_deg"]))
        a, b = np.array(d_ours), np.array(d_imu)
        big = np.abs(b) > SIGN_THRESHOLD
        out[f"static_pitch_change_{kind}"] = {
            "segments": len(segments),
            "right_sign_share": float(np.mean(np.sign(a) == np.sign(b))) if len(a) else None,
            "right_sign_share_above_1p5_deg": float(np.mean(np.sign(a[big]) == np.sign(b[big])))
            if big.any()
            else None,
            "changes_above_1p5_deg": int(big.sum()),
            "median_abs_error_deg": float(np.median(np.abs(a - b))) if len(a) else None,
        }
    return out


def _page(path: Path, summary: Mapping[str, Any]) -> None:
    rows = []
    for log, s in summary["per_log"].items():

        def f(key: str, s: Mapping[str, Any] = s) -> str:
            v = s.get(key)
            return "" if v is None else f"{v:.2f}"

        rows.append(
            f"<tr><td><a href='#{html.escape(log)}'>{html.escape(log)}</a></td><td>{f('pitch_rmse_deg')}</td>"
            f"<td>{f('hers_pitch_rmse_deg')}</td><td>{f('vs_hers_pitch_rmse_deg')}</td><td>{f('roll_rmse_deg')}</td>"
            f"<td>{f('imu_pitch_start_deg')}</td><td>{f('pitch_start_deg')}</td><td>{f('imu_pitch_end_deg')}</td>"
            f"<td>{f('pitch_end_deg')}</td><td>{f('imu_roll_start_deg')}</td><td>{f('roll_start_deg')}</td></tr>"
        )
    figures = "\n".join(
        f"<h3 id='{e}'>{e}</h3><img src='figures/{e}.png' width='760'>"
        for e in (html.escape(log) for log in summary["per_log"])
    )
    overall = html.escape(json.dumps(summary["figures"], indent=2))
    settings = html.escape(json.dumps(summary["settings"], indent=2))
    text = f"""<!doctype html><html><head><meta charset="utf-8">
<title>Hinsdale 2023: uvms against the pool</title>
<style>body{{font-family:sans-serif;max-width:900px;margin:auto}}
table{{border-collapse:collapse;font-size:12px}}
td,th{{border:1px solid #ccc;padding:2px 5px;text-align:right}}td:first-child{{text-align:left}}</style>
</head><body>
<h1>Hinsdale 2023 trials: uvms against the IMU and Kolano's simulator</h1>
<p>Pitch &gt; 0 nose down, roll &gt; 0 starboard down (the pack's conventions). RMSE over the IMU log;
static = median over the first and last 1.5 s. See docs/validation.md.</p>
<h2>Figures</h2><pre>{overall}</pre>
<h2>Per log [deg]</h2><table><tr><th>log</th><th>pitch RMSE</th><th>hers</th><th>ours vs hers</th>
<th>roll RMSE</th><th>IMU pitch start</th><th>ours</th><th>IMU pitch end</th><th>ours</th>
<th>IMU roll start</th><th>ours</th></tr>
{"".join(rows)}</table>
<h2>Settings</h2><pre>{settings}</pre>
{figures}
<p><img src='three_logs.png' width='760'></p></body></html>
"""
    atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def _say_warnings(results: list[dict[str, Any]]) -> None:
    """The engine's warnings in one summary line each kind (they are per log in summary.json).

    Joints above their rated speed are the common case (the logged arm is up to 3x faster than the
    Alpha's 0.5 rad/s): one line says in how many logs, the largest ratio and where.
    """
    speed = [(r["log"], w) for r in results for w in r["warnings"] if w.startswith("JointSpeedWarning")]
    if speed:
        ratios = [(float(w.split("x its rated")[0].rsplit(" ", 1)[1]), log, w) for log, w in speed]
        top, log, w = max(ratios)
        joint = w.split("'")[1]
        n = len({log for log, _ in speed})
        print(
            f"warning: a joint above its rated speed in {n} of {len(results)} logs, up to {top:.2f}x "
            f"({log}, {joint}); replayed as logged; each in summary.json",
            file=sys.stderr,
        )
    for r in results:  # any other warning, one line each
        for w in r["warnings"]:
            if not w.startswith("JointSpeedWarning"):
                print(f"{r['log']}: {w}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the logs, write the results; exit code 1 with one line on bad input."""
    args = _arguments(argv)
    if args.out is None and args.write_model is None:
        _fail("--out DIR is required (or --write-model FILE)")
    if not (args.data / "trials.csv").is_file():
        _fail(f"--data {args.data}: no trials.csv there (the Hinsdale 2023 pack)")
    if args.write_model is None:
        _check(args)
    base, overrides = _overrides(args)
    try:
        spec = build_model(args.data, base, overrides)  # type: ignore[arg-type]
    except ModelError as exc:
        _fail(str(exc).replace("\n", "; "))
    if args.write_model is not None:
        text = to_toml(spec)
        atomic_write(args.write_model, lambda tmp: tmp.write_text(text, encoding="utf-8"))
        print(
            f"wrote the trial machine ({args.parameters} parameters) to {args.write_model}", file=sys.stderr
        )
        return 0
    trials = pd.read_csv(args.data / "trials.csv").set_index("name")
    names = list(trials.index)
    if args.joints == "hers":
        names = [n for n in names if int(trials.loc[n, "has_sim"]) == 1]
    if args.logs:
        wanted = [x.strip() for x in args.logs.split(",") if x.strip()]
        unknown = [x for x in wanted if x not in names]
        if unknown:
            _fail(
                f"--logs: {unknown[0]!r} is not a log of the pack"
                + (" with her simulation (sim/)" if args.joints == "hers" else "")
            )
        names = wanted
    if args.out.exists() and args.force:
        shutil.rmtree(args.out)
    args.out.mkdir(parents=True, exist_ok=True)
    options = {
        "data": str(args.data),
        "out": str(args.out),
        "joints": args.joints,
        "settle": args.settle,
        "smoothing": args.smoothing,
        "start": args.start,
        "dt": args.dt,
    }
    print(
        f"hinsdale-2023: {len(names)} logs, {args.parameters} parameters, {args.joints} joints, "
        f"on {args.workers} processes ({os.cpu_count()} cores here)",
        file=sys.stderr,
    )
    started = time.perf_counter()
    jobs = [(spec, n, options) for n in names]
    if args.workers == 1:
        results = [_run(j) for j in jobs]
    else:
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            results = list(pool.map(_run, jobs))
    wall = time.perf_counter() - started
    runs = {r["log"]: r for r in results}
    _say_warnings(results)
    per_log: dict[str, dict[str, Any]] = {}
    for log, r in runs.items():
        _write_csv(
            args.out / "runs" / f"{log}.csv",
            pd.DataFrame({"t": r["t"], "roll_deg": r["roll"], "pitch_deg": r["pitch"]}),
        )
        row = trials.loc[log]
        s = {k: v for k, v in r.items() if k not in ("log", "t", "roll", "pitch")}
        for key in ("pitch_start", "pitch_end", "roll_start", "roll_end"):
            s[f"imu_{key}_deg"] = float(row[f"{key}_deg"])
        if int(row["has_sim"]) == 1:
            s["hers_pitch_rmse_deg"] = float(row["sim_pitch_rmse_deg"])
            s["hers_roll_rmse_deg"] = float(row["sim_roll_rmse_deg"])
        per_log[log] = s
    _three_logs(args.out / "three_logs.png", args.data, runs)
    figures = _figures(per_log, trials)
    steps = sum(r["steps"] for r in results)
    summary = {
        "settings": {
            "parameters": args.parameters,
            "base_parameters": base,
            "overrides": overrides,
            "identified": str(args.identified) if args.identified else None,
            "joints": args.joints,
            "settle_s": args.settle,
            "start": args.start,
            "dt_s": args.dt,
            "smoothing": args.smoothing,
            "base_dofs": "all six free (as she did)",
            "data": str(args.data),
            "workers": args.workers,
            "wall_s": wall,
            "steps": steps,
        },
        "figures": figures,
        "per_log": per_log,
    }
    write_json(args.out / "summary.json", summary)
    _page(args.out / "index.html", summary)
    print(json.dumps(figures, indent=2))
    print(
        f"wall time {wall:.1f} s for {len(names)} logs ({steps} RK4 steps) on {args.workers} processes; "
        f"results in {args.out}",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
