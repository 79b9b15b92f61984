"""Identify the Hinsdale 2023 trial machine's pitch and roll parameters on the ``trajNNN`` logs.

The split is declared before any work: train on the 44 ``trajNNN-k`` segments (the arm's ``home``
pose; ``traj003-0-test`` is left out, being the same recording as ``traj003-1``), test on the 13
``traj_alt_NNN-k`` segments (``otherhome``), which Kolano's simulator also ran. The machine is
:func:`uvms.models.hinsdale.build_model` with ``--parameters`` (``published`` by default), the
fitted numbers are paths into its :func:`~uvms.models.hinsdale.trial_parameters` (her units and
frames: FLU, vehicle frame), and the fit is :func:`uvms.identify.identify`, the engine of
``uvms identify``. Each log is replayed with the logged joints prescribed (cubic splines through the samples),
the vehicle free in all six degrees of freedom, after a 10 s settle from the measured static start
attitude; the residual is the simulated minus the IMU roll and pitch at every 0.04 s sample.

Writes ``OUT/identify.json`` (the fitted values, σ, the split, every log's errors; the form
``validation/hinsdale_2023.py --parameters identified --identified FILE`` reads) and prints the
figures: the held-out median pitch RMSE (her simulator: 2.39°), and the start-to-end change of the
static pitch on every segment (the share with the right sign, the median absolute error).

    python validation/hinsdale_identify.py --out out/identify-hinsdale
"""

from __future__ import annotations

import argparse
import glob
import math
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from uvms.identify import AttitudeLog, FunctionSpace, Parameter, ReplaySettings, identify, read_attitude_log
from uvms.models import ModelSpec
from uvms.models.hinsdale import ARM_JOINTS, DEFAULT_PACK, build_model, parameter_paths, trial_parameters

DUPLICATE = "traj003-0-test"
"""The same recording as traj003-1 (identical IMU samples): kept out of training, counted once."""

PARAMETERS = (
    # path (her frame: x forward, y left, z up; the vehicle frame), lower, upper: the documented bounds
    ("vehicle.cob[0]", -0.03, 0.03),  # CB fore-aft [m]: sets the static pitch (her tuned 0.0074)
    ("vehicle.cob[1]", -0.03, 0.03),  # CB port-starboard [m]: sets the static roll
    ("vehicle.cob[2]", 0.0, 0.1),  # CB height [m]: the restoring stiffness of roll and pitch
    ("vehicle.linear_damping[3]", 0.0, 10.0),  # roll damping -K_p [N m s/rad]
    ("vehicle.linear_damping[4]", 0.0, 10.0),  # pitch damping -M_q [N m s/rad]
    ("vehicle.added_inertia[0]", 0.0, 1.0),  # roll added inertia -K_ṗ [kg m²]
    ("vehicle.added_inertia[1]", 0.0, 1.0),  # pitch added inertia -M_q̇ [kg m²]
)


class _Build:
    """The trial machine with overrides (a class, so the worker processes can unpickle it)."""

    def __init__(self, pack: str, parameters: str) -> None:
        self.pack, self.parameters = pack, parameters

    def __call__(self, values: Mapping[str, float]) -> ModelSpec:
        return build_model(self.pack, self.parameters, overrides=dict(values))  # type: ignore[arg-type]


def _logs(data: Path, pattern: str, exclude: set[str], smoothing: Any) -> list[AttitudeLog]:
    joints = {body: col for body, (_, col, _) in ARM_JOINTS.items()}
    offset = {body: off for body, (_, _, off) in ARM_JOINTS.items()}
    paths = sorted(p for p in glob.glob(str(data / "trials" / pattern)) if Path(p).stem not in exclude)
    # the pack's pitch is nose-down positive: the model's (NED) is nose-up positive
    return [read_attitude_log(p, joints, offset=offset, pitch_scale=-1.0, smoothing=smoothing) for p in paths]


