"""Controllers and observers from outside the package: entry points, or ``register``.

The groups are ``uvms.controllers`` and ``uvms.observers``.
One subprocess holds the expensive part: a small package built in a temporary folder (its modules a
copy of ``csmc``'s law under the key ``mycsmc``, a copy of the disturbance observer ``do`` under
the key ``mydo``, and two laws that see the whole task (``VIEW = "task"``): ``taskcsmc``, csmc's
law written over the task, and ``taskpd`` (:data:`TASKPD`), which gives generalized forces from
every field of its view; all named by entry points of the two groups), installed as an install
leaves it (a ``*.dist-info`` folder with ``entry_points.txt`` beside the package, on
``PYTHONPATH``: ``pip install --no-build-isolation`` needs ``wheel``, which the venv does not
have offline), broken plug-ins beside it, and a script that registers another copy (``regcsmc``)
with ``uvms.controllers.register`` and a new observer, ``const`` (:data:`CONST`: one module, its
gains set by name), with ``uvms.observers.register``, and then runs ``compare`` (the paper's and the
spatial scenario), ``benchmark --quick``, ``simulate``, ``sweep`` and ``tune`` in-process. That is
one fresh compile of the kernel and the batch for the new set of both registries. The copies run
the very same laws as ``csmc`` and ``do``, so their metrics must equal those bit for bit, and
``const`` at 0 must equal ``none``; the shipped labels must equal a run without plug-ins;
``taskcsmc`` must equal ``csmc``, and ``taskpd`` its Python twin on :class:`uvms.Simulator`
(:data:`TWIN`), bit for bit, on either scenario.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
from typer.testing import CliRunner

import uvms.controllers as C
import uvms.observers as O
from uvms import plugins
from uvms.cli import app
from uvms.controllers.generate import dispatch_source

CSMC = Path(C.csmc.__file__).read_text(encoding="utf-8")
DO = (
    Path(O.do.__file__)
    .read_text(encoding="utf-8")
    .replace('KEY = "do"', 'KEY = "mydo"')
    .replace(
        "GAINS = DOGains\n",
        'class MyDOGains(DOGains):\n    """do\'s gains, its own type."""\n\n\nGAINS = MyDOGains\n',
    )
)
"""A copy of the disturbance observer under the key ``mydo``, its gains type its own (a subclass)."""

CONST = '''"""``const``: the estimate ``τ̂_dis = c_a`` [N; N m] on each task axis, held (from outside).

The smallest observer in the module form of :mod:`uvms.observers`: its gains by name (``value``, one
number or one per task axis), its state (the periods it has seen, in slot 0 of axis 0) and its three
compiled functions. With ``value = 0`` its runs are ``none``'s bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_borrowed
from uvms.fields import FINITE, Doc, PerAxis, check
from uvms.observers.base import OBS_GAIN_SLOTS

KEY = "const"

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class ConstGains:
    """The constant estimate per task axis."""

    value: Annotated[tuple[float, float], PerAxis(FINITE), Doc("The estimate τ̂_dis", "N")] = (0.0, 0.0)

    def __post_init__(self) -> None:
        check(self)

    def pack(self) -> Array:
        out = np.zeros((2, OBS_GAIN_SLOTS))
        out[:, 0] = self.value
        return out


GAINS = ConstGains


@jit_borrowed
def init(
    p: Array, x: Array, Tc: float, mu: Array, mu_dot: Array, m: int, Lam: Array, J: Array, Y: Array, nv: int
) -> None:
    x[0, 0] = 0.0


@jit_borrowed
def estimate(p: Array, x: Array, mu: Array, mu_dot: Array, m: int, Lam: Array, tau_hat: Array) -> None:
    for a in range(m):
        tau_hat[a] = p[a, 0]


@jit_borrowed
def step(
    p: Array, x: Array, Tc: float, F: Array, tau_hat: Array, N_mu: Array, Lam: Array, J: Array, Y: Array,
    mu: Array, mu_dot: Array, s: Array, ds: Array, m: int, nv: int, w: Array, y: Array,
) -> None:  # fmt: skip
    x[0, 0] += 1.0
'''
"""A new observer in one module: ``τ̂_dis = c_a`` held on each axis, its ``value`` set by name."""

