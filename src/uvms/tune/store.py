"""The folder of a tuning study: locked, checked, and what it holds.

- ``study.json``: the study's identity (:meth:`~uvms.tune.spec.TuneSpec.identity`: everything but
  the number of trials) and the versions it started under; written before the first trial;
- ``study.journal``: the Optuna study of every label (``JournalStorage`` with a file backend), one
  line per event, so that an interrupted study loses nothing it finished;
- ``tune.json``: the outcome (:mod:`uvms.tune.result`), written at the end;
- ``pareto.png`` and ``pareto.svg``: RMS against control energy of every trial, one panel per
  label (``uvms tune`` draws them: :func:`uvms.plots.pareto.write_pareto`);
- ``.uvms.lock`` while a study works there (:mod:`uvms.lock`).

A folder that already holds a study is only written with ``resume``, and only by the same study
under the same versions of uvms, numba and numpy (any number of trials: more go on, fewer read the
first ones).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from uvms.atomic import TEMPORARY, write_json
from uvms.lock import LOCK, Lock, LockError, acquire
from uvms.tune.spec import TuneSpec
from uvms.versions import versions

__all__ = ["FILES", "IDENTITY", "JOURNAL", "PARETO_FILE", "STUDY_FILE", "TUNE_FILE", "TuneError", "TuneStore"]

STUDY_FILE = "study.json"
JOURNAL = "study.journal"
TUNE_FILE = "tune.json"
PARETO_FILE = "pareto.png"
FILES = (STUDY_FILE, JOURNAL, TUNE_FILE, PARETO_FILE, "pareto.svg")
"""The files a study writes."""

IDENTITY = ("uvms", "numba", "numpy")
"""The versions a resumed study must run under: those that decide a run's numbers."""


class TuneError(ValueError):
    """A tuning study that cannot start or go on: the message names the folder, field or value."""


class TuneStore:
    """The folder ``folder`` of one study."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)

    def lock(self) -> Lock:
        """Take the folder's lock (it also probes that the folder can be written)."""
        try:
            return acquire(self.folder, "uvms tune")
        except LockError as exc:
            raise TuneError(str(exc)) from None

    @property
    def journal(self) -> Path:
        """The Optuna journal file."""
        return self.folder / JOURNAL

    def check(self, spec: TuneSpec, resume: bool) -> None:
        """Refuse a folder that holds something else, or another study, or this one without ``resume``."""
        study = self.folder / STUDY_FILE
        others = sorted(
            p.name
            for p in self.folder.iterdir()
            if p.name not in FILES
            and p.name != LOCK
            and not TEMPORARY.match(p.name)
            and not p.name.startswith(f"{JOURNAL}.")  # the journal's own lock file
        )
        if not study.exists():
            if others or self.journal.exists():
                shown = ", ".join(others[:4] or [JOURNAL])
                raise TuneError(f"{self.folder}: holds other files ({shown}); give an empty or new folder")
            return
        if not resume:
            raise TuneError(
                f"{self.folder}: already holds a tuning study; give --resume to go on with it, "
                "--force to replace it, or another folder"
            )
        try:
            stored: dict[str, Any] = json.loads(study.read_text(encoding="utf-8"))
            old = stored["identity"]
            old_versions = stored["versions"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise TuneError(f"{study}: not a readable study file ({exc})") from None
        new = spec.identity()
        changed = [
            f"{k}: requested {new.get(k)!r}, the stored study has {old.get(k)!r}"
            for k in new
            if new.get(k) != old.get(k)
        ]
        if changed:
            raise TuneError(f"{self.folder}: --resume of another study; " + "; ".join(changed))
        here = versions()
        moved = [
            f"{n} {old_versions.get(n)} then, {here.get(n)} now"
            for n in IDENTITY
            if old_versions.get(n) != here.get(n)
        ]
        if moved:
            raise TuneError(f"{self.folder}: the study started under other versions ({'; '.join(moved)})")

    def begin(self, spec: TuneSpec) -> None:
        """Write ``study.json`` (if it is not there yet)."""
        study = self.folder / STUDY_FILE
        if not study.exists():
            write_json(study, {"identity": spec.identity(), "versions": versions()})

    def write_result(self, data: dict[str, Any]) -> Path:
        """Write ``tune.json``; its path."""
        path = self.folder / TUNE_FILE
        write_json(path, data)
        return path
