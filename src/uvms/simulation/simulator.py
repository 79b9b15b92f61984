"""A controller in Python on the one compiled loop: ``Simulator(scenario, seed)``, a control period a step.

:class:`Simulator` runs the very kernel every compiled run runs
(:func:`uvms.simulation.kernel.run`), cut into one call per control period ``T_c``: the
kernel stops after the controller model of a period (sensed, task space, ``τ̂``) and hands over
the **observation**; :meth:`Simulator.step` writes the **command** into its work record and calls
it again, which applies it (null-space command, observer, actuation, ``T_c / dt`` RK4 steps of the
plant, metrics, log) and stops after the next period's controller model. No second loop: a
Python controller that computes what a compiled one computes gives its run bit for bit
(``examples/python_csmc.py``, ``tests/simulation/test_simulator.py``), and :meth:`Simulator.result`
is the same :class:`~uvms.simulation.result.Result` a compiled run gives.

**Observation** (a dict of read-only arrays, :attr:`Simulator.observation_names`; views of the
simulator's state, overwritten by the next step: copy what you keep). ``m`` task rows (earth
frame: x, y[, z][, ω_x, ω_y, ω_z]), ``nq``, ``nv`` coordinates; everything measured is seen through
the sensors (their noise and bias), every model quantity is the controller's nominal model's
(perturbed by the scenario's uncertainty, no current, no disturbance):

============  ===========  ==============================================================
name          shape        meaning [unit]
============  ===========  ==============================================================
t             ()           time of the period [s]
mu_d          (m,)         desired μ_d [m] (orientation rows: 0)
mu_d_dot      (m,)         desired μ̇_d [m/s] (orientation rows: 0)
mu_d_ddot     (m,)         desired μ̈_d [m/s²] (orientation rows: 0)
mu            (m,)         measured μ [m] (orientation rows: −e_o [rad])
mu_dot        (m,)         measured μ̇ = J v_m [m/s; rad/s]
e             (m,)         measured error μ_d − μ [m] (orientation rows: e_o [rad])
e_dot         (m,)         measured error rate μ̇_d − μ̇ [m/s] (orientation rows: −ω [rad/s])
q             (nq,)        measured configuration q_m [m, rad; a free base's attitude a quaternion]
v             (nv,)        measured velocities v_m [m/s, rad/s]
Lam           (m, m)       Λ̂, the task-space inertia [kg; kg m²]
N_mu          (m,)         N̂_μ, the task-space bias forces [N; N m]
J             (m, nv)      J, the task Jacobian
Jbar          (nv, m)      J̄ = M̂⁻¹ Jᵀ Λ̂, its dynamically consistent inverse
P_N           (nv, nv)     P_N = I − Jᵀ J̄ᵀ, the null-space projector
g             (nv,)        ĝ(q_m), the restoring forces (weight, buoyancy) on the left of M v̇ + n = τ [N, N m]
tau_hat       (m,)         τ̂_dis of the label's observer [N; N m] (0 without one)
============  ===========  ==============================================================

**Command** (:attr:`Simulator.command_names`): an array, the simulator's ``command`` kind, or a
mapping with it and optionally ``s`` and ``ds``:

- ``F_mu`` (m,): the task-space force F_μ [N; N m]; the kernel adds the null-space command,
  ``τ = Jᵀ F_μ + P_N τ₀``, as after a compiled law (subtract ``tau_hat`` yourself to use the observer);
- ``tau`` (nv,): generalized forces τ [N, N m], applied as they are (a joint-space controller);
  the observer and the lumped disturbance take their task-space force ``F_μ = J̄ᵀ τ``;
- ``s`` (m,): the controller's sliding variable [m/s] (default 0): the reaching time (against the
  label's boundary layer Φ), the log's ``s`` and ``V``, and the observer's coupling term read it;
- ``ds`` (m,): ``∂s/∂ė`` (default 0), the observer's coupling term's factor (eq. 20).

A command of the wrong shape, NaN or inf stops the run: :class:`~uvms.errors.CommandError` names
the entry, the value, the rule, the time and the period, and carries the result up to there.

**The label** (``Simulator(scenario, seed, label="csmc")``) gives what is not the law: its
observer (``"csmc+do"``: ``tau_hat``), its gains' boundary layer Φ for the reaching time, and every
setting of the run (``simulate``'s keywords); its controller's law is not run. So the result is
not that label's: its :attr:`~uvms.simulation.result.Result.label` is the Python controller's,
``python:<name>`` and the label's observer (``python:PythonCSMC+do``: :func:`python_label`), its
run a :class:`PythonRun` whose ``settings_from`` names the label it took the rest from; a saved
run folder (``python-PythonCSMC_do``) and a comparison's row keep the two apart.

**Ctrl-C.** Where the period stands is read from the work record (its period, its status), never
kept beside it in Python: a ``KeyboardInterrupt`` that lands while the compiled step runs comes
out after its period is done (the kernel, on the calling thread, finishes the period first), and
the simulator stays at that period, the next :meth:`~Simulator.step` going on from there as if
nothing had happened. :func:`run_controller` turns it into
:class:`~uvms.errors.SimulationInterrupted` with the periods done so far. **Cost:** one
kernel call per period (the compiled function's own entry point, no dispatch), so a trivial
Python controller adds some microseconds to each period (``benchmarks/python_controller.py``).
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from typing import Any

import numba
import numpy as np
import numpy.typing as npt

from uvms.controllers.base import AXIS, TaskView
from uvms.errors import CommandError, SimulationDiverged, SimulationInterrupted
from uvms.rng import seed_state
from uvms.simulation import kernel as SK
from uvms.simulation.closed_loop import resolve_run
from uvms.simulation.general import GeneralRun, kernel_tables, new_log, pack_general, run_result
from uvms.simulation.interrupt import stop_flag
from uvms.simulation.result import Result

__all__ = [
    "COMMAND_NAMES",
    "NAME_RULE",
    "OBSERVATION_NAMES",
    "PYTHON",
    "PythonRun",
    "Simulator",
    "controller_name",
    "python_label",
    "run_controller",
    "simulate",
]

Array = npt.NDArray[np.float64]

OBSERVATION_NAMES = tuple(name for name in TaskView._fields if name != "Tc")
"""The observation's entries, in order (the module's table gives their shapes and units): the
fields of a compiled task-view law's :class:`~uvms.controllers.base.TaskView`, but the control
period ``Tc`` (:attr:`Simulator.control_period`)."""

COMMAND_NAMES = ("F_mu", "tau", "s", "ds")
"""The command's entries: one of ``F_mu`` and ``tau`` (the simulator's kind), ``s`` and ``ds``."""

_FIELDS = {
    "t": "t",
    "mu_d": "ob_mu_d",
    "mu_d_dot": "ob_mu_d_dot",
    "mu_d_ddot": "ob_mu_d_ddot",
    "mu": "ob_mu",
    "mu_dot": "mu_dot",
    "e": "e",
    "e_dot": "ob_e_dot",
    "q": "qm",
    "v": "vm",
    "Lam": "Lam",
    "N_mu": "Nmu",
    "J": "J",
    "Jbar": "Jbar",
    "P_N": "PN",
    "g": "g_hat",
    "tau_hat": "tau_hat",
}
"""Each observation's field of the kernel's work record (:data:`~uvms.simulation.kernel.LOOP`)."""


PYTHON = "python:"
"""The prefix of a Python controller's name in its run's label (``python:PythonCSMC``): a compiled
controller's key (:data:`uvms.plugins.KEY_RULE`, lower-case letters, digits and ``_``) never has it."""

