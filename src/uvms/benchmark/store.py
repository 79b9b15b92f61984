"""The folder of a benchmark result: ``benchmark.json`` and ``runs.parquet``, checked.

- ``benchmark.json``: the document (:mod:`uvms.benchmark.schema`), one row per label and scenario;
- ``runs.parquet``: every run's metrics;
- ``benchmark.json.sha256`` and ``runs.parquet.sha256``: their checksum records
  (:func:`uvms.atomic.write_checked`), both naming the SHA-256 of ``benchmark.json``'s text, so
  that a table copied from another result is refused (the table is written first, the document
  that completes the result last).

The leaderboard page (``index.html``) is :mod:`uvms.report.leaderboard`'s and is not read again.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import pandas as pd

from uvms.atomic import verify, write_checked

__all__ = ["BENCHMARK_FILE", "RUNS_FILE", "read_runs", "save_benchmark"]

BENCHMARK_FILE = "benchmark.json"
RUNS_FILE = "runs.parquet"


def save_benchmark(document: dict[str, Any], table: pd.DataFrame, folder: Path) -> None:
    """Write ``runs.parquet`` then ``benchmark.json`` into ``folder``, each atomically with its record."""
    text = json.dumps(document, indent=1, allow_nan=False) + "\n"
    group = hashlib.sha256(text.encode("utf-8")).hexdigest()
    write_checked(folder / RUNS_FILE, lambda tmp: table.to_parquet(tmp, index=False), group)
    write_checked(folder / BENCHMARK_FILE, lambda tmp: tmp.write_text(text, encoding="utf-8"), group)


def read_runs(folder: Path) -> pd.DataFrame:
    """A benchmark folder's ``runs.parquet``, verified against its record and its ``benchmark.json``.

    Raises
    ------
    uvms.atomic.StoredFileError
        (a ``ValueError``) One line naming the file that is missing, damaged, unrecorded, or of
        another result.
    """
    again = f"run `uvms benchmark --out {folder} --force` again"
    record = verify(folder / BENCHMARK_FILE, None, again)
    verify(folder / RUNS_FILE, str(record["group"]), again)
    return pd.read_parquet(folder / RUNS_FILE)
