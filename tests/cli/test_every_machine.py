"""Every command on every machine, through the one CLI path (issue 20).

Three machines: ``paper-planar`` (a planar vehicle and arm: no roll, pitch or heave),
``bluerov2-heavy-alpha`` (a free-floating base driven by eight thrusters) and ``alpha5-fixed``
(an arm on a fixed base: no vehicle at all). Each runs through the general path, chosen by
``--model NAME`` (and once by the scenario file ``uvms scenario new --spatial --model NAME``
writes, which must be the same scenario); the paper's built-in planar scenario runs as well. Each
command's cell asserts what is particular to the machine in its output: the machine named in
``run.json``, ``tune.json``, ``benchmark.json`` and the page, the base's attitude (none off a
free base), the thrust energy (none without thrusters), the 2-D figures of the paper's loop
against the 3-D views of the general one.

The runs are short (1 s simulated; ``--quick`` benchmarks; one-trial studies); the cells that
still take seconds are marked ``slow``. Each machine's simulate and compare run once (module
fixtures) and feed report and animate.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from uvms.cli import app

runner = CliRunner()

MACHINES = {
    # machine: (task dimension, base, thrusters)
    "paper-planar": (2, "planar", False),
    "bluerov2-heavy-alpha": (3, "floating", True),
    "alpha5-fixed": (3, "fixed", False),
}
"""The three machines of the issue, with what their outputs must show of them."""

SHORT = ["--duration", "1", "-q"]
LABEL = ["--controller", "csmc", "--observer", "none"]


def invoke(*args: str) -> Any:
    """``uvms ARGS``; the result, after checking that it succeeded (its output shown if not)."""
    result = runner.invoke(app, list(args))
    assert result.exit_code == 0, result.output
    assert "Traceback" not in result.output
    return result


def refused(*args: str) -> str:
    """``uvms ARGS``, which must fail with exit code 1 and no traceback: its message on one line."""
    result = runner.invoke(app, list(args))
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    return " ".join(result.output.split())


def read_json(path: Path) -> Any:
    return json.loads(path.read_text(encoding="utf-8"))


def assert_base_metrics(row: dict[str, Any], machine: str) -> None:
    """The metrics a machine's base and actuation allow: attitude only afloat, thrust with thrusters."""
    _, base, thrusters = MACHINES[machine]
    assert row["completed"] is True
    assert row["rms"] > 0.0
    if base == "floating":
        assert row["max_roll_pitch_deg"] > 0.0  # the helix and the current tilt a free hull
    else:
        assert "max_roll_pitch_deg" not in row  # no roll or pitch off a free base
    if thrusters:
        assert row["thrust_energy"] > 0.0
    else:
        for name in ("thrust_energy", "saturation_share", "saturated"):  # no thrusters, no thrust
            assert name not in row, name


@pytest.fixture(scope="module", params=list(MACHINES))
def machine(request: pytest.FixtureRequest) -> str:
    return str(request.param)


