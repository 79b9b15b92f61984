"""The fault suite's table from its record: faults tried per command and machine, and what came of them.

``make faults`` runs the suite with ``UVMS_FAULTS_RECORD=faults.jsonl`` (each fault tried, one JSON
line, written as it is tried) and then this script, which prints the table
(:func:`tests.faults.framework.table`: recovered identical, recovered, refused in one line; lost
data, tracebacks, hangs) and the faults whose outcome is bad, one line each:

    python scripts/faults_table.py faults.jsonl

Exits 1 if any fault lost data, ended in a traceback or hung.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.faults.framework import GOOD, Outcome, table


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("record", type=Path, help="the JSON lines the suite wrote (UVMS_FAULTS_RECORD)")
    ns = p.parse_args(argv)
    if not ns.record.is_file():
        print(f"error: {ns.record}: no such file (run `make faults` first)", file=sys.stderr)
        return 1
    results = [Outcome(**json.loads(line)) for line in ns.record.read_text().splitlines() if line.strip()]
    for line in table(results):
        print(line)
    bad = [r for r in results if r.outcome not in GOOD]
    for r in bad:
        print(f"{r.outcome}: {r.command} ({r.machine}), {r.fault}: {' '.join(r.detail.split())[:300]}")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