TASKCSMC = '''"""``taskcsmc``: csmc's law over the whole task, once a period (a task-view law giving F_μ).

    s = ė + λ e,     F_μ = Λ̂ [ μ̈_d + λ ė + K sat(s, Φ) ] + N̂_μ − τ̂_dis

summed in the order of the kernel's axis path, so that its runs are ``csmc``'s bit for bit. Its
state's slot 0 holds each axis' acceleration of the period (scratch).
"""

from __future__ import annotations

from uvms._jit import jit
from uvms.controllers.base import Array, TaskView, sat
from uvms.controllers.csmc import CSMCGains

KEY = "taskcsmc"
VIEW = "task"
OUTPUT = "force"
GAINS = CSMCGains


@jit
def step(G: Array, X: Array, o: TaskView, u: Array, s: Array, ds: Array) -> None:
    m = o.e.shape[0]
    for a in range(m):
        K, Phi, lam = G[a, 0], G[a, 1], G[a, 2]
        s[a] = o.e_dot[a] + lam * o.e[a]
        ds[a] = 1.0
        X[a, 0] = o.mu_d_ddot[a] + lam * o.e_dot[a] + K * sat(s[a], Phi)
    for a in range(m):
        sm = 0.0
        for b in range(m):
            sm += o.Lam[a, b] * X[b, 0]
        u[a] = sm + o.N_mu[a] - o.tau_hat[a]
'''
"""csmc's law in a task-view module (``VIEW = "task"``, ``OUTPUT = "force"``): csmc's runs bit for bit."""

TASKPD = '''"""``taskpd``: a task-space PID in generalized forces, reading every field of the task view.

    w_a = k_p (μ_d − μ) + k_d (μ̇_d − μ̇) + k_i I,     r(t) = min(1, t / 0.05 + 0.5)
    F = Λ̂ (μ̈_d + r w) + N̂_μ − τ̂ − c J̄ᵀ v,     τ = Jᵀ F + P_N (ĝ − k_v v),     τ_last −= k_q q_last

with I the integral of μ_d − μ, seeded by ``init`` with the first sample (``T_c`` times its
error), and s = ė + e. A law for a test: its Python twin computes the same from the
observation, so the two runs agree bit for bit only if each field of the view is the
observation's. State: slot 0 the integral, slots 1 and 2 the period's w_a and F_a (scratch).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

import numpy as np

from uvms._jit import jit
from uvms.controllers.base import GAIN_SLOTS, Array, PerAxisGain, TaskView, check_gains
from uvms.fields import Doc, Number

KEY = "taskpd"
VIEW = "task"
OUTPUT = "generalized"


@dataclass(frozen=True)
class TaskPDGains:
    """Gains of ``taskpd``, per task axis; ``kv``, ``kq`` and ``c`` for the whole machine."""

    kp: Annotated[PerAxisGain, Doc("Proportional gain", "1/s²")] = (4.0, 4.0)
    kd: Annotated[PerAxisGain, Doc("Derivative gain", "1/s")] = (4.0, 4.0)
    ki: Annotated[PerAxisGain, Doc("Integral gain", "1/s³")] = (0.5, 0.5)
    Phi: Annotated[PerAxisGain, Doc("Band Φ on s that counts as reached", "m/s")] = (0.05, 0.05)
    kv: Annotated[float, Number(gt=0), Doc("Null-space damping", "N s/m")] = 0.001
    kq: Annotated[float, Number(ge=0), Doc("Stiffness on the last coordinate", "N m/rad")] = 0.0001
    c: Annotated[float, Number(ge=0), Doc("Factor of J̄ᵀ v", "-")] = 0.001

    def __post_init__(self) -> None:
        check_gains(self)

    def pack(self) -> Array:
        out = np.zeros((2, GAIN_SLOTS))
        for a in range(2):
            out[a, :7] = (0.0, self.Phi[a], self.kp[a], self.kd[a], self.ki[a], self.kv, self.kq)
            out[a, 7] = self.c
        return out


GAINS = TaskPDGains


@jit
def init(G: Array, X: Array, o: TaskView) -> None:
    for a in range(o.e.shape[0]):
        X[a, 0] = o.Tc * (o.mu_d[a] - o.mu[a])


@jit
def step(G: Array, X: Array, o: TaskView, u: Array, s: Array, ds: Array) -> None:
    m = o.e.shape[0]
    nv = o.v.shape[0]
    nq = o.q.shape[0]
    r = min(1.0, o.t / 0.05 + 0.5)
    for a in range(m):
        ep = o.mu_d[a] - o.mu[a]
        ev = o.mu_d_dot[a] - o.mu_dot[a]
        X[a, 1] = o.mu_d_ddot[a] + r * (G[a, 2] * ep + G[a, 3] * ev + G[a, 4] * X[a, 0])
        s[a] = o.e_dot[a] + o.e[a]
        ds[a] = 1.0
        X[a, 0] += o.Tc * ep
    for a in range(m):
        jv = 0.0
        for i in range(nv):
            jv += o.Jbar[i, a] * o.v[i]
        sm = 0.0
        for b in range(m):
            sm += o.Lam[a, b] * X[b, 1]
        X[a, 2] = sm + o.N_mu[a] - o.tau_hat[a] - G[a, 7] * jv
    for i in range(nv):
        sm = 0.0
        for a in range(m):
            sm += o.J[a, i] * X[a, 2]
        for j in range(nv):
            sm += o.P_N[i, j] * (o.g[j] - G[0, 5] * o.v[j])
        u[i] = sm
    u[nv - 1] -= G[0, 6] * o.q[nq - 1]
'''
"""A task-view law in generalized forces with an ``init``, reading every field of its view."""

