"""The paper's comparison from Python: three controllers, one seed, Table 1's RMS.

python examples/paper_comparison.py            # 200 s, as in the paper
UVMS_EXAMPLE_DURATION=5 python examples/paper_comparison.py
"""

from __future__ import annotations

import os
import warnings

from uvms.comparison import compare
from uvms.controllers import GainWarning
from uvms.scenario import paper


def main() -> None:
    duration = float(os.environ.get("UVMS_EXAMPLE_DURATION", "200"))
    scenario = paper(noise="zero-mean", uncertainty=0.2, duration=duration)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)  # the paper's γ = 1.4 <= p/q, on purpose
        comparison = compare(scenario, seed=0)
    for row in comparison.rows():
        print(f"{row['label']:10s} RMS x {row['rms_x']:.3e} m   y {row['rms_y']:.3e} m")


if __name__ == "__main__":
    main()
