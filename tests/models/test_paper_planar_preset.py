"""The paper-planar preset file is written from UVMSParams.default(): one description, not two."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

from tests.scripts import ROOT, load_script
from uvms.models import from_planar_params, preset
from uvms.params import UVMSParams

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "paper_planar_preset.py"


def _script() -> ModuleType:
    return load_script(str(SCRIPT.relative_to(ROOT)))


def test_the_preset_file_is_the_one_the_script_writes_from_the_defaults() -> None:
    script = _script()
    assert script.PRESET.read_text(encoding="utf-8") == script.text(), (
        "paper-planar.toml is stale: run python scripts/paper_planar_preset.py"
    )


def test_the_preset_is_the_default_planar_parameters() -> None:
    assert preset("paper-planar") == from_planar_params(UVMSParams.default())