TWIN = '''"""taskpd's Python twin, on uvms.Simulator's observation (the same sums in the same order)."""
import numpy as np


class PyTaskPD:
    def reset(self, sim):
        self.G = sim.run.gains.tolist()
        self.Tc = sim.control_period
        self.first = True

    def __call__(self, ob):
        G, Tc = self.G, self.Tc
        e, ed = ob["e"].tolist(), ob["e_dot"].tolist()
        mu_d, mu, mdd, md, mdot = (ob[k].tolist() for k in ("mu_d", "mu", "mu_d_ddot", "mu_d_dot", "mu_dot"))
        Lam, N, th, J, Jb, PN = (ob[k].tolist() for k in ("Lam", "N_mu", "tau_hat", "J", "Jbar", "P_N"))
        v, q, g = ob["v"].tolist(), ob["q"].tolist(), ob["g"].tolist()
        m, nv = len(e), len(v)
        if self.first:
            self.I = [Tc * (mu_d[a] - mu[a]) for a in range(m)]
            self.first = False
        r = min(1.0, float(ob["t"]) / 0.05 + 0.5)
        w, F, s = [0.0] * m, [0.0] * m, [0.0] * m
        for a in range(m):
            ep = mu_d[a] - mu[a]
            ev = md[a] - mdot[a]
            w[a] = mdd[a] + r * (G[a][2] * ep + G[a][3] * ev + G[a][4] * self.I[a])
            s[a] = ed[a] + e[a]
            self.I[a] += Tc * ep
        for a in range(m):
            jv = 0.0
            for i in range(nv):
                jv += Jb[i][a] * v[i]
            sm = 0.0
            for b in range(m):
                sm += Lam[a][b] * w[b]
            F[a] = sm + N[a] - th[a] - G[a][7] * jv
        u = [0.0] * nv
        for i in range(nv):
            sm = 0.0
            for a in range(m):
                sm += J[a][i] * F[a]
            for j in range(nv):
                sm += PN[i][j] * (g[j] - G[0][5] * v[j])
            u[i] = sm
        u[nv - 1] -= G[0][6] * q[len(q) - 1]
        return {"tau": np.array(u), "s": np.array(s), "ds": np.ones(m)}
'''
"""``taskpd`` in Python, on the Simulator's observation: the compiled view must be that observation."""

BROKEN = {
    "nokey": "GAINS = None\n",
    "taken": CSMC,  # KEY = "csmc", already a shipped key
    "nopack": CSMC.replace('KEY = "csmc"', 'KEY = "nopack"').replace(
        "    def pack(self)", "    def packed(self)"
    ),
    "broken": "import not_installed  # noqa: F401\n",
}
"""Plug-ins that break a rule, by entry point name: each is one line and is left out."""

