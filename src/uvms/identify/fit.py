"""Fit a machine's parameters to logged runs: bounded least squares, its uncertainty, held-out errors.

:func:`identify` minimises ``½ Σ r²`` over the training logs' residuals
(:mod:`uvms.identify.residuals`: simulated minus measured θ and φ at every compared sample) with
``scipy.optimize.least_squares`` (trust-region reflective, inside the bounds), in coordinates
scaled to the bounds, ``u = (x − lower) / (upper − lower)`` ∈ [0, 1]. The Jacobian is by forward
differences of step :data:`FD_STEP` in ``u`` (towards the inside at an upper bound), all its
columns replayed together, on every worker.

**Uncertainty.** At the optimum, ``Cov(x) = s² (JᵀJ)⁻¹`` with ``s² = Σ r² / (m − n)``
(m residuals, n parameters): the Gauss-Newton covariance, valid for independent residuals of one
variance (``weighting = "sample"``) and a model that can fit the data (``sigma``). Samples of a
real log are correlated (the model's error is smooth in time), so there it is a lower bound;
``sigma_log`` is the covariance robust to any correlation within a log, the logs independent of
each other (the cluster sandwich of Liang & Zeger 1986, :func:`_by_log`): the honest one for real
logs, if there are many. With ``restarts = k`` the fit is also started from ``k``
points drawn uniformly inside the bounds (seeded) and the spread of the optima that reach the best
cost (within 1 %) is reported beside it: a multimodal cost shows there.

**The split** is declared before any work: training and held-out logs by name, disjoint (a test
log also in training is refused). The held-out logs are replayed once, with the fitted values.
"""

from __future__ import annotations

import math
import os
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms.identify.logs import AttitudeLog
from uvms.identify.parameters import Parameter, ParameterError, ParameterSpace
from uvms.identify.residuals import LogErrors, LogRun, ReplaySettings, errors, run_log
from uvms.models import ModelError
from uvms.simulation.prescribed import JointSpeedWarning

__all__ = ["FD_STEP", "INPUTS", "Identification", "check_split", "identify", "read_identification"]

Array = npt.NDArray[np.float64]

FD_STEP = 1e-4
"""Forward-difference step of the Jacobian, a share of each parameter's bounds."""

INPUTS = "inputs.json"
"""The record of an identification's inputs, beside its ``identify.json`` (:meth:`Identification.save`)."""

SAME_COST = 0.01
"""Restarts whose cost is within this share of the best count in the spread."""


def check_split(train: Sequence[AttitudeLog], test: Sequence[AttitudeLog]) -> None:
    """Refuse an empty training set, a name twice, and any log in both sets: one line each."""
    if not train:
        raise ValueError("train: no logs; identification needs at least one training log")
    seen: set[str] = set()
    for which, logs in (("train", train), ("test", test)):
        names = set()
        for log in logs:
            if log.name in names:
                raise ValueError(f"{which}: log {log.name!r} is given twice; each log must be given once")
            names.add(log.name)
        if which == "test":
            both = sorted(names & seen)
            if both:
                raise ValueError(
                    f"test: log {both[0]!r} is also a training log ({len(both)} such); "
                    "the held-out logs must not be in training"
                )
        seen = names


# --- evaluation, in this process or on a pool of workers ------------------------------------------

_WORKER: dict[str, Any] = {}


def _init(space: ParameterSpace, logs: Sequence[AttitudeLog], settings: ReplaySettings) -> None:
    _WORKER.clear()
    _WORKER.update(space=space, logs=list(logs), settings=settings)


def _task(values: Mapping[str, float], index: int) -> LogRun:
    key = tuple(sorted(values.items()))
    built: dict[tuple[tuple[str, float], ...], Any] = _WORKER.setdefault("built", {})
    if key not in built:  # one build per parameter set, not per log
        if len(built) > 16:
            built.clear()
        try:
            built[key] = _WORKER["space"].build(values)
        except ModelError as exc:
            shown = ", ".join(f"{k} = {v:.6g}" for k, v in values.items())
            raise ModelError(
                [f"the search reached a model that is not valid ({shown}); narrow the bounds:", *exc.messages]
            ) from None
    return run_log(built[key], _WORKER["logs"][index], _WORKER["settings"])


