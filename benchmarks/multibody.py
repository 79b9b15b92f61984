"""Alias of :mod:`benchmarks.model`, which prints the general multibody core beside Pinocchio.

Kept so that ``python benchmarks/multibody.py [--quick] [--json] [--sweep]`` still works; the
figures, options and JSON are those of ``benchmarks/model.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository: benchmarks/

from benchmarks.model import main

if __name__ == "__main__":
    main()