BROKEN_OBSERVERS = {
    "nogains": DO.replace('KEY = "mydo"', 'KEY = "nogains"').replace("GAINS = MyDOGains\n", "")
}
"""An observer that breaks a rule (it has no GAINS), by entry point name."""

DRIVER = """
import dataclasses, json, sys
import numpy as np
import uvms.controllers as C
import uvms.observers as O
import reglaw, regobs
spec = C.register(reglaw)
ospec = O.register(regobs)
from typer.testing import CliRunner
from uvms.cli import app
out = {"registry": list(C.REGISTRY), "index": spec.index, "commands": {}}
out["observers"], out["observer_index"] = list(O.REGISTRY), ospec.index
for name, args in json.loads(sys.argv[1]).items():
    r = CliRunner().invoke(app, args)
    out["commands"][name] = [r.exit_code, r.stdout, r.stderr]
from uvms.scenario import paper, spatial
from uvms.simulation.closed_loop import simulate
held = {
    "paper": simulate(paper(duration=0.2), "csmc+const", observer_gains=regobs.ConstGains(value=(4.0, -1.0))),
    "spatial": simulate(spatial(duration=0.2), "regcsmc+const", observer_gains={"value": [1.0, -2.0, 3.0]}),
}
out["held"] = {
    k: np.unique(r.log["tau_hat"][:, : r.run.scenario.task_dim], axis=0).tolist() for k, r in held.items()
}
import uvms, twin
def same(a, b):
    logs = [n for n in a.log.dtype.names if not np.array_equal(a.log[n], b.log[n], equal_nan=True)]
    x, y = dataclasses.asdict(a.metrics), dataclasses.asdict(b.metrics)
    return logs + [k for k in x if x[k] != y[k] and x[k] == x[k]], len(a.log), a.status
out["twin"] = {}
for name, sc in (("paper", paper(duration=0.2)), ("spatial", spatial(duration=0.2))):
    python = uvms.simulate(sc, "taskpd+do", seed=1, controller=twin.PyTaskPD(), command="tau")
    out["twin"][name] = same(simulate(sc, "taskpd+do", seed=1), python)
import lateklaw, lateobs
for name, registry, module in (("late", C, lateklaw), ("late_observer", O, lateobs)):
    try:
        registry.register(module)
    except registry.PluginError as exc:
        out[name] = str(exc)
print(json.dumps(out))
"""


def _law(key: str) -> str:
    return CSMC.replace('KEY = "csmc"', f'KEY = "{key}"')


def _site(root: Path) -> Path:
    """The folder an install of the plug-in package leaves: its modules and its dist-info."""
    site = root / "site"
    mine = {"law": _law("mycsmc"), "mydo": DO, "taskcsmc": TASKCSMC, "taskpd": TASKPD}
    for package, modules in {"mycsmc_pkg": mine, "brokenpkg": {**BROKEN, **BROKEN_OBSERVERS}}.items():
        (site / package).mkdir(parents=True)
        (site / package / "__init__.py").write_text("", encoding="utf-8")
        for name, text in modules.items():
            (site / package / f"{name}.py").write_text(text, encoding="utf-8")
    info = site / "mycsmc_pkg-0.1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: mycsmc-pkg\nVersion: 0.1.0\n", encoding="utf-8"
    )
    points = ["[uvms.controllers]", "mycsmc = mycsmc_pkg.law"]
    points += ["taskcsmc = mycsmc_pkg.taskcsmc", "taskpd = mycsmc_pkg.taskpd"]
    points += [f"{name} = brokenpkg.{name}" for name in BROKEN]
    points += ["[uvms.observers]", "mydo = mycsmc_pkg.mydo"]
    points += [f"{name} = brokenpkg.{name}" for name in BROKEN_OBSERVERS]
    (info / "entry_points.txt").write_text("\n".join(points) + "\n", encoding="utf-8")
    scripts = root / "scripts"
    scripts.mkdir()
    (scripts / "reglaw.py").write_text(_law("regcsmc"), encoding="utf-8")
    (scripts / "lateklaw.py").write_text(_law("late"), encoding="utf-8")
    (scripts / "regobs.py").write_text(CONST, encoding="utf-8")
    (scripts / "twin.py").write_text(TWIN, encoding="utf-8")
    (scripts / "lateobs.py").write_text(CONST.replace('KEY = "const"', 'KEY = "lateobs"'), encoding="utf-8")
    return site


