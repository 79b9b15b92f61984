"""The folder of a tuning study: locked, checked, and what it holds.

- ``study.json``: the study's identity (:meth:`~uvms.tune.spec.TuneSpec.identity`: everything but
  the number of trials) and the versions it started under; written before the first trial;
- ``study.journal``: the Optuna study of every label (``JournalStorage`` with a file backend), one
  line per event, so that an interrupted study loses nothing it finished;
- ``tune.json``: the outcome (:mod:`uvms.tune.result`), written at the end;
- ``pareto.png`` and ``pareto.svg``: RMS against control energy of every trial, one panel per
  label (``uvms tune`` draws them: :func:`uvms.plots.pareto.write_pareto`);
- ``.uvms.lock`` while a study works there (:mod:`uvms.lock`).

Each of ``study.json``, ``study.journal`` and ``tune.json`` has its checksum record beside it
(``NAME.sha256``, :mod:`uvms.atomic`), naming the study's identity (:func:`identity_digest`). The
journal, which Optuna appends to, gets a new record after every round of trials
(:meth:`TuneStore.checkpoint`); on ``--resume`` its recorded part is verified and what follows it
(trials that were running, a line cut by a full disk) is cut off and run again. A journal that
fails its check, has no record, or is another study's is moved aside to ``study.journal.rejected``
(reported) and its trials are run again: the seeded search gives the same trials, so the outcome
is the same. ``tune.json`` is rebuilt from the journal by ``--resume``.

A folder that already holds a study is only written with ``resume``, and only by the same study
under the same versions of uvms, numba and numpy (any number of trials: more go on, fewer read the
first ones).
"""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

from uvms.atomic import (
    SIDECAR,
    TEMPORARY,
    StoredFileError,
    checked_prefix,
    sidecar,
    verify,
    write_json_checked,
    write_sidecar,
)
from uvms.lock import LOCK, Lock, LockError, acquire
from uvms.tune.spec import TuneSpec
from uvms.versions import versions

__all__ = [
    "FILES",
    "IDENTITY",
    "JOURNAL",
    "PARETO_FILE",
    "STUDY_FILE",
    "TUNE_FILE",
    "TuneError",
    "TuneNotice",
    "TuneStore",
    "identity_digest",
]

STUDY_FILE = "study.json"
JOURNAL = "study.journal"
TUNE_FILE = "tune.json"
PARETO_FILE = "pareto.png"
FILES = (STUDY_FILE, JOURNAL, TUNE_FILE, PARETO_FILE, "pareto.svg")
"""The files a study writes."""

IDENTITY = ("uvms", "numba", "numpy")
"""The versions a resumed study must run under: those that decide a run's numbers."""


REJECTED_JOURNAL = f"{JOURNAL}.rejected"
"""Where a journal that fails its check is moved (the journal's own names are not "other files")."""
AGAIN = "give --force to start the study again"


class TuneError(ValueError):
    """A tuning study that cannot start or go on: the message names the folder, field or value."""


class TuneNotice(UserWarning):
    """What the store did on its own: a damaged or unrecorded journal moved aside and run again."""


def identity_digest(spec: TuneSpec) -> str:
    """SHA-256 of the study's identity: the group every checksum record of its folder names."""
    text = json.dumps(spec.identity(), sort_keys=True, separators=(",", ":"), allow_nan=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


class TuneStore:
    """The folder ``folder`` of one study; ``notice(message)`` reports what it did on its own."""

    def __init__(self, folder: str | Path, notice: Callable[[str], None] | None = None) -> None:
        self.folder = Path(folder)
        self.notice = notice or (lambda message: warnings.warn(message, TuneNotice, stacklevel=3))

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
            if p.name.removesuffix(SIDECAR) not in FILES  # a file or its checksum record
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
            verify(study, None, AGAIN)
        except StoredFileError as exc:
            raise TuneError(str(exc)) from None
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
        self._recover_journal(spec)

    def _recover_journal(self, spec: TuneSpec) -> None:
        """Keep the journal's verified part; move a journal that fails its check aside (reported)."""
        journal = self.journal
        if not journal.exists():
            return
        try:
            cut = checked_prefix(journal, identity_digest(spec), AGAIN)
        except StoredFileError as exc:
            target = self.folder / REJECTED_JOURNAL
            os.replace(journal, target)
            sidecar(journal).unlink(missing_ok=True)
            self.notice(f"{exc.args[0].split('; ')[0]}; moved to {target}: its trials are run again")
            return
        if cut:
            self.notice(f"{journal}: {cut} bytes after its last checkpoint cut off; those trials run again")

    def begin(self, spec: TuneSpec) -> None:
        """Write ``study.json`` (if it is not there yet)."""
        study = self.folder / STUDY_FILE
        if not study.exists():
            write_json_checked(
                study, {"identity": spec.identity(), "versions": versions()}, identity_digest(spec)
            )

    def checkpoint(self, spec: TuneSpec) -> None:
        """Record the journal's checksum as it stands (after a round of trials, and at the end)."""
        if self.journal.exists():
            write_sidecar(self.journal, identity_digest(spec))

    def write_result(self, data: dict[str, Any], spec: TuneSpec) -> Path:
        """Write ``tune.json`` (with its checksum record); its path."""
        path = self.folder / TUNE_FILE
        write_json_checked(path, data, identity_digest(spec))
        return path