NAME_RULE = re.compile(r"^[A-Za-z_][A-Za-z0-9_.-]*$")
"""A Python controller's name: letters, digits, ``_``, ``.`` and ``-``, starting with a letter or
``_`` (a class name always is one); it goes into the label, before ``+observer``, and the run folder."""


def python_label(name: Any, field: str = "name") -> str:
    """``python:`` and ``name``, checked: the controller's name in its run's label (``python:PythonCSMC``).

    A ``name`` outside :data:`NAME_RULE` is refused in one line naming ``field``.
    """
    if not isinstance(name, str) or not NAME_RULE.match(name):
        raise ValueError(
            f"{field} = {name!r}: must be letters, digits, '_', '.' or '-', starting with a letter or '_' "
            "(it names the run: python:NAME)"
        )
    return PYTHON + name


def controller_name(controller: Any) -> str:
    """A Python controller's name: its ``name`` attribute if it has one, else its class's name."""
    name = getattr(controller, "name", None)
    return type(controller).__name__ if name is None else name


@dataclass(frozen=True)
class PythonRun(GeneralRun):
    """The resolved run of a Python controller: ``controller`` is its name (``python:PythonCSMC``).

    Everything else is the run of the compiled label ``settings_from`` (its observer, gains, seed,
    scenario, settings) whose law the controller replaced; so :attr:`label` is
    ``python:NAME[+observer]`` and never that label.
    """

    settings_from: str = ""
    """The compiled label whose observer and settings the run took (``"csmc+do"``)."""

    @classmethod
    def of(cls, run: GeneralRun, name: str) -> PythonRun:
        """``run`` (the compiled label's) as the run of the Python controller ``name`` (``python:...``)."""
        values = {f.name: getattr(run, f.name) for f in fields(run)}
        return cls(**{**values, "controller": name}, settings_from=run.label)