SHIPPED_LABELS = "csmc,csmc+do,stsmc"
COMPARE = ["compare", "--duration", "1", "--json", "--labels"]
COPIES = {
    "mycsmc": "csmc",
    "mycsmc+do": "csmc+do",
    "regcsmc": "csmc",
    "csmc+mydo": "csmc+do",
    "regcsmc+mydo": "csmc+do",
    "csmc+const": "csmc",
    "taskcsmc": "csmc",
    "taskcsmc+do": "csmc+do",
}
"""Each copy's label and the shipped label whose laws it copies (``const`` at 0 is ``none``)."""
SPATIAL_COMPARE = ["compare", "--scenario", "spatial", "--duration", "0.3", "--json", "--labels"]
SPATIAL_COPIES = {copy: original for copy, original in COPIES.items() if copy.startswith("csmc+")}
"""The copies of an observer alone: on the spatial machine a shipped controller's defaults are the
machine's (``SPATIAL_GAINS``), a plug-in's its gains type's."""


@pytest.fixture(scope="module")
def outside(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    root = tmp_path_factory.mktemp("plugin")
    site = _site(root)
    commands = {
        "compare": [*COMPARE, f"{SHIPPED_LABELS},{','.join(COPIES)}"],
        "spatial": [*SPATIAL_COMPARE, f"{SHIPPED_LABELS},{','.join(SPATIAL_COPIES)}"],
        "benchmark": [
            "benchmark",
            "--quick",
            "--labels",
            "csmc,mycsmc,regcsmc,csmc+do,csmc+mydo,taskcsmc",
            "--out",
            str(root / "bench"),
        ],
        "simulate": [
            "simulate",
            "--controller",
            "regcsmc",
            "--observer",
            "none",
            "--duration",
            "0.5",
            "--json",
        ],
        "sweep": [
            "sweep",
            "--uncertainty",
            "0.5",
            "--seeds",
            "1",
            "--duration",
            "0.5",
            "--labels",
            "csmc,mycsmc,taskcsmc",
            "--out",
            str(root / "sweep"),
        ],
        "tune": [
            "tune",
            "--labels",
            "mycsmc",
            "--trials",
            "2",
            "--train-seeds",
            "1",
            "--test-seeds",
            "1",
            "--duration",
            "0.3",
            "--out",
            str(root / "tune"),
            "--json",
        ],
        "help": ["simulate", "--help"],
        "scenario": ["scenario", "new", str(root / "s.toml")],
        "file": [
            "compare",
            "--scenario",
            str(root / "s.toml"),
            "--duration",
            "1",
            "--json",
            "--labels",
            "mycsmc",
        ],
    }
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(root / "scripts")])}
    ran = subprocess.run(
        [sys.executable, "-c", DRIVER, json.dumps(commands)],
        capture_output=True,
        text=True,
        env=env,
        cwd=root,
        timeout=1800,
        check=False,
    )
    assert ran.returncode == 0, ran.stderr[-3000:]
    return {"root": root, "stderr": ran.stderr, **json.loads(ran.stdout.splitlines()[-1])}


def _numbers(row: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in row.items() if k not in {"label", "controller", "observer"}}


def test_the_plugins_take_the_next_kernel_indices(outside: dict[str, Any]) -> None:
    assert outside["registry"] == [*C.REGISTRY, "mycsmc", "taskcsmc", "taskpd", "regcsmc"]
    assert outside["index"] == len(C.SHIPPED) + 3
    assert outside["observers"] == [*O.REGISTRY, "mydo", "const"]
    assert outside["observer_index"] == len(O.SHIPPED) + 1


