"""Controllers from outside the package: an entry point of ``uvms.controllers``, or ``register``.

One subprocess holds the expensive part: a small package built in a temporary folder (its module a
copy of ``csmc``'s law under the key ``mycsmc``, named by an entry point), installed as an install
leaves it (a ``*.dist-info`` folder with ``entry_points.txt`` beside the package, on
``PYTHONPATH``: ``pip install --no-build-isolation`` needs ``wheel``, which the venv does not
have offline), broken plug-ins beside it, and a script that registers another copy (``regcsmc``)
with ``uvms.controllers.register`` and then runs ``compare``, ``benchmark --quick``, ``simulate``,
``sweep`` and ``tune`` in-process. That is one fresh compile of the kernel and the batch for the
new set. The copies run the very same law as ``csmc``, so their metrics must equal ``csmc``'s bit
for bit; the shipped labels must equal a run without plug-ins.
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
from uvms import plugins
from uvms.cli import app
from uvms.controllers.generate import dispatch_source

CSMC = Path(C.csmc.__file__).read_text(encoding="utf-8")

BROKEN = {
    "nokey": "GAINS = None\n",
    "taken": CSMC,  # KEY = "csmc", already a shipped key
    "nopack": CSMC.replace('KEY = "csmc"', 'KEY = "nopack"').replace(
        "    def pack(self)", "    def packed(self)"
    ),
    "broken": "import not_installed  # noqa: F401\n",
}
"""Plug-ins that break a rule, by entry point name: each is one line and is left out."""

DRIVER = """
import json, sys
import uvms.controllers as C
import reglaw
spec = C.register(reglaw)
from typer.testing import CliRunner
from uvms.cli import app
out = {"registry": list(C.REGISTRY), "index": spec.index, "commands": {}}
for name, args in json.loads(sys.argv[1]).items():
    r = CliRunner().invoke(app, args)
    out["commands"][name] = [r.exit_code, r.stdout, r.stderr]
import lateklaw
try:
    C.register(lateklaw)
except C.PluginError as exc:
    out["late"] = str(exc)
print(json.dumps(out))
"""


def _law(key: str) -> str:
    return CSMC.replace('KEY = "csmc"', f'KEY = "{key}"')


def _site(root: Path) -> Path:
    """The folder an install of the plug-in package leaves: its modules and its dist-info."""
    site = root / "site"
    for package, modules in {"mycsmc_pkg": {"law": _law("mycsmc")}, "brokenpkg": BROKEN}.items():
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
    (info / "entry_points.txt").write_text("\n".join(points) + "\n", encoding="utf-8")
    scripts = root / "scripts"
    scripts.mkdir()
    (scripts / "reglaw.py").write_text(_law("regcsmc"), encoding="utf-8")
    (scripts / "lateklaw.py").write_text(_law("late"), encoding="utf-8")
    return site


SHIPPED_LABELS = "csmc,csmc+do,stsmc"
COMPARE = ["compare", "--duration", "1", "--json", "--labels"]
COPIES = {"mycsmc": "csmc", "mycsmc+do": "csmc+do", "regcsmc": "csmc"}
"""Each copy's label and the shipped label whose law it copies."""


@pytest.fixture(scope="module")
def outside(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    root = tmp_path_factory.mktemp("plugin")
    site = _site(root)
    commands = {
        "compare": [*COMPARE, f"{SHIPPED_LABELS},{','.join(COPIES)}"],
        "benchmark": [
            "benchmark",
            "--quick",
            "--labels",
            "csmc,mycsmc,regcsmc",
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
    return {k: v for k, v in row.items() if k not in {"label", "controller"}}


def test_the_plugins_take_the_next_kernel_indices(outside: dict[str, Any]) -> None:
    assert outside["registry"] == [*C.REGISTRY, "mycsmc", "regcsmc"]
    assert outside["index"] == len(C.SHIPPED) + 1


def test_an_outside_copy_of_csmc_compares_bit_for_bit_and_the_shipped_labels_are_unchanged(
    outside: dict[str, Any],
) -> None:
    code, out, err = outside["commands"]["compare"]
    assert code == 0, err
    rows = {r["label"]: r for r in json.loads(out)["rows"]}
    for copy, original in COPIES.items():
        mine = _numbers(rows[copy])  # the paper's Table 1 columns are only on the paper's labels
        assert len(mine) > 20
        assert mine == {k: rows[original][k] for k in mine}, copy
    alone = CliRunner().invoke(app, [*COMPARE, SHIPPED_LABELS])  # this process: no plug-ins
    assert alone.exit_code == 0, alone.output
    for row in json.loads(alone.stdout)["rows"]:
        assert rows[row["label"]] == row, row["label"]


def test_an_outside_controller_runs_in_benchmark_sweep_tune_and_simulate(outside: dict[str, Any]) -> None:
    commands = outside["commands"]
    for name in ("benchmark", "sweep", "tune", "simulate"):
        assert commands[name][0] == 0, f"{name}: {commands[name][2]}"
    bench = json.loads((outside["root"] / "bench" / "benchmark.json").read_text(encoding="utf-8"))
    rows = {(r["scenario"], r["label"]): r for r in bench["rows"]}
    scenarios = {s for s, _ in rows}
    assert len(rows) == 3 * len(scenarios)
    for scenario in scenarios:
        csmc = {k: v for k, v in rows[scenario, "csmc"].items() if k != "label"}
        for copy in ("mycsmc", "regcsmc"):
            assert {k: v for k, v in rows[scenario, copy].items() if k != "label"} == csmc, (scenario, copy)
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
    assert len(lines) == len(BROKEN)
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
    ("text", "rule"),
    [
        ("GAINS = None\n", "register(bad): it has no KEY"),
        ('KEY = "Bad+do"\n', "register(bad): its KEY 'Bad+do' is not a name of lower-case letters"),
        (CSMC, "register(bad): its KEY 'csmc' is already taken (registered: csmc, ntsmc"),
        (BROKEN["nopack"], "register(bad): its gains type CSMCGains has no pack()"),
        (
            CSMC.replace('KEY = "csmc"', 'KEY = "bad"').replace("@jit\ndef surface", "def surface"),
            "register(bad): its surface is not compiled",
        ),
    ],
)
def test_register_refuses_a_module_that_breaks_a_rule_in_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, text: str, rule: str
) -> None:
    before = dict(C.REGISTRY)
    with pytest.raises(plugins.PluginError) as refused:
        C.register(_module("bad", text, tmp_path, monkeypatch))
    assert str(refused.value).startswith(rule)
    assert "\n" not in str(refused.value)
    assert before == C.REGISTRY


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