class Simulator:
    """One run of ``scenario`` with ``seed``, advanced one control period per :meth:`step` by a command.

    Parameters
    ----------
    scenario
        A planar :class:`~uvms.scenario.Scenario` (``uvms.scenario.paper()``) or a
        :class:`~uvms.scenario.GeneralScenario` (``uvms.scenario.spatial()``): every machine of the
        one loop.
    seed
        The run's seed: the controller model's error and the sensor noise, as a compiled run's.
    label
        The compiled label whose observer and settings the run takes (its law is replaced by the
        command; see the module's text). Default ``"csmc"``: no observer.
    command
        ``"F_mu"`` (a task-space force, m values) or ``"tau"`` (generalized forces, nv values).
    name
        The controller's name: the result's label is ``python:name`` and the label's observer
        (default ``Simulator``; :func:`run_controller` gives the controller's,
        :func:`controller_name`; :data:`NAME_RULE`).
    gains, **general
        As :func:`uvms.simulate` takes them (the label's gains: its Φ; a general scenario's
        observer settings).
    """

    observation_names = OBSERVATION_NAMES
    command_names = COMMAND_NAMES

    def __init__(
        self,
        scenario: Any,
        seed: int = 0,
        *,
        label: str = "csmc",
        command: str = "F_mu",
        name: str = "Simulator",
        gains: Any | None = None,
        **general: Any,
    ) -> None:
        if command not in ("F_mu", "tau"):
            raise ValueError(
                f"command = {command!r}: must be 'F_mu' (a task-space force) or 'tau' (generalized forces)"
            )
        label_of = python_label(name)
        self.run: GeneralRun = resolve_run(scenario, label, seed=seed, gains=gains, **general)
        """The resolved run of ``label``, whose settings the simulator takes (its law is not run)."""
        self._result_run = PythonRun.of(self.run, label_of)
        C, true, model = pack_general(self.run)
        C[0]["ctrl"] = SK.EXTERNAL
        C[0]["ctrl_view"] = AXIS  # the label's law, per axis or task-view, is not run
        self._C = C
        self._tables = kernel_tables(true, model)
        self._log = new_log(self.run.scenario)
        self._out = np.zeros(1, SK.OUT)
        self._state = np.zeros(1, SK.WORK)
        self._rng = seed_state(np.random.SeedSequence(self.run.seed).spawn(2)[1])
        self._stop = stop_flag()
        c = C[0]
        self.m = int(c["m"])
        """Task rows."""
        self.nq = int(c["nq"])
        self.nv = int(c["nv"])
        self.control_period = float(c["dt"] * c["n_sub"])
        """``T_c`` [s]."""
        self.periods = int(c["n_ctrl"])
        """Control periods in the run."""
        self.command = command
        self._n_cmd = self.m if command == "F_mu" else self.nv
        self._cmd = self._state["cmd"][0, : self._n_cmd]
        self._s = self._state["cmd_s"][0, : self.m]
        self._ds = self._state["cmd_ds"][0, : self.m]
        fields = SK.WORK.fields
        assert fields is not None
        start, end = fields["cmd"][1], fields["cmd_ds"][1] + SK.WORK["cmd_ds"].itemsize
        n = SK.MAX_NV + 2 * SK.MAX_AXES
        assert end - start == 8 * n  # adjacent fields, so that one check sees them all
        self._block = np.ndarray((n,), np.float64, self._state, start)  # cmd, cmd_s, cmd_ds
        self._given = False  # the last command gave s or ds
        self._stopped = False  # a bad command stopped the run
        self._observation = self._views()
        self._reset = False  # reset() has run
        # The work record's period and status, where the run stands: memoryviews, read as Python ints
        # (about 0.1 µs a read, a seventh of an array's element) in every step.
        self._at = self._state["k"].data
        self._status = self._state["status"].data
        self._kernel: Callable[..., int] = SK.run
        self._head = (*self._tables, self._C, self._state, self._rng, self._log, self._out)

    def _views(self) -> dict[str, Array]:
        m, nq, nv = self.m, self.nq, self.nv
        shapes: dict[str, tuple[int, ...]] = {
            "t": (),
            "q": (nq,),
            "v": (nv,),
            "Lam": (m, m),
            "J": (m, nv),
            "Jbar": (nv, m),
            "P_N": (nv, nv),
            "g": (nv,),
        }
        out: dict[str, Array] = {}
        for name in OBSERVATION_NAMES:
            shape = shapes.get(name, (m,))
            flat = self._state[_FIELDS[name]].reshape(-1)
            view = flat[: int(np.prod(shape))].reshape(shape)
            assert np.shares_memory(view, self._state), name  # a view: the kernel's writes show
            view.flags.writeable = False
            out[name] = view
        return out

    @property
    def time(self) -> float:
        """The time reached [s]."""
        return float(self._state["t"][0])

    @property
    def _k(self) -> int:
        """The period whose command is next, read from the work record; -1 before reset."""
        return int(self._at[0]) if self._reset else -1

    @property
    def done(self) -> bool:
        """Whether the run is over (completed, diverged, or stopped by a bad command)."""
        return self._over(self._k)

    def _over(self, k: int) -> bool:
        """Whether the run is over, at period ``k`` (the work record's)."""
        return self._stopped or self._status[0] != 0 or k >= self.periods

    def reset(self) -> dict[str, Array]:
        """Start the run again from its initial state: the observation of period 0."""
        self._state[:] = np.zeros(1, SK.WORK)
        self._out[:] = np.zeros(1, SK.OUT)
        self._rng[:] = seed_state(np.random.SeedSequence(self.run.seed).spawn(2)[1])
        self._state["cmd_kind"] = SK.TASK_FORCE if self.command == "F_mu" else SK.GENERALIZED
        self._given = False
        self._stopped = False
        args = (*self._head, 0, self._stop)
        compile_ = getattr(SK.run, "compile", None)  # None when NUMBA_DISABLE_JIT=1
        if compile_ is not None:  # the compiled function itself: no type dispatch on each call
            self._kernel = compile_(tuple(numba.typeof(a) for a in args))  # type: ignore[no-untyped-call]
        self._reset = False
        self._kernel(*args)
        self._reset = True
        return self._observation

    def step(self, command: Any) -> tuple[dict[str, Array], bool]:
        """Apply ``command`` over the current period: the next observation, and whether the run is over.

        When the run is over (its last period done, or the state diverged), the observation is
        the last one and :meth:`result` holds the run.
        """
        k = self._k  # read once a step: each read of the record costs (benchmarks/python_controller.py)
        if k < 0:
            raise RuntimeError("Simulator.step before reset(): call reset() first")
        if self._over(k):
            raise RuntimeError(f"the run is over at t = {self.time:g} s: reset() starts it again")
        self._write(command)
        self._kernel(*self._head, k + 1, self._stop)  # the period and status: in the work record
        return self._observation, self._over(self._at[0])

    def _write(self, command: Any) -> None:
        """The command into the work record, or a :class:`CommandError` (the run then stops)."""
        if type(command) is np.ndarray and command.shape == self._cmd.shape and command.dtype.kind == "f":
            self._cmd[:] = command  # the common case: an array of the command's kind
            if self._given:  # s, ds of the last command: back to 0
                self._s[:] = 0.0
                self._ds[:] = 0.0
                self._given = False
        else:
            self._write_checked(command)
        if not np.isfinite(self._block).all():  # one look at every entry of cmd, cmd_s and cmd_ds
            for name, x in ((self.command, self._cmd), ("s", self._s), ("ds", self._ds)):
                if not np.isfinite(x).all():
                    self._refuse(name, x.copy(), "must be finite (no NaN or inf)")

    def _write_checked(self, command: Any) -> None:
        if isinstance(command, Mapping):
            unknown = [k for k in command if k not in (self.command, "s", "ds")]
            if unknown:
                self._refuse(
                    unknown[0], command[unknown[0]], f"not an entry of this command ({self.command}, s, ds)"
                )
            if self.command not in command:
                self._refuse(self.command, None, "missing: the command's force")
            main, s, ds = command[self.command], command.get("s", 0.0), command.get("ds", 0.0)
            self._given = True
        else:
            main, s, ds = command, 0.0, 0.0
        x = self._numbers(self.command, main, self._n_cmd, scalar=False)
        xs = self._numbers("s", s, self.m, scalar=True)
        xd = self._numbers("ds", ds, self.m, scalar=True)
        self._cmd[:] = x
        self._s[:] = xs
        self._ds[:] = xd

    def _numbers(self, name: str, value: Any, n: int, *, scalar: bool) -> Array:
        try:
            a = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            self._refuse(name, value, f"must be {n} numbers")
        if a.shape != (n,) and not (scalar and a.ndim == 0):
            self._refuse(name, value, f"must have shape ({n},), not {a.shape}")
        return a

    def _refuse(self, name: str, value: Any, rule: str) -> None:
        shown = np.array2string(np.asarray(value), precision=6) if value is not None else ""
        self._stopped = True
        raise CommandError(
            f"command {name}{' = ' + shown if shown else ''}: {rule}; the run stops at t = {self.time:g} s "
            f"(control period {self._k}), its result so far on .result",
            time=self.time,
            period=self._k,
            result=self.result(),
        )

    def result(self) -> Result:
        """The run's :class:`~uvms.simulation.result.Result` so far (``"interrupted"`` before its end).

        Its run is a :class:`PythonRun`: the label is the simulator's ``name`` (and the observer).
        """
        out = self._out.copy()
        if out[0]["status"] == SK.STATUS["completed"] and self._k < self.periods:
            out[0]["status"] = SK.STATUS["interrupted"]
        return run_result(self._result_run, self._C, self._log.copy(), out)