def test_an_outside_copy_of_csmc_compares_bit_for_bit_and_the_shipped_labels_are_unchanged(
    outside: dict[str, Any],
) -> None:
    for name, command, copies in (("compare", COMPARE, COPIES), ("spatial", SPATIAL_COMPARE, SPATIAL_COPIES)):
        code, out, err = outside["commands"][name]
        assert code == 0, err
        rows = {r["label"]: r for r in json.loads(out)["rows"]}
        for copy, original in copies.items():
            mine = _numbers(rows[copy])  # the paper's Table 1 columns are only on the paper's labels
            if copy.endswith("+const"):  # an observer, whose estimate's error none has not
                errors = [k for k in mine if k.startswith("observer_rms")]
                assert errors
                assert all(mine.pop(k) > 0.0 for k in errors)
            assert len(mine) > 20
            assert mine == {k: rows[original][k] for k in mine}, (name, copy)
        alone = CliRunner().invoke(app, [*command, SHIPPED_LABELS])  # this process: no plug-ins
        assert alone.exit_code == 0, alone.output
        for row in json.loads(alone.stdout)["rows"]:
            assert rows[row["label"]] == row, (name, row["label"])


def test_a_new_observer_holds_the_estimate_its_settings_name_on_either_scenario(
    outside: dict[str, Any],
) -> None:
    """``const``'s ``value``, set by name, is the estimate at every logged sample.

    A gains object on the paper's scenario, a mapping on the spatial one.
    """
    assert outside["held"] == {"paper": [[4.0, -1.0]], "spatial": [[1.0, -2.0, 3.0]]}


def test_a_task_view_law_sees_the_python_controllers_observation_bit_for_bit(outside: dict[str, Any]) -> None:
    """``taskpd`` compiled and its Python twin: every log column and metric alike, on either scenario.

    The twin reads the :class:`uvms.Simulator` observation, the law its :class:`TaskView`; the law
    reads every field, so a field of the view that differs from the observation's shows here (and
    ``taskcsmc`` against ``csmc`` in the comparisons: its force path is the axis laws').
    """
    for name, (differ, rows, status) in outside["twin"].items():
        assert status == "completed", name
        assert rows > 2, name  # the log's rows (every log_every periods), each column compared
        assert differ == [], name


def test_an_outside_controller_runs_in_benchmark_sweep_tune_and_simulate(outside: dict[str, Any]) -> None:
    commands = outside["commands"]
    for name in ("benchmark", "sweep", "tune", "simulate"):
        assert commands[name][0] == 0, f"{name}: {commands[name][2]}"
    bench = json.loads((outside["root"] / "bench" / "benchmark.json").read_text(encoding="utf-8"))
    rows = {(r["scenario"], r["label"]): r for r in bench["rows"]}
    scenarios = {s for s, _ in rows}
    assert len(rows) == 6 * len(scenarios)
    for scenario in scenarios:
        copies = [("mycsmc", "csmc"), ("regcsmc", "csmc"), ("csmc+mydo", "csmc+do"), ("taskcsmc", "csmc")]
        for copy, original in copies:
            # A row describes do's Γ in its gains, not another observer's settings: the metrics alike.
            mine = {k: v for k, v in rows[scenario, copy].items() if k not in {"label", "gains"}}
            assert mine == {k: rows[scenario, original][k] for k in mine}, (scenario, copy)
    import pandas as pd

    runs = pd.read_parquet(outside["root"] / "sweep" / "runs.parquet").set_index("label")
    numeric = runs.select_dtypes("number").drop(columns=["run"])
    assert numeric.loc["mycsmc"].equals(numeric.loc["csmc"])
    assert numeric.loc["taskcsmc"].equals(numeric.loc["csmc"])  # through the batch kernel
    assert list(json.loads(commands["tune"][1])["labels"]) == ["mycsmc"]
    assert json.loads(commands["simulate"][1])["label"] == "regcsmc"
    assert "mycsmc" in commands["help"][1]


def test_an_outside_controller_has_its_table_in_a_scenario_file(outside: dict[str, Any]) -> None:
    commands = outside["commands"]
    assert commands["scenario"][0] == 0, commands["scenario"][2]
    text = (outside["root"] / "s.toml").read_text(encoding="utf-8")
    assert "[gains.mycsmc]" in text
    assert "[gains.regcsmc]" in text
    code, out, err = commands["file"]
    assert code == 0, err
    (row,) = json.loads(out)["rows"]
    compared = {r["label"]: r for r in json.loads(commands["compare"][1])["rows"]}
    assert row == compared["mycsmc"]  # the file holds the defaults: the same run


