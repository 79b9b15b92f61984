"""A small Monte Carlo sweep over the parameter uncertainty, and its medians.

python examples/uncertainty_sweep.py
UVMS_EXAMPLE_DURATION=5 python examples/uncertainty_sweep.py
"""

from __future__ import annotations

import os
import warnings

import uvms
from uvms.controllers import GainWarning


def main() -> None:
    duration = float(os.environ.get("UVMS_EXAMPLE_DURATION", "200"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        result = uvms.sweep({"uncertainty": "0.2:0.8:3"}, seeds=3, duration=duration)
    medians = result.table.groupby(["label", "uncertainty"])["rms_x"].median().unstack(0)
    print(medians.to_string(float_format=lambda v: f"{v:.3e}"))


if __name__ == "__main__":
    main()
