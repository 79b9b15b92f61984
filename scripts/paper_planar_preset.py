"""Write ``src/uvms/models/presets/paper-planar.toml`` from ``uvms.UVMSParams.default()``.

The preset file is not a second description of the paper's system: it is
:func:`uvms.models.from_planar_params` of the default planar parameters, written by
:func:`uvms.models.files.to_toml`. ``tests/models/test_paper_planar_preset.py`` fails when the file
is stale; run this script after changing the defaults or the conversion.

    python scripts/paper_planar_preset.py          # rewrite the file
    python scripts/paper_planar_preset.py --check  # exit 1 if it is stale
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

PRESET = Path(__file__).resolve().parents[1] / "src" / "uvms" / "models" / "presets" / "paper-planar.toml"


def text() -> str:
    """The preset file's text, from the default planar parameters."""
    from uvms.models import from_planar_params
    from uvms.models.files import to_toml
    from uvms.params import UVMSParams

    return to_toml(from_planar_params(UVMSParams.default()))


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--check", action="store_true", help="only say whether the file is stale")
    args = parser.parse_args()
    wanted = text()
    if args.check:
        stale = PRESET.read_text(encoding="utf-8") != wanted
        print(f"{PRESET}: {'stale' if stale else 'up to date'}")
        sys.exit(1 if stale else 0)
    PRESET.write_text(wanted, encoding="utf-8")
    print(f"wrote {PRESET}")


if __name__ == "__main__":
    main()