def test_a_broken_plugin_is_one_line_and_the_rest_still_load(outside: dict[str, Any]) -> None:
    lines = [line for line in outside["stderr"].splitlines() if "entry point" in line]
    assert "Traceback" not in outside["stderr"]
    assert len(lines) == len(BROKEN) + len(BROKEN_OBSERVERS)
    (line,) = [x for x in lines if "entry point 'nogains' (brokenpkg.nogains)" in x]
    assert line.startswith("warning: uvms.observers ")
    assert "it has no GAINS" in line
    rule = {
        "nokey": "it has no KEY",
        "taken": "its KEY 'csmc' is already taken",
        "nopack": "has no pack()",
        "broken": "it does not import: ModuleNotFoundError: No module named 'not_installed'",
    }
    for name, text in rule.items():
        (line,) = [x for x in lines if f"entry point {name!r} (brokenpkg.{name})" in x]
        assert line.startswith("warning: uvms.controllers ")
        assert text in line


def test_register_after_the_kernel_compiled_is_refused_in_one_line(outside: dict[str, Any]) -> None:
    late = outside["late"]
    assert "\n" not in late
    assert late.startswith("register(lateklaw): the kernel is already compiled in this process (")
    assert " run, " in late
    assert "register before the first run, or install it with an entry point of uvms.controllers" in late
    late = outside["late_observer"]
    assert "\n" not in late
    assert late.startswith("register(lateobs): the kernel is already compiled in this process (")
    assert "install it with an entry point of uvms.observers" in late


def _module(name: str, text: str, where: Path, monkeypatch: pytest.MonkeyPatch) -> ModuleType:
    """A module read from a file, as an import makes it (in ``sys.modules`` for this test only)."""
    path = where / f"{name}.py"
    path.write_text(text, encoding="utf-8")
    module = ModuleType(name)
    module.__file__ = str(path)
    monkeypatch.setitem(sys.modules, name, module)
    exec(compile(text, str(path), "exec"), module.__dict__)
    return module


@pytest.mark.parametrize(
    ("registry", "text", "rule"),
    [
        (C, "GAINS = None\n", "register(bad): it has no KEY"),
        (C, 'KEY = "Bad+do"\n', "register(bad): its KEY 'Bad+do' is not a name of lower-case letters"),
        (C, CSMC, "register(bad): its KEY 'csmc' is already taken (registered: csmc, ntsmc"),
        (C, BROKEN["nopack"], "register(bad): its gains type CSMCGains has no pack()"),
        (
            C,
            CSMC.replace('KEY = "csmc"', 'KEY = "bad"').replace("@jit\ndef surface", "def surface"),
            "register(bad): its surface is not compiled",
        ),
        (
            C,
            TASKCSMC.replace('KEY = "taskcsmc"', 'KEY = "bad"').replace("@jit\ndef step", "def step"),
            "register(bad): its step is not compiled",
        ),
        (
            C,
            TASKCSMC.replace('KEY = "taskcsmc"', 'KEY = "bad"').replace("def step(", "def stepped("),
            "register(bad): its VIEW is 'task' and it has no compiled step(G, X, o, u, s, ds)",
        ),
        (
            C,
            TASKCSMC.replace('KEY = "taskcsmc"', 'KEY = "bad"').replace('"force"', '"acceleration"'),
            "register(bad): controller bad: OUTPUT = 'acceleration'; a law of VIEW = 'task' must give one "
            "of 'force', 'generalized'",
        ),
        (
            C,
            _law("bad") + 'OUTPUT = "generalized"\n',
            "register(bad): controller bad: OUTPUT = 'generalized'; a law of VIEW = 'axis' must give one "
            "of 'acceleration', 'force'",
        ),
        (
            C,
            TASKCSMC.replace('KEY = "taskcsmc"', 'KEY = "bad"').replace('"task"', '"joint"'),
            "register(bad): controller bad: VIEW = 'joint'; must be one of 'axis', 'task'",
        ),
        (
            C,
            _law("bad") + "init = surface\n",
            "register(bad): it has an init, which only a law of VIEW = 'task' has",
        ),
        (O, CONST.replace('KEY = "const"', 'KEY = "do"'), "register(bad): its KEY 'do' is already taken"),
        (O, BROKEN_OBSERVERS["nogains"], "register(bad): it has no GAINS"),
        (O, CONST.replace("@jit_borrowed\ndef step", "def step"), "register(bad): its step is not compiled"),
        (
            O,
            CONST.replace("out = np.zeros((2, OBS_GAIN_SLOTS))", "out = np.zeros((2, 9))"),
            "register(bad): its gains type's pack() gives shape (2, 9), not (2, 4)",
        ),
    ],
    ids=[
        "nokey",
        "badkey",
        "taken",
        "nopack",
        "uncompiled",
        "task-uncompiled",
        "task-nostep",
        "task-acceleration",
        "axis-generalized",
        "badview",
        "axis-init",
        "obs-taken",
        "obs-nogains",
        "obs-uncompiled",
        "obs-shape",
    ],
)
def test_register_refuses_a_module_that_breaks_a_rule_in_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, registry: Any, text: str, rule: str
) -> None:
    before = dict(registry.REGISTRY)
    with pytest.raises(plugins.PluginError) as refused:
        registry.register(_module("bad", text, tmp_path, monkeypatch))
    assert str(refused.value).startswith(rule)
    assert "\n" not in str(refused.value)
    assert before == registry.REGISTRY


