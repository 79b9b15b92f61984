"""Controllers and observers from outside the package: entry points, or ``register``.

The groups are ``uvms.controllers`` and ``uvms.observers``.
One subprocess holds the expensive part: a small package built in a temporary folder (its modules a
copy of ``csmc``'s law under the key ``mycsmc`` and a copy of the disturbance observer ``do`` under
the key ``mydo``, named by entry points of the two groups), installed as an install
leaves it (a ``*.dist-info`` folder with ``entry_points.txt`` beside the package, on
``PYTHONPATH``: ``pip install --no-build-isolation`` needs ``wheel``, which the venv does not
have offline), broken plug-ins beside it, and a script that registers another copy (``regcsmc``)
with ``uvms.controllers.register`` and a new observer, ``const`` (:data:`CONST`: one module, its
gains set by name), with ``uvms.observers.register``, and then runs ``compare`` (the paper's and the
spatial scenario), ``benchmark --quick``, ``simulate``, ``sweep`` and ``tune`` in-process. That is
one fresh compile of the kernel and the batch for the new set of both registries. The copies run
the very same laws as ``csmc`` and ``do``, so their metrics must equal those bit for bit, and
``const`` at 0 must equal ``none``; the shipped labels must equal a run without plug-ins.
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
import json, sys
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
    mine = {"law": _law("mycsmc"), "mydo": DO}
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
    points += [f"{name} = brokenpkg.{name}" for name in BROKEN]
    points += ["[uvms.observers]", "mydo = mycsmc_pkg.mydo"]
    points += [f"{name} = brokenpkg.{name}" for name in BROKEN_OBSERVERS]
    (info / "entry_points.txt").write_text("\n".join(points) + "\n", encoding="utf-8")
    scripts = root / "scripts"
    scripts.mkdir()
    (scripts / "reglaw.py").write_text(_law("regcsmc"), encoding="utf-8")
    (scripts / "lateklaw.py").write_text(_law("late"), encoding="utf-8")
    (scripts / "regobs.py").write_text(CONST, encoding="utf-8")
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
            "csmc,mycsmc,regcsmc,csmc+do,csmc+mydo",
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
            "csmc,mycsmc",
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
    assert outside["registry"] == [*C.REGISTRY, "mycsmc", "regcsmc"]
    assert outside["index"] == len(C.SHIPPED) + 1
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


def test_an_outside_controller_runs_in_benchmark_sweep_tune_and_simulate(outside: dict[str, Any]) -> None:
    commands = outside["commands"]
    for name in ("benchmark", "sweep", "tune", "simulate"):
        assert commands[name][0] == 0, f"{name}: {commands[name][2]}"
    bench = json.loads((outside["root"] / "bench" / "benchmark.json").read_text(encoding="utf-8"))
    rows = {(r["scenario"], r["label"]): r for r in bench["rows"]}
    scenarios = {s for s, _ in rows}
    assert len(rows) == 5 * len(scenarios)
    for scenario in scenarios:
        for copy, original in (("mycsmc", "csmc"), ("regcsmc", "csmc"), ("csmc+mydo", "csmc+do")):
            # A row describes do's Γ in its gains, not another observer's settings: the metrics alike.
            mine = {k: v for k, v in rows[scenario, copy].items() if k not in {"label", "gains"}}
            assert mine == {k: rows[scenario, original][k] for k in mine}, (scenario, copy)
    import pandas as pd

    runs = pd.read_parquet(outside["root"] / "sweep" / "runs.parquet").set_index("label")
    numeric = runs.select_dtypes("number").drop(columns=["run"])
    assert numeric.loc["mycsmc"].equals(numeric.loc["csmc"])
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
    assert late.startswith("register(lateklaw): the kernel is already compiled in this process (run")
    assert "register before the first run, or install it with an entry point of uvms.controllers" in late
    late = outside["late_observer"]
    assert "\n" not in late
    assert late.startswith("register(lateobs): the kernel is already compiled in this process (run")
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