@pytest.fixture(scope="module")
def simulated(machine: str, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """``uvms simulate --model MACHINE --out DIR --json``: the run's folder and its JSON."""
    out = tmp_path_factory.mktemp(f"sim-{machine}") / "run"
    result = invoke("simulate", "--model", machine, *LABEL, *SHORT, "--out", str(out), "--json")
    return out, json.loads(result.stdout)


@pytest.fixture(scope="module")
def compared(machine: str, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """``uvms compare --model MACHINE --labels csmc,nftsmc+do --out DIR --json``."""
    out = tmp_path_factory.mktemp(f"cmp-{machine}") / "cmp"
    result = invoke(
        "compare", "--model", machine, "--labels", "csmc,nftsmc+do", *SHORT, "--out", str(out), "--json"
    )
    return out, json.loads(result.stdout)


# --- scenario new | show | check -------------------------------------------------------------------


def test_scenario_new_show_check_name_the_machine_and_its_task(machine: str, tmp_path: Path) -> None:
    m, _base, thrusters = MACHINES[machine]
    file = tmp_path / "s.toml"
    invoke("scenario", "new", str(file), "--spatial", "--model", machine)
    text = file.read_text(encoding="utf-8")
    assert f'model = "{machine}"' in text
    assert f'actuation = "{"thrusters" if thrusters else "direct"}"' in text
    checked = invoke("scenario", "check", str(file))
    assert f"model {machine}, task_dim {m}" in checked.stdout
    shown = invoke("scenario", "show", str(file)).stdout
    assert f'model = "{machine}"' in shown
    # --model on show is the same scenario as the file new wrote
    assert invoke("scenario", "show", "--model", machine).stdout == shown


def test_model_is_the_scenario_that_scenario_new_writes(machine: str, tmp_path: Path) -> None:
    """One code path: ``--model NAME`` builds the very configuration ``--scenario FILE`` reads."""
    from uvms.cli._source import choose

    file = tmp_path / "s.toml"
    invoke("scenario", "new", str(file), "--spatial", "--model", machine)
    by_model, by_file = choose(None, machine), choose(file)
    assert by_model.general
    assert by_file.general
    assert by_model.config == by_file.config
    assert by_model.machine == machine
    # a file and --model that agree are the file; a planar machine's file is not the paper's loop
    assert choose(file, machine).config == by_file.config
    assert choose(Path("paper")).config is None
    assert choose(Path("paper"), "paper-planar").config is None


# --- simulate ---------------------------------------------------------------------------------------


@pytest.mark.slow
def test_simulate_writes_the_machines_run(machine: str, simulated: tuple[Path, dict[str, Any]]) -> None:
    out, data = simulated
    assert data["label"] == "csmc"
    assert_base_metrics(data["metrics"], machine)
    assert {"run.json", "run.parquet", "view.html"} <= {p.name for p in out.iterdir()}  # 3-D view
    assert not (out / "fig4.png").exists()  # the paper loop's 2-D figures are not drawn for it
    info = read_json(out / "run.json")
    assert info["scenario"]["model"] == machine
    assert info["scenario"]["task_dim"] == MACHINES[machine][0]


@pytest.mark.slow
def test_simulate_from_the_scenario_file_is_the_same_run(
    machine: str, simulated: tuple[Path, dict[str, Any]], tmp_path: Path
) -> None:
    file = tmp_path / "s.toml"
    invoke("scenario", "new", str(file), "--spatial", "--model", machine)
    result = invoke("simulate", "--scenario", str(file), *LABEL, *SHORT, "--json")
    assert json.loads(result.stdout)["metrics"] == simulated[1]["metrics"]


# --- compare ----------------------------------------------------------------------------------------


@pytest.mark.slow
def test_compare_writes_every_label_on_the_machine(
    machine: str, compared: tuple[Path, dict[str, Any]]
) -> None:
    out, data = compared
    rows = {row["label"]: row for row in data["rows"]}
    assert set(rows) == {"csmc", "nftsmc+do"}
    for row in rows.values():
        assert_base_metrics(row, machine)
    assert {"spatial.json", "spatial.png"} <= {p.name for p in out.iterdir()}
    for label in ("csmc", "nftsmc_do"):
        assert read_json(out / label / "run.json")["scenario"]["model"] == machine
        assert (out / label / "view.html").is_file()


def test_compares_tables_show_what_the_machine_has(machine: str) -> None:
    """The machine's table names and shows its thrust and attitude only where the machine has them."""
    text = invoke("compare", "--model", machine, "--labels", "csmc", *SHORT).stdout
    _, base, thrusters = MACHINES[machine]
    words = " ".join(text.split())  # a title wraps in a narrow table
    head = f"Comparison on {machine}: ‖e‖"
    if head not in words:  # nothing beyond the error's norm: the per-axis table shows the error
        assert not thrusters
        assert base != "floating"
        assert "rated" not in text
        return
    start = words.index(head)
    title = words[start : words.index(" RMS ‖e‖", start)]
    for name, has in (("thrust", thrusters), ("saturation", thrusters), ("attitude", base == "floating")):
        assert (name in title) == has, name
    for header, has in (("∫ΣT²", thrusters), ("roll/", base == "floating")):
        assert (header in text) == has, header
    assert ("thrust energy" in text) == thrusters  # the note under the tables


# --- report, animate --------------------------------------------------------------------------------


@pytest.mark.slow
def test_report_of_the_comparison_names_the_machine(
    machine: str, compared: tuple[Path, dict[str, Any]]
) -> None:
    out, _ = compared
    page = Path(invoke("report", str(out), "-q").stdout.strip())
    assert page == out / "report.html"
    html = page.read_text(encoding="utf-8")
    assert machine in html
    # the interactive 3-D view of each run of a free- or fixed-base machine; a planar base has none
    views = html.count('<figure class="view3d" id="view3d-')
    assert views == (0 if MACHINES[machine][1] == "planar" else 2)


@pytest.mark.slow
def test_animate_draws_the_machines_run_in_3d(machine: str, simulated: tuple[Path, dict[str, Any]]) -> None:
    out, _ = simulated
    video = out / "animation.gif"
    printed = invoke("animate", str(out), "--fps", "2", "--speed", "1", "-q").stdout.strip()
    assert Path(printed) == video
    assert video.read_bytes()[:6] in (b"GIF87a", b"GIF89a")


# --- sweep, plot ------------------------------------------------------------------------------------


@pytest.mark.slow
def test_sweep_and_plot_on_the_machine(machine: str, tmp_path: Path) -> None:
    out = tmp_path / "sw"
    args = ["--labels", "csmc", "--uncertainty", "0.1,0.3", "--seeds", "1", "--out", str(out)]
    data = json.loads(invoke("sweep", "--model", machine, *args, *SHORT, "--json").stdout)
    assert data["runs"] == 2
    assert [row["uncertainty"] for row in data["summary"]] == [0.1, 0.3]
    for row in data["summary"]:
        assert row["completed"] == 1
        if not MACHINES[machine][2]:  # no thrusters: no thrust measures
            assert "thrust_energy_median" not in row
    assert read_json(out / "sweep.json")["spec"]["config"]["scenario"]["model"] == machine
    figures = [Path(p) for p in invoke("plot", str(out)).stdout.split()]
    assert figures
    assert all(p.is_file() and p.parent == out for p in figures)
    names = {p.name for p in figures}
    if MACHINES[machine][0] == 2:  # a planar task: the paper's figures (Fig. 5, RMS per axis)
        assert {"fig5.png", "rms_uncertainty.png"} <= names
    else:  # a 3-D task: the RMS of ‖e‖ and what the machine has (thrust, tilt)
        assert {"spatial_uncertainty.png", "error_uncertainty.png"} <= names
        assert "fig5.png" not in names


# --- tune, benchmark --------------------------------------------------------------------------------


@pytest.mark.slow
def test_tune_names_the_machine_it_tuned_on(machine: str, tmp_path: Path) -> None:
    out = tmp_path / "tn"
    args = ["--labels", "csmc", "--trials", "1", "--train-seeds", "1", "--test-seeds", "1"]
    invoke("tune", "--model", machine, *args, "--budget-from", "none", *SHORT, "--out", str(out))
    data = read_json(out / "tune.json")
    assert data["plant"]["model"] == machine
    assert data["plant"]["task_dim"] == MACHINES[machine][0]
    assert (out / "pareto.png").is_file()


@pytest.mark.slow
def test_benchmark_runs_the_general_suite_on_the_machine(machine: str, tmp_path: Path) -> None:
    out = tmp_path / "bn"
    invoke("benchmark", "--model", machine, "--labels", "csmc", "--quick", "-q", "--out", str(out))
    data = read_json(out / "benchmark.json")
    assert data["plant"]["model"] == machine
    assert ("rms_z" in data["metrics"]) == (MACHINES[machine][0] == 3)  # no z on a planar task
    assert {row["label"] for row in data["rows"]} == {"csmc"}
    for row in data["rows"]:
        assert row["diverged"] == 0
        if not MACHINES[machine][2]:  # no thrusters: no thrust measures in its rows
            assert "thrust_energy" not in row
            assert "thrust_energy" not in data["metrics"]
    assert (out / "index.html").is_file()


# --- release ----------------------------------------------------------------------------------------


def test_release_runs_every_machine_with_its_own_coordinates(machine: str) -> None:
    data = json.loads(invoke("release", "--model", machine, "--duration", "0.05", "--json").stdout)
    _, base, _ = MACHINES[machine]
    configuration = {"planar": 3, "floating": 7, "fixed": 0}[base]  # x y ψ; x y z and a quaternion
    assert data["model"] == machine
    assert len(data["vehicle_start"]) == len(data["vehicle_end"]) == configuration
    assert len(data["vehicle_velocity_end"]) == configuration - (base == "floating")
    assert len(data["end_effector_end"]) == (2 if base == "planar" else 3)
    assert data["kinetic_energy_end_J"] > 0.0  # released at rest: set moving by the water and weight


# --- the paper's built-in planar scenario -----------------------------------------------------------


@pytest.mark.slow
def test_the_paper_scenario_still_runs_its_own_loop(tmp_path: Path) -> None:
    """``--scenario paper`` (or ``--model paper-planar`` with it) is the paper's loop: Table 1, Fig. 3/4."""
    out = tmp_path / "run"
    args = ["simulate", "--scenario", "paper", "--model", "paper-planar", *LABEL, "--duration", "1", "-q"]
    data = json.loads(invoke(*args, "--out", str(out), "--json").stdout)
    assert {"rms_x", "rms_y", "l2_x"} <= set(data["metrics"])  # the paper loop's per-axis metrics
    assert {"fig3.png", "fig4.png", "run.json"} <= {p.name for p in out.iterdir()}  # its 2-D figures
    assert not (out / "view.html").exists()


# --- refusals ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("command", ["simulate", "compare", "sweep", "tune", "benchmark"])
def test_an_unknown_model_is_refused_with_the_presets(command: str, tmp_path: Path) -> None:
    message = refused(command, "--model", "bluerov3", "--out", str(tmp_path / "o"))
    assert "--model bluerov3: neither a preset (" in message
    assert "alpha5-fixed" in message
    assert "nor a model file" in message
    assert not (tmp_path / "o").exists()


def test_model_with_a_scenario_of_another_machine_is_refused(tmp_path: Path) -> None:
    from uvms.cli._source import choose

    planar = tmp_path / "planar.toml"
    invoke("scenario", "new", str(planar), "--planar")
    kept = choose(planar, "paper-planar")  # its own machine: the planar file, on the paper's loop
    assert kept.config is None
    assert kept.planar_file == planar
    assert kept.built_in is None
    message = refused("simulate", "--scenario", str(planar), "--model", "alpha5-fixed")
    assert f"--model alpha5-fixed: --scenario {planar} is the planar scenario file" in message
    assert "whose machine is paper-planar" in message
    general = tmp_path / "general.toml"
    invoke("scenario", "new", str(general), "--spatial", "--model", "alpha5-fixed")
    message = refused("compare", "--scenario", str(general), "--model", "bluerov2-heavy-alpha")
    assert (
        f"--model bluerov2-heavy-alpha: the scenario file {general} names model = 'alpha5-fixed'" in message
    )
    message = refused("sweep", "--scenario", "paper", "--model", "bluerov2-heavy-alpha")
    assert "--scenario paper is the paper's scenario, whose machine is paper-planar" in message
