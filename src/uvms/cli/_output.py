"""Where ``simulate --out`` and ``compare --out`` write: locked, checked before any work, never mixed.

Before computing, the folder is locked (:mod:`uvms.lock`: one writer per directory; a second one
is refused with who holds it, a stale lock is taken over and the takeover reported) and checked:
not a file, writable (the lock is the probe), and free of earlier results unless ``--force``.

With ``--force``, the new results are written into a fresh folder beside it (``.NAME.new-PID``)
that holds a copy of the lock (:meth:`uvms.lock.Lock.plant`), and swapped in at the end in one
step (:func:`uvms.atomic.swap`; two renames where the file system cannot exchange names), so that
a reader never sees a mix of two runs' files and the folder's name is never without its lock;
then the old results are removed. A staging folder that a killed writer left (``.NAME.new-*``,
``.NAME.old-*``) is removed by the next writer, who holds the lock that its writer held.

Whatever fails before the results are put in place leaves the folder as it was: a ``--force``
staging folder is removed, and what was added to a folder without old results is removed too. A
``--force`` run stopped by Ctrl-C keeps what it computed beside the old results
(``NAME.interrupted``), never over them: the old results stay whole.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType

from rich.markup import escape

from uvms.atomic import remove_temporaries
from uvms.cli._common import UserError, err
from uvms.lock import LOCK, Lock, LockError, LockHeld, acquire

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
    "identify.json",
    "index.html",
    "runs.parquet",
    "sweep.json",
)
"""Files that make a folder hold results (also in its sub-folders, one per run of a comparison).

