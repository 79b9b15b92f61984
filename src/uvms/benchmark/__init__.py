"""The UVMS control benchmark: every label on a fixed, versioned suite, on the same terms.

    import uvms.benchmark as bench
    result = bench.run_benchmark(bench.BenchmarkSpec(labels=("csmc", "nftsmc+do"), seeds=3))
    result.document["rows"][0]["rms"], result.document["rows"][0]["rms_band"]

:mod:`uvms.benchmark.suite` holds the suites (the paper's planar one, and general ones of any
machine: ``BenchmarkSpec(suite_version="spatial-1")``) and the protocol, :mod:`uvms.benchmark.run`
runs them through the sweeps, :mod:`uvms.benchmark.tuned` reads tuned gains from ``uvms tune``,
:mod:`uvms.benchmark.schema` checks and compares ``benchmark.json`` (docs/benchmark.md); the
leaderboard page is :mod:`uvms.report.leaderboard`'s.
"""

from __future__ import annotations

from uvms.benchmark.run import (
    GENERAL_ROW_METRICS,
    ROW_METRICS,
    SCHEMA,
    Benchmark,
    BenchmarkSpec,
    default_labels,
    quick_labels,
    registered_labels,
    run_benchmark,
)
from uvms.benchmark.schema import Change, changes, load, problems
from uvms.benchmark.suite import (
    BASE_SEED,
    FULL,
    GENERAL_VERSION,
    QUICK,
    SUITES,
    VERSION,
    Protocol,
    SuiteScenario,
)
from uvms.benchmark.tuned import Tuned, read_tuned

GeneralScenario = SuiteScenario
"""A suite scenario under the name a general suite's entries had (one type now)."""

__all__ = [
    "BASE_SEED",
    "FULL",
    "GENERAL_ROW_METRICS",
    "GENERAL_VERSION",
    "QUICK",
    "ROW_METRICS",
    "SCHEMA",
    "SUITES",
    "VERSION",
    "Benchmark",
    "BenchmarkSpec",
    "Change",
    "GeneralScenario",
    "Protocol",
    "SuiteScenario",
    "Tuned",
    "changes",
    "default_labels",
    "load",
    "problems",
    "quick_labels",
    "read_tuned",
    "registered_labels",
    "run_benchmark",
]