def main(argv: list[str] | None = None) -> int:
    """Fit on the training logs, report the held-out ones; 0 on success, 1 on bad input."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument(
        "--data", type=Path, default=DEFAULT_PACK, help="the pack (default ../shared/reference/hinsdale-2023)"
    )
    p.add_argument("--out", type=Path, required=True, help="where identify.json goes")
    p.add_argument("--parameters", default="published", choices=("published", "as-applied"))
    p.add_argument("--train", default="traj[0-9]*.csv", help="training logs, a glob in trials/")
    p.add_argument("--test", default="traj_alt_*.csv", help="held-out logs, a glob in trials/")
    p.add_argument(
        "--dt", type=float, default=0.02, help="RK4 step [s] (default 0.02; the pitch period is ~2 s)"
    )
    p.add_argument("--settle", type=float, default=10.0, help="settle before each log [s] (default 10)")
    p.add_argument(
        "--smoothing",
        default="cubic",
        help="the joints' spline (default cubic: through the samples; 'smooth' picks λ by GCV, ~10 s a log)",
    )
    p.add_argument("--restarts", type=int, default=0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--max-nfev", type=int, default=30)
    p.add_argument(
        "--limit", type=int, default=None, help="use only the first N training logs (a quick check)"
    )
    args = p.parse_args(argv)
    pack = str(args.data)
    try:
        defaults = _flat(trial_parameters(pack, args.parameters))
        space = FunctionSpace(_Build(pack, args.parameters), defaults)
        params = [Parameter(path, lo, hi) for path, lo, hi in PARAMETERS]
        train = _logs(args.data, args.train, {DUPLICATE}, args.smoothing)
        test = _logs(args.data, args.test, {DUPLICATE}, args.smoothing)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    if args.limit:
        train = train[: args.limit]
    print(f"train {len(train)} logs, test {len(test)} logs, {len(params)} parameters", file=sys.stderr)
    result = identify(
        space, params, train, test,
        settings=ReplaySettings(dt=args.dt, settle=args.settle),
        restarts=args.restarts, seed=args.seed, workers=args.workers, max_nfev=args.max_nfev,
        progress=lambda line: print(line, file=sys.stderr, flush=True),
        extra={"model": "hinsdale-2023", "base_parameters": args.parameters, "space": "trial_parameters"},
    )  # fmt: skip
    path = result.save(args.out / "identify.json")
    s = result.to_dict()["summary"]
    for p_ in result.parameters:
        print(
            f"{p_.path:28s} {result.fitted[p_.path]:+.5g} ± {result.sigma[p_.path]:.2g} (start {p_.start:g})"
        )
    print(
        f"train median pitch RMSE {s['train_median_pitch_rmse_deg']:.3f} deg "
        f"(start values {s['train_start_median_pitch_rmse_deg']:.3f})"
    )
    print(f"held-out median pitch RMSE {s['test_median_pitch_rmse_deg']:.3f} deg (her simulator: 2.39)")
    print(f"held-out median roll RMSE {s['test_median_roll_rmse_deg']:.3f} deg (her simulator: 0.98)")
    print(
        f"static pitch change, {s['dpitch_logs']} segments: right sign {s['dpitch_sign_right_share']:.3f}, "
        f"|change| > 1.5 deg ({s['dpitch_big_logs']}): {s['dpitch_big_sign_right_share']:.3f}, "
        f"median abs error {s['dpitch_median_abs_error_deg']:.3f} deg"
    )
    print(f"wrote {path} ({result.wall_time:.0f} s)")
    return 0


def _flat(params: Mapping[str, Any]) -> dict[str, float]:
    """Every numeric leaf of :func:`trial_parameters` by its path."""
    out = {}
    for path in parameter_paths(params):
        node: Any = params
        for part in path.replace("]", "").replace("[", ".").split("."):
            node = node[int(part)] if part.isdigit() and isinstance(node, list) else node[part]
        if isinstance(node, int | float) and not isinstance(node, bool) and math.isfinite(node):
            out[path] = float(node)
    return out


if __name__ == "__main__":
    sys.exit(main())