A benchmark's leaderboard (``index.html``) and a sweep's files count too: a benchmark given a
sweep's folder, or a page of the user's, refuses it without ``--force`` (which replaces it whole).
"""


def _results(folder: Path) -> list[str]:
    found = [name for name in RESULT_FILES if (folder / name).exists()]
    found += sorted(
        f"{sub.name}/run.json" for sub in folder.iterdir() if sub.is_dir() and (sub / "run.json").exists()
    )
    return found


def _warn(message: str) -> None:
    err.print(f"[yellow]warning:[/] {escape(message)}", highlight=False, soft_wrap=True)


class Output:
    """The folder a command writes into (``None``: nothing is written); a context manager.

    ``with Output(folder, force, "uvms compare") as output:`` locks and checks it
    (:meth:`prepare`), and at the end removes what a failure left and releases the lock.
    """

    def __init__(self, folder: Path | None, force: bool = False, command: str = "uvms") -> None:
        self.target = folder
        self.force = force
        self.command = command
        self.created = False
        self.folder = folder
        """Where to write now: the target itself, or with ``--force`` over old results a new folder."""
        self.lock: Lock | None = None
        self.committed = False
        self._before: set[str] = set()

    def prepare(self) -> None:
        """Lock and check the target, make the folder to write into; a ``UserError`` before any work."""
        target = self.target
        if target is None:
            return
        if target.exists() and not target.is_dir():
            raise UserError(f"--out {target}: exists and is not a directory")
        try:
            self.lock = acquire(target, self.command)
        except LockHeld as exc:
            raise UserError(f"--out {exc}") from None
        except LockError as exc:
            text, probe = str(exc), f"cannot write to {target}: "
            text = f"cannot write there: {text.removeprefix(probe)}" if text.startswith(probe) else text
            raise UserError(f"--out {target}: {text}") from None
        try:
            self._check(target)
        except BaseException:
            self.release()
            raise

    def _check(self, target: Path) -> None:
        assert self.lock is not None
        if self.lock.took_over is not None:
            _warn(f"took over the stale lock of {target}: {self.lock.took_over} is gone")
        self.created = self.lock.made_folder
        try:
            for litter in [
                *target.parent.glob(f".{target.name}.new-*"),
                *target.parent.glob(f".{target.name}.old-*"),
            ]:
                shutil.rmtree(litter) if litter.is_dir() else litter.unlink()
                _warn(f"removed {litter}, left by a writer that was stopped")
            for litter in remove_temporaries(target):
                _warn(f"removed {litter}, left by an unfinished write")
            old = _results(target)
        except OSError as exc:
            raise UserError(f"--out {target}: cannot write there: {exc.strerror or exc}") from None
        if old and not self.force:
            shown = ", ".join(old[:4]) + (", ..." if len(old) > 4 else "")
            raise UserError(
                f"--out {target}: already holds results ({shown}); give --force to replace them, "
                "or choose another folder"
            )
        self._before = {entry.name for entry in target.iterdir()}
        if not old:
            return
        folder = target.parent / f".{target.name}.new-{os.getpid()}"
        try:
            folder.mkdir()
            self.folder = folder
            self.lock.plant(folder)
        except OSError as exc:
            raise UserError(f"--out {target}: cannot write beside it: {exc.strerror or exc}") from None
        except LockError as exc:
            raise UserError(f"--out {target}: {exc}") from None

    def __enter__(self) -> Output:
        self.prepare()
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        try:
            if kind is not None and not self.committed:
                self.discard()
        finally:
            self.release()

    def discard(self) -> None:
        """Remove what this command wrote and did not put in place; the folder is left as it was."""
        folder, target = self.folder, self.target
        if folder is None or target is None:
            return
        if folder != target:
            shutil.rmtree(folder, ignore_errors=True)
            self.folder = target
            return
        try:  # best effort, on the way out of a failure: never a second error over the first
            entries = list(folder.iterdir()) if folder.is_dir() else []
        except OSError:  # e.g. out of memory (ENOMEM): what was written stays, each file whole
            return
        for entry in entries:
            if entry.name in self._before or entry.name.startswith(LOCK):
                continue
            if entry.is_dir():
                shutil.rmtree(entry, ignore_errors=True)
            else:
                with contextlib.suppress(OSError):
                    entry.unlink(missing_ok=True)

    def release(self) -> None:
        """Release the lock (a folder made for it that stayed empty goes too)."""
        if self.lock is not None:
            self.lock.release()
            self.lock = None

    @contextmanager
    def saving(self) -> Iterator[None]:
        """Turn an ``OSError`` while writing (disk full, read-only) into one line naming the file."""
        try:
            yield
        except OSError as exc:
            where = exc.filename or self.folder or self.target
            raise UserError(f"cannot write {where}: {exc.strerror or exc}") from None

    @contextmanager
    def abandon_empty(self) -> Iterator[None]:
        """On an error inside, remove what was written and not put in place (see :meth:`discard`)."""
        try:
            yield
        except BaseException:
            if not self.committed:
                self.discard()
            raise

    def commit(self) -> None:
        """Put what was written in place: a ``--force`` folder swapped in for the old one."""
        from uvms.atomic import swap

        self.committed = True
        if self.target is None or self.folder == self.target:
            return
        new, target = self.folder, self.target
        assert new is not None
        if isinstance(sys.exc_info()[1], KeyboardInterrupt):
            self._keep_beside(new, target)
            return
        try:
            if not swap(new, target):  # two renames: the name is briefly free (without its lock)
                aside = target.parent / f".{target.name}.old-{os.getpid()}"
                target.rename(aside)
                try:
                    new.rename(target)
                except OSError as exc:
                    raise UserError(
                        f"--out {target}: another writer took the folder while the new results were put "
                        f"in place ({exc.strerror or exc}); they are in {new}, the old ones in {aside}"
                    ) from None
                new = aside
        except OSError as exc:
            raise UserError(
                f"--out {target}: cannot put the new results in place ({exc.strerror or exc}); "
                f"they are in {new}, the old ones are untouched"
            ) from None
        self.folder = target
        shutil.rmtree(new, ignore_errors=True)  # the old results (and the old copy of the lock)

    def _keep_beside(self, new: Path, target: Path) -> None:
        """An interrupted ``--force`` run: its partial results beside ``target``, the old ones kept whole.

        A run stopped by Ctrl-C is part of the new results; swapping it in would lose complete old
        ones for it. So the staging folder becomes ``NAME.interrupted`` (``NAME.interrupted-2``, ...
        if taken), without its copy of the lock, and one line says where each is.
        """
        kept = target.parent / f"{target.name}.interrupted"
        n = 1
        while kept.exists():
            n += 1
            kept = target.parent / f"{target.name}.interrupted-{n}"
        try:
            new.rename(kept)
        except OSError as exc:
            raise UserError(
                f"--out {target}: interrupted; the old results are kept, and what was computed could not "
                f"be put beside them ({exc.strerror or exc}): it is in {new}"
            ) from None
        (kept / LOCK).unlink(missing_ok=True)
        self.folder = kept
        _warn(
            f"--out {target}: interrupted, so its old results are kept whole; what was computed is in {kept}"
        )
