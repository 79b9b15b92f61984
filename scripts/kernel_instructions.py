"""The one loop's machine code as a count of instructions, to compare two versions without timing.

On a shared machine a timing says little; the instructions do not depend on the load. This compiles
:func:`uvms.simulation.kernel.run` (the one loop) for the paper's ``nftsmc+do`` run (the
planar backend) of the package on ``PYTHONPATH`` and writes how often each mnemonic occurs in its
assembly to ``OUT`` (JSON); with ``--against BEFORE`` it prints the mnemonics whose counts differ.
The same arithmetic (``vmulsd``, ``vaddsd``, ``vdivsd``, ...) with fewer or as many moves means the
step is not slower.

    PYTHONPATH=/tmp/base/src python scripts/kernel_instructions.py /tmp/before.json
    PYTHONPATH=src python scripts/kernel_instructions.py /tmp/after.json --against /tmp/before.json

It compiles into a fresh, temporary ``UVMS_CACHE_DIR`` (a kernel loaded from Numba's cache has no
assembly to show), so each call takes the kernel's full compile time.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import warnings
from collections import Counter
from pathlib import Path


def instruction_counts() -> dict[str, int]:
    from uvms.scenario import planar_paper
    from uvms.simulation import kernel as kernel
    from uvms.simulation.closed_loop import simulate

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        simulate(planar_paper(duration=0.1), "nftsmc+do", seed=1)
    asm = kernel.run.inspect_asm(kernel.run.signatures[0])
    counts: Counter[str] = Counter()
    for line in asm.splitlines():
        words = line.split()
        if words and not words[0].endswith(":") and not words[0].startswith((".", "#")):
            counts[words[0]] += 1
    return dict(sorted(counts.items()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="JSON file for the counts")
    parser.add_argument("--against", type=Path, help="counts of another version to compare with")
    options = parser.parse_args()
    with tempfile.TemporaryDirectory() as cache:
        os.environ["UVMS_CACHE_DIR"] = cache  # before uvms is imported: a fresh compile
        counts = instruction_counts()
    options.out.write_text(json.dumps(counts, indent=1))
    print(f"{sum(counts.values())} instructions, {len(counts)} mnemonics")
    if options.against is not None:
        before = json.loads(options.against.read_text())
        print(f"before: {sum(before.values())} instructions")
        for name in sorted(set(before) | set(counts)):
            if before.get(name, 0) != counts.get(name, 0):
                print(f"  {name}: {before.get(name, 0)} -> {counts.get(name, 0)}")


if __name__ == "__main__":
    main()
