"""``benchmarks/kernel_ab.py``: the versions it times, and its bit-for-bit check of their runs."""

from __future__ import annotations

import numpy as np
import pytest
from benchmarks.backend import paper_planar_loop

from tests.scripts import ROOT, load_script

AB = load_script("benchmarks/kernel_ab.py")


def test_version_b_is_the_working_tree_or_a_file() -> None:
    kernel = (ROOT / AB.KERNEL).read_text(encoding="utf-8")
    assert AB.source_of(None) == kernel
    assert AB.source_of(str(ROOT / AB.KERNEL)) == kernel


def test_a_revision_without_the_kernel_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        AB.source_of("no-such-revision-anywhere")
    assert stop.value.code == 1
    err = capsys.readouterr().err
    assert ": error: --against no-such-revision-anywhere: neither a file nor a git revision" in err
    assert err.count("\n") == 1


def test_the_check_tells_a_changed_run_from_the_same_run() -> None:
    once, _ = paper_planar_loop(duration=1.0)
    first, again = once(), once()
    assert AB.same_run(first, again)  # the kernel repeats itself, bit for bit
    status, out, log = again
    nudged = out.copy()
    nudged["t_end"] = np.nextafter(nudged["t_end"], 2.0)  # off in its last bit
    assert not AB.same_run(first, (status, nudged, log))
    assert not AB.same_run(first, (status, out, log[:-1]))
    assert not AB.same_run(first, (1, out, log))