class _Evaluator:
    """Replays every log for many parameter sets at once, on ``workers`` processes (1: here)."""

    def __init__(
        self, space: ParameterSpace, logs: Sequence[AttitudeLog], settings: ReplaySettings, workers: int
    ) -> None:
        self.logs = list(logs)
        self.pool: ProcessPoolExecutor | None = None
        _init(space, self.logs, settings)
        if workers > 1:
            import multiprocessing

            self.pool = ProcessPoolExecutor(
                workers, mp_context=multiprocessing.get_context("spawn"), initializer=_init,
                initargs=(space, self.logs, settings),
            )  # fmt: skip
        # longest first, so the pool ends together
        self.order = sorted(range(len(self.logs)), key=lambda i: -self.logs[i].t.size)
        self.count = 0

    def runs(self, sets: Sequence[Mapping[str, float]]) -> list[list[LogRun]]:
        self.count += len(sets)
        jobs = [(k, i) for k in range(len(sets)) for i in self.order]
        out: list[list[LogRun | None]] = [[None] * len(self.logs) for _ in sets]
        if self.pool is None:
            for k, i in jobs:
                out[k][i] = _task(sets[k], i)
        else:
            futures = {(k, i): self.pool.submit(_task, dict(sets[k]), i) for k, i in jobs}
            for (k, i), fut in futures.items():
                out[k][i] = fut.result()
        return [[r for r in row if r is not None] for row in out]

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(cancel_futures=True)