def run_controller(run_args: dict[str, Any], controller: Any) -> Result:
    """``controller`` (``reset(simulator)``, then called with each observation) on a :class:`Simulator`.

    ``run_args`` are the simulator's arguments (scenario, seed, label, gains, ...); the result's
    label is the controller's (``python:`` and :func:`controller_name`: its ``name`` or its
    class's name, then the label's observer). The result of a completed run; raises
    :class:`~uvms.errors.SimulationDiverged` or :class:`~uvms.errors.SimulationInterrupted` (Ctrl-C,
    in the controller or in the compiled step: the periods done so far, the one under way when it
    came in the step) with the partial result as ``.result``, as a compiled run does. An exception
    of the controller comes out as it is, with a note of the time and the period and the partial
    result as ``.result``.
    """
    if not callable(controller) or not callable(getattr(controller, "reset", None)):
        raise ValueError(
            f"controller = {controller!r}: must have reset(simulator) and be called with each observation"
        )
    name = controller_name(controller)
    python_label(name, "controller.name")  # checked before the run
    sim = Simulator(**run_args, name=name)
    controller.reset(sim)
    observation = sim.reset()
    done = sim.done
    try:
        while not done:
            try:
                command = controller(observation)
            except Exception as exc:
                exc.add_note(
                    f"raised by the controller at t = {sim.time:g} s (control period {sim._k}); "
                    "the result so far is on .result"
                )
                with contextlib.suppress(AttributeError):  # an exception type that takes no attributes
                    exc.result = sim.result()  # type: ignore[attr-defined]
                raise
            observation, done = sim.step(command)
    except KeyboardInterrupt:
        raise SimulationInterrupted(sim.time, sim.result()) from None
    result = sim.result()
    if result.status == "diverged":
        raise SimulationDiverged(result.t_end, result.q_end, result.v_end, result)
    return result


def simulate(
    scenario: Any, label: str = "nftsmc+do", *, controller: Any | None = None, **keywords: Any
) -> Any:
    """``uvms.simulate``: :func:`uvms.simulation.closed_loop.simulate`, or with ``controller`` a Python one.

    ``controller`` (an object with ``reset(simulator)``, called with each period's observation and
    returning its command) replaces the label's law; the label gives the rest (its observer, the
    boundary layer Φ of its reaching time, its settings), and the result is the same kind a
    compiled run gives (:func:`run_controller`). ``keywords``: ``seed``, ``gains`` and the rest of
    :func:`~uvms.simulation.closed_loop.simulate`'s.
    """
    if controller is None:
        from uvms.simulation.closed_loop import simulate as compiled

        return compiled(scenario, label, **keywords)
    return run_controller(dict(scenario=scenario, label=label, **keywords), controller)
