"""Whether a change keeps the planar paper comparison (Table 1) bit for bit.

Runs ``uvms compare --json --seed S --noise N -q`` for seeds 0-4 and noise ``zero-mean`` and ``off``
with the package found at ``--src`` (a ``src`` folder; by default the installed one) and writes
the ten outputs to ``OUT``; with ``--against BEFORE`` it then compares every number of every row
with the same run in ``BEFORE`` and prints the worst relative difference (0.0 means bit for bit),
and the worst against the reference table (``/work/shared/reference/paper-table1.json`` or
``--reference``). Exits with 1 if any number differs from ``BEFORE``.

    python scripts/table1_identity.py /tmp/before --src /tmp/base/src
    python scripts/table1_identity.py /tmp/after --against /tmp/before
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

SEEDS = range(5)
NOISE = ("zero-mean", "off")
REFERENCE = Path("/work/shared/reference/paper-table1.json")


def run_all(out: Path, src: str | None) -> None:
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, PYTHONPATH=src) if src else dict(os.environ)
    for seed in SEEDS:
        for noise in NOISE:
            args = ["compare", "--json", "--seed", str(seed), "--noise", noise, "-q"]
            done = subprocess.run(
                [sys.executable, "-c", "from uvms.cli import app; app()", *args],
                capture_output=True,
                text=True,
                env=env,
                check=True,
            )
            (out / f"{seed}-{noise}.json").write_text(done.stdout)
            print(f"seed {seed}, noise {noise}: done", file=sys.stderr)


def rows(path: Path) -> dict[str, dict[str, object]]:
    return {r["label"]: r for r in json.loads(path.read_text())["rows"]}


def worst_difference(after: Path, before: Path) -> tuple[float, int]:
    """The worst relative difference of any float in any row, and how many floats were compared."""
    worst, count = 0.0, 0
    for path in sorted(before.glob("*.json")):
        a, b = rows(path), rows(after / path.name)
        if a.keys() != b.keys():
            raise SystemExit(f"{path.name}: labels {list(a)} before, {list(b)} after")
        for label, row in a.items():
            for key, value in row.items():
                if isinstance(value, float):
                    new = b[label][key]
                    assert isinstance(new, float), (path.name, label, key)
                    if new != value:
                        worst = max(worst, abs(new - value) / max(abs(value), 1e-300))
                    count += 1
    return worst, count


def worst_against_reference(out: Path, reference: Path) -> float:
    table = json.loads(reference.read_text())["table1"]
    worst = 0.0
    for path in sorted(out.glob("*.json")):
        got = rows(path)
        for label, ref in table[path.stem.replace("-", "/", 1)].items():
            for key, value in ref.items():
                new = got[label][key]
                assert isinstance(new, float)
                worst = max(worst, abs(new - value) / abs(value))
    return worst


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="folder for the ten JSON outputs")
    parser.add_argument("--src", help="the src folder of the package to run (PYTHONPATH)")
    parser.add_argument("--against", type=Path, help="a folder of the same outputs to compare with")
    parser.add_argument("--reference", type=Path, default=REFERENCE)
    parser.add_argument("--no-run", action="store_true", help="only compare the outputs in OUT")
    options = parser.parse_args()
    if not options.no_run:
        run_all(options.out, options.src)
    if options.reference.exists():
        worst_ref = worst_against_reference(options.out, options.reference)
        print(f"worst relative difference against {options.reference}: {worst_ref!r}")
    if options.against is not None:
        worst, count = worst_difference(options.out, options.against)
        print(f"{count} numbers compared; worst relative difference against {options.against}: {worst!r}")
        if worst != 0.0:
            raise SystemExit(1)


if __name__ == "__main__":
    main()