# --- the result --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Identification:
    """A finished identification: the fitted values, their uncertainty, the split and the errors.

    ``fitted``, ``sigma`` by path (``sigma`` from the covariance, ``sigma_log`` from the one robust to
    correlation within a log; ``spread`` the standard deviation
    over the restarts that reached the best cost, None without restarts); ``covariance`` (n × n, the
    parameters' order); ``train``, ``test`` the errors per log with the fitted values, ``train_start``
    with the start values.
    """

    parameters: tuple[Parameter, ...]
    fitted: Mapping[str, float]
    sigma: Mapping[str, float]
    covariance: Array
    cost: float
    start_cost: float
    residual_sigma: float
    n_residuals: int
    nfev: int
    message: str
    train: tuple[LogErrors, ...]
    test: tuple[LogErrors, ...]
    train_start: tuple[LogErrors, ...]
    settings: ReplaySettings
    seed: int
    wall_time: float
    restarts: tuple[Mapping[str, Any], ...] = ()
    spread: Mapping[str, float] | None = None
    sigma_log: Mapping[str, float] | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The stored form (``identify.json``); ``fitted`` also in the form the validation scripts read."""
        from uvms.versions import versions

        sd = np.sqrt(np.clip(np.diag(self.covariance), 0.0, None))
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = self.covariance / np.outer(sd, sd)
        return {
            "kind": "uvms.identify",
            "format": 1,
            **dict(self.extra),
            "fitted": {
                p.path: {
                    "value": self.fitted[p.path],
                    "sigma": self.sigma[p.path],
                    "sigma_log": None if self.sigma_log is None else self.sigma_log[p.path],
                    "spread": None if self.spread is None else self.spread[p.path],
                    "start": p.start,
                    "lower": p.lower,
                    "upper": p.upper,
                }
                for p in self.parameters
            },
            "covariance": self.covariance.tolist(),
            "correlation": corr.tolist(),
            "cost": self.cost,
            "start_cost": self.start_cost,
            "residual_sigma_deg": self.residual_sigma,
            "n_residuals": self.n_residuals,
            "nfev": self.nfev,
            "message": self.message,
            "split": {"train": [e.name for e in self.train], "test": [e.name for e in self.test]},
            "train": [e.to_dict() for e in self.train],
            "train_start": [e.to_dict() for e in self.train_start],
            "test": [e.to_dict() for e in self.test],
            "summary": summary(self),
            "settings": self._settings(),
            "restarts": [dict(r) for r in self.restarts],
            "seed": self.seed,
            "wall_time_s": self.wall_time,
            "versions": versions(),
        }

    def _settings(self) -> dict[str, Any]:
        return {
            "dt": self.settings.dt,
            "settle": self.settings.settle,
            "hold": list(self.settings.hold),
            "start": self.settings.start,
            "pitch_weight": self.settings.pitch_weight,
            "roll_weight": self.settings.roll_weight,
            "weighting": self.settings.weighting,
            "fd_step": FD_STEP,
        }

    def inputs(self) -> dict[str, Any]:
        """What the fit was given (``inputs.json``): files and their digests, parameters, split, settings."""
        return {
            "kind": "uvms.identify.inputs",
            "format": 1,
            **dict(self.extra),
            "parameters": [
                {"path": p.path, "start": p.start, "lower": p.lower, "upper": p.upper}
                for p in self.parameters
            ],
            "split": {"train": [e.name for e in self.train], "test": [e.name for e in self.test]},
            "settings": self._settings(),
            "restarts": len(self.restarts),
            "seed": self.seed,
        }

    def save(self, path: str | Path) -> Path:
        """Write :meth:`to_dict` as JSON, atomically, with its checksum record; returns the path.

        Beside it, written first, :data:`INPUTS` (:meth:`inputs`). Both checksum records name the
        SHA-256 of ``inputs.json`` as their group, and ``identify.json`` holds it as
        ``inputs_sha256``: an ``identify.json`` copied in from another identification (with its
        record) belongs to other inputs, and :func:`read_identification` refuses it.
        """
        import hashlib
        import json

        from uvms.atomic import json_safe, write_checked, write_json_checked

        path = Path(path)
        text = json.dumps(json_safe(self.inputs()), indent=2) + "\n"
        group = hashlib.sha256(text.encode("utf-8")).hexdigest()
        write_checked(path.with_name(INPUTS), lambda tmp: tmp.write_text(text, encoding="utf-8"), group)
        write_json_checked(path, {**self.to_dict(), "inputs_sha256": group}, group)
        return path


def read_identification(path: str | Path) -> dict[str, Any]:
    """The stored form of an identification (``identify.json``, :meth:`Identification.save`), verified.

    Its inputs' record (:data:`INPUTS`, beside it) is verified first, then ``identify.json`` as a
    part of the same identification (the group of its checksum record).

    Raises
    ------
    ValueError
        One line naming the file: it or ``inputs.json`` fails its checksum record, has none
        (written by hand or by an older uvms), or is missing; ``identify.json`` is another
        identification's (other inputs), is not JSON, or holds no ``fitted`` table.
    """
    import json

    from uvms.atomic import verify

    path = Path(path)
    again = "run `uvms identify ... --out DIR` again"
    group = str(verify(path.with_name(INPUTS), None, again)["group"])
    verify(path, group, again)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: cannot read it as JSON ({exc}); {again}") from None
    if not isinstance(data, dict) or not isinstance(data.get("fitted"), dict) or not data["fitted"]:
        raise ValueError(f"{path}: no 'fitted' table of parameter path -> value; {again}")
    return data


def summary(result: Identification) -> dict[str, float | int | None]:
    """Medians of the RMSEs [deg] of the training and held-out logs, and the static pitch changes."""

    def med(values: list[float]) -> float | None:
        return float(np.median(values)) if values else None

    logs = list(result.train) + list(result.test)
    sim = np.array([e.dpitch for e in logs])
    meas = np.array([e.dpitch_measured for e in logs])
    big = np.abs(meas) > 1.5
    return {
        "train_median_pitch_rmse_deg": med([e.pitch_rmse for e in result.train]),
        "train_median_roll_rmse_deg": med([e.roll_rmse for e in result.train]),
        "test_median_pitch_rmse_deg": med([e.pitch_rmse for e in result.test]),
        "test_median_roll_rmse_deg": med([e.roll_rmse for e in result.test]),
        "train_start_median_pitch_rmse_deg": med([e.pitch_rmse for e in result.train_start]),
        "train_start_median_roll_rmse_deg": med([e.roll_rmse for e in result.train_start]),
        "dpitch_logs": len(logs),
        "dpitch_sign_right_share": float(np.mean(np.sign(sim) == np.sign(meas))) if logs else None,
        "dpitch_big_logs": int(big.sum()),
        "dpitch_big_sign_right_share": float(np.mean(np.sign(sim[big]) == np.sign(meas[big])))
        if big.any()
        else None,
        "dpitch_median_abs_error_deg": med(np.abs(sim - meas).tolist()),
    }


def _by_log(J: Array, r: Array, sizes: Sequence[int], bread: Array) -> Array:
    """The covariance robust to correlation within each log (the logs independent of each other).

    ``(JᵀJ)⁻¹ (Σ_g J_gᵀ r_g r_gᵀ J_g) (JᵀJ)⁻¹ · G/(G − 1)`` over the G logs' rows g (Liang & Zeger
    1986, the cluster "sandwich"); one log gives the plain ``(JᵀJ)⁻¹ JᵀrrᵀJ (JᵀJ)⁻¹``.
    """
    meat = np.zeros((J.shape[1], J.shape[1]))
    start = 0
    for size in sizes:
        score = J[start : start + size].T @ r[start : start + size]
        meat += np.outer(score, score)
        start += size
    groups = len(sizes)
    factor = groups / (groups - 1) if groups > 1 else 1.0
    out: Array = factor * bread @ meat @ bread
    return out


def _warn_speeds(runs: Sequence[LogRun]) -> None:
    """One warning for every log whose joints exceed their rated speed (replayed as given)."""
    fast = [
        (r.max_speed_ratio, r.name) for r in runs if r.max_speed_ratio is not None and r.max_speed_ratio > 1
    ]
    if fast:
        worst, name = max(fast)
        warnings.warn(
            f"{len(fast)} of {len(runs)} logs move a joint faster than its rated speed, up to {worst:.2f}x "
            f"({name}); replayed as given (the plant does not limit joint speeds)",
            JointSpeedWarning,
            stacklevel=3,
        )


# --- the fit -----------------------------------------------------------------------------------


def _resolved(parameters: Sequence[Parameter], space: ParameterSpace) -> tuple[Parameter, ...]:
    """Each parameter with its start (the machine's value where none is given), checked."""
    if not parameters:
        raise ParameterError("parameters: none given; name at least one (PATH=START:LOWER:UPPER)")
    out = []
    paths: set[str] = set()
    for p in parameters:
        if p.path in paths:
            raise ParameterError(f"parameter {p.path!r}: given twice; each parameter once")
        paths.add(p.path)
        own = space.value(p.path)  # refuses a path the machine does not have
        start = own if p.start is None else p.start
        p.check_start(start)
        out.append(replace(p, start=start))
    return tuple(out)


def identify(
    space: ParameterSpace,
    parameters: Sequence[Parameter],
    train: Sequence[AttitudeLog],
    test: Sequence[AttitudeLog] = (),
    *,
    settings: ReplaySettings | None = None,
    restarts: int = 0,
    seed: int = 0,
    workers: int | None = None,
    max_nfev: int = 50,
    progress: Callable[[str], None] | None = None,
    extra: Mapping[str, Any] | None = None,
) -> Identification:
    """Fit ``parameters`` of the machine ``space`` to the ``train`` logs; report the ``test`` logs' errors.

    Parameters
    ----------
    space
        The machine and how its numbers are named (:class:`~uvms.identify.SpecSpace` for a
        :class:`~uvms.models.ModelSpec`).
    parameters
        What is fitted: paths, starts, bounds.
    train, test
        The training and held-out logs (disjoint, by name).
    settings
        How each log is replayed and weighed (:class:`ReplaySettings`).
    restarts
        Extra starts drawn uniformly inside the bounds (seeded by ``seed``).
    seed
        Seed of the restarts' draws (recorded).
    workers
        Processes replaying the logs; default every core (at most the logs × parameters + 1);
        1 runs here.
    max_nfev
        Iterations of each least-squares run (``least_squares``' ``max_nfev``).
    progress
        Called with one line after each evaluation of every log.
    extra
        Stored with the result (e.g. the model's name, the base parameter set).

    Raises
    ------
    ParameterError, ValueError
        Bad input, one line, before any replay.
    """
    from scipy.optimize import least_squares

    settings = settings or ReplaySettings()
    check_split(train, test)
    params = _resolved(parameters, space)
    if isinstance(restarts, bool) or not isinstance(restarts, int) or restarts < 0:
        raise ValueError(f"restarts = {restarts!r}: must be an integer >= 0")
    if isinstance(max_nfev, bool) or not isinstance(max_nfev, int) or max_nfev < 1:
        raise ValueError(f"max_nfev = {max_nfev!r}: must be an integer >= 1")
    n = len(params)
    if workers is None:
        workers = min(os.cpu_count() or 1, len(train) * (n + 1))
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers = {workers!r}: must be an integer >= 1")
    lo = np.array([p.lower for p in params])
    width = np.array([p.upper for p in params]) - lo
    u_start = (np.array([p.start for p in params]) - lo) / width
    say = progress or (lambda line: None)
    began = time.perf_counter()

    def values(u: Array) -> dict[str, float]:
        return {p.path: float(lo[i] + width[i] * u[i]) for i, p in enumerate(params)}

    ev = _Evaluator(space, train, settings, workers)
    cache: dict[bytes, Array] = {}

    def residuals(sets: list[Array]) -> list[Array]:
        todo = [u for u in sets if u.tobytes() not in cache]
        if todo:
            for u, runs in zip(todo, ev.runs([values(u) for u in todo]), strict=True):
                cache[u.tobytes()] = np.concatenate([r.residual(settings) for r in runs])
        return [cache[u.tobytes()] for u in sets]

    best = [math.inf]

    def fun(u: Array) -> Array:
        r = residuals([np.asarray(u, dtype=np.float64)])[0]
        cost = 0.5 * float(r @ r)
        best[0] = min(best[0], cost)
        say(
            f"evaluation {ev.count}: cost {cost:.6g} (best {best[0]:.6g}), "
            f"{', '.join(f'{k} = {v:.6g}' for k, v in values(u).items())}; "
            f"{time.perf_counter() - began:.1f} s"
        )
        return r

    def jac(u: Array) -> Array:
        u = np.asarray(u, dtype=np.float64)
        steps = np.where(u + FD_STEP <= 1.0, FD_STEP, -FD_STEP)
        shifted = [u + steps[i] * np.eye(n)[i] for i in range(n)]
        r0, *rs = residuals([u, *shifted])
        return np.stack([(r - r0) / steps[i] for i, r in enumerate(rs)], axis=1)

    try:
        start_runs = ev.runs([values(u_start)])[0]
        cache[u_start.tobytes()] = np.concatenate([r.residual(settings) for r in start_runs])
        r_start = cache[u_start.tobytes()]
        _warn_speeds(start_runs)
        starts = [u_start]
        rng = np.random.default_rng(seed)
        starts += [rng.uniform(0.0, 1.0, n) for _ in range(restarts)]
        fits = []
        for k, u0 in enumerate(starts):
            say(f"least squares from start {k} of {len(starts)}")
            fits.append(
                least_squares(
                    fun, u0, jac=jac, bounds=(0.0, 1.0), x_scale=1.0, max_nfev=max_nfev, method="trf"
                )
            )
        fit = min(fits, key=lambda f: float(f.cost))
        u = np.asarray(fit.x, dtype=np.float64)
        J = jac(u) / width  # d r / d x
        r = residuals([u])[0]
        m = r.size
        s2 = float(r @ r) / max(m - n, 1)
        bread = np.linalg.pinv(J.T @ J)
        cov = s2 * bread
        cov_log = _by_log(J, r, [2 * int(log.compared().sum()) for log in train], bread)
        fitted = values(u)
        sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
        train_runs = ev.runs([fitted])[0]
    finally:
        ev.close()
    test_runs: list[LogRun] = []
    if test:
        ev_test = _Evaluator(space, test, settings, min(workers, len(test)))
        try:
            test_runs = ev_test.runs([fitted])[0]
        finally:
            ev_test.close()
    spread = None
    if restarts:
        near = [f for f in fits if f.cost <= fit.cost * (1 + SAME_COST) + 1e-300]
        xs = np.array([lo + width * f.x for f in near])
        spread = {
            p.path: float(np.std(xs[:, i], ddof=1)) if len(near) > 1 else 0.0 for i, p in enumerate(params)
        }
    wall = time.perf_counter() - began
    say(f"done in {wall:.1f} s: cost {0.5 * float(r_start @ r_start):.6g} -> {float(fit.cost):.6g}")
    return Identification(
        parameters=params,
        fitted=fitted,
        sigma={p.path: float(sd[i]) for i, p in enumerate(params)},
        sigma_log={p.path: float(math.sqrt(max(cov_log[i, i], 0.0))) for i, p in enumerate(params)},
        covariance=cov,
        cost=float(fit.cost),
        start_cost=0.5 * float(r_start @ r_start),
        residual_sigma=math.sqrt(s2),
        n_residuals=m,
        nfev=sum(int(f.nfev) for f in fits),
        message=str(fit.message),
        train=tuple(errors(x) for x in train_runs),
        test=tuple(errors(x) for x in test_runs),
        train_start=tuple(errors(x) for x in start_runs),
        settings=settings,
        seed=seed,
        wall_time=wall,
        restarts=tuple(
            {"start": values(s), "fitted": values(np.asarray(f.x)), "cost": float(f.cost)}
            for s, f in zip(starts, fits, strict=True)
        ),
        spread=spread,
        extra=dict(extra or {}),
    )