def test_a_set_with_plugins_dispatches_to_them_after_the_shipped_indices(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The generated chain keeps the shipped branches and adds the plug-in's, bound by its module name."""
    module = _module("mylaw", _law("mylaw"), tmp_path, monkeypatch)
    text = dispatch_source((*C.SHIPPED, module))
    shipped = dispatch_source()
    assert plugins.import_line("_plugin0", module) in text
    n = len(C.SHIPPED)
    assert f"    if index == {n}:\n        return sliding(_plugin0.surface(g, a.e, a.ed), g, a.dd, x)" in text
    assert f"    if index == {n}:\n        return _plugin0.surface(g, e, ed)" in text
    for index in range(n):
        branch = shipped.split(f"    if index == {index}:")[1].split("\n")[1]
        assert branch in text


def test_a_task_view_plugin_is_dispatched_once_a_period_and_not_per_axis(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A task-view law has a branch in ``task_law`` (and ``task_init`` if it has an ``init``) only."""
    plain = _module("taskcsmc", TASKCSMC, tmp_path, monkeypatch)
    started = _module("taskpd", TASKPD, tmp_path, monkeypatch)
    text = dispatch_source((*C.SHIPPED, plain, started))
    n = len(C.SHIPPED)
    law, task_law = text.split("def task_law(")
    task_law, task_init = task_law.split("def task_init(")
    assert f"if index == {n}:" not in law
    assert f"if index == {n + 1}:" not in law
    assert f"    if index == {n}:\n        _plugin0.step(G, X, o, u, s, ds)\n        return" in task_law
    assert f"    if index == {n + 1}:\n        _plugin1.step(G, X, o, u, s, ds)\n        return" in task_law
    assert f"if index == {n}:" not in task_init
    assert f"    if index == {n + 1}:\n        _plugin1.init(G, X, o)\n        return" in task_init


def test_a_set_with_an_observer_plugin_dispatches_to_it_after_the_shipped_indices(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from uvms.observers.generate import dispatch_source as observer_dispatch

    module = _module("myobs", CONST, tmp_path, monkeypatch)
    text = observer_dispatch((*O.SHIPPED, module))
    assert plugins.import_line("_plugin0", module) in text
    n = len(O.SHIPPED)
    assert f"    elif index == {n}:\n        _plugin0.estimate(p, x, mu, mu_dot, m, Lam, tau_hat)" in text
    shipped = observer_dispatch()
    for fn in ("init", "estimate", "step"):
        branch = shipped.split(f"def {fn}(")[1].split("    elif index == 1:")[1].split("\n")[1]
        assert branch in text
