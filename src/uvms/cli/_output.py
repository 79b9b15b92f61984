"""Where ``simulate --out`` and ``compare --out`` write: checked before any work, never mixed.

Before computing, the folder is checked: not a file, writable (a probe file is written and
removed), and free of earlier results unless ``--force``. With ``--force``, the new results are
written into a fresh folder beside it (``.NAME.new-PID``) and put in place at the end by two
renames (the old folder aside, the new one in, then the old one removed), so that the folder
never holds a mix of two runs' files.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from uvms.cli._common import UserError

__all__ = ["RESULT_FILES", "Output"]

RESULT_FILES = (
    "run.json",
    "run.parquet",
    "table1.json",
    "fig3.png",
    "fig4.png",
    "report.html",
    "study.json",
    "tune.json",
    "benchmark.json",
)
"""Files that make a folder hold results (also in its sub-folders, one per run of a comparison)."""


def _results(folder: Path) -> list[str]:
    found = [name for name in RESULT_FILES if (folder / name).exists()]
    found += sorted(
        f"{sub.name}/run.json" for sub in folder.iterdir() if sub.is_dir() and (sub / "run.json").exists()
    )
    return found


class Output:
    """The folder a command writes into (``None``: nothing is written)."""

    def __init__(self, folder: Path | None, force: bool = False) -> None:
        self.target = folder
        self.force = force
        self.created = False
        self.folder = folder
        """Where to write now: the target itself, or with ``--force`` over old results a new folder."""

    def prepare(self) -> None:
        """Check the target and make the folder to write into; a ``UserError`` before any work."""
        target = self.target
        if target is None:
            return
        if target.exists() and not target.is_dir():
            raise UserError(f"--out {target}: exists and is not a directory")
        if target.is_dir() and (old := _results(target)):
            if not self.force:
                shown = ", ".join(old[:4]) + (", ..." if len(old) > 4 else "")
                raise UserError(
                    f"--out {target}: already holds results ({shown}); give --force to replace them, "
                    "or choose another folder"
                )
            self.folder = target.parent / f".{target.name}.new-{os.getpid()}"
            shutil.rmtree(self.folder, ignore_errors=True)
        folder = self.folder
        assert folder is not None
        self.created = not folder.exists()
        try:
            folder.mkdir(parents=True, exist_ok=True)
            probe = folder / f".probe-{os.getpid()}"
            probe.write_bytes(b"")
            probe.unlink()
        except OSError as exc:
            raise UserError(f"--out {target}: cannot write there: {exc.strerror or exc}") from None

    @contextmanager
    def abandon_empty(self) -> Iterator[None]:
        """On an error inside, remove the folder that :meth:`prepare` made if nothing was written to it."""
        try:
            yield
        except BaseException:
            folder = self.folder
            made = self.created or folder != self.target
            if folder is not None and made and folder.is_dir() and not any(folder.iterdir()):
                folder.rmdir()
            raise

    def commit(self) -> None:
        """Put a ``--force`` folder in place of the old one (nothing to do otherwise)."""
        if self.target is None or self.folder == self.target:
            return
        assert self.folder is not None
        aside = self.target.parent / f".{self.target.name}.old-{os.getpid()}"
        self.target.rename(aside)
        self.folder.rename(self.target)
        self.folder = self.target
        shutil.rmtree(aside, ignore_errors=True)
