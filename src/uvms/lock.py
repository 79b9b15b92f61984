"""One writer per directory: a lock file that says who holds it.

A foundation module (it imports nothing of uvms), so that every command that writes a result
directory (``sweep`` today; ``compare``, ``simulate --out``, ``tune``, ``benchmark`` later) takes
the same lock the same way. :func:`acquire` writes ``<folder>/.uvms.lock`` (JSON: the holder's PID,
host, start time and command) in one step, by hard-linking a finished temporary file to the lock's
name, which fails if the name exists; so a lock is never seen half written, and of two writers that
start together exactly one gets it. A lock whose holder is gone (same host, its PID no longer
alive) is stale: it is taken over and the takeover reported (:attr:`Lock.took_over`).
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["LOCK", "Holder", "Lock", "LockError", "LockHeld", "acquire"]

LOCK = ".uvms.lock"
"""The lock file's name inside the directory it guards."""


class LockError(RuntimeError):
    """A lock that cannot be taken: the message names the directory and why."""


class LockHeld(LockError):
    """The directory is locked by a live writer (:attr:`holder`)."""

    def __init__(self, path: Path, holder: Holder) -> None:
        self.path = path
        self.holder = holder
        super().__init__(
            f"{path.parent} is in use by {holder} (lock {path}); wait for it to finish, or remove the "
            "lock if that process is not a uvms command"
        )


@dataclass(frozen=True)
class Holder:
    """Who holds a lock."""

    pid: int
    host: str
    started: float
    """Start time, seconds since the epoch."""
    command: str = ""
    token: str = ""
    """A random name of this one lock, so that a release never removes somebody else's."""

    def __str__(self) -> str:
        when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(self.started))
        what = f"`{self.command}` " if self.command else ""
        return f"{what}PID {self.pid} on {self.host}, started {when}"

    def alive(self) -> bool:
        """Whether the holder may still run: on another host we cannot tell, so it counts as alive."""
        if self.host != socket.gethostname():
            return True
        if self.pid == os.getpid():
            return True
        try:
            os.kill(self.pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:  # alive, somebody else's
            return True
        return True

    @classmethod
    def read(cls, path: Path) -> Holder | None:
        """The holder written in ``path``; None if it is not a lock file (unreadable, not ours)."""
        try:
            data: Any = json.loads(path.read_text(encoding="utf-8"))
            return cls(
                pid=int(data["pid"]),
                host=str(data["host"]),
                started=float(data["started"]),
                command=str(data.get("command", "")),
                token=str(data.get("token", "")),
            )
        except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
            return None


@dataclass
class Lock:
    """A held lock; :meth:`release` it (or use it as a context manager)."""

    path: Path
    holder: Holder
    took_over: Holder | None = None
    """The stale holder whose lock this one replaced, if any."""
    made_folder: bool = False
    """Whether :func:`acquire` created the folder (then :meth:`release` removes it if left empty)."""

    def release(self) -> None:
        """Remove the lock if it is still this one; remove a folder made for it that stayed empty."""
        current = Holder.read(self.path)
        if current is not None and current.token == self.holder.token:
            self.path.unlink(missing_ok=True)
        if self.made_folder:
            with contextlib.suppress(OSError):  # not empty: it holds results now
                self.path.parent.rmdir()

    def plant(self, folder: str | os.PathLike[str]) -> Path:
        """Put a copy of this lock (same holder, same token) into ``folder``; return its path.

        For a writer that fills a new folder and then swaps it in place of the one it locked
        (:func:`uvms.atomic.swap`): the copy makes the lock go with the folder, so the locked name
        is never without it, and :meth:`release` still removes it there.

        Raises
        ------
        LockError
            If ``folder`` already holds a lock, or cannot be written.
        """
        folder = Path(folder)
        try:
            if not _link_new(folder, self.holder, folder / LOCK):
                raise LockError(f"{folder / LOCK} exists: {folder} is locked already")
        except OSError as exc:
            raise LockError(f"cannot write to {folder}: {exc.strerror or exc}") from None
        return folder / LOCK

    def __enter__(self) -> Lock:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def _link_new(folder: Path, holder: Holder, path: Path) -> bool:
    """Write ``holder`` to a temporary file and link it to ``path``; False if ``path`` exists."""
    fd, name = tempfile.mkstemp(prefix=".uvms.lock.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            json.dump(holder.__dict__, handle)
            handle.flush()
            os.fsync(handle.fileno())
        try:
            os.link(name, path)
        except FileExistsError:
            return False
        return True
    finally:
        os.unlink(name)


def acquire(folder: str | os.PathLike[str], command: str = "") -> Lock:
    """Take the lock of ``folder`` (created if missing), before anything is written there.

    Raises
    ------
    LockHeld
        If a live process holds it.
    LockError
        If ``folder`` cannot be written (the lock is also the probe that it can), or its lock file
        is not one (then remove it by hand).
    """
    folder = Path(folder)
    path = folder / LOCK
    if folder.exists() and not folder.is_dir():
        raise LockError(f"{folder} exists and is not a directory")
    made = not folder.exists()
    holder = Holder(
        pid=os.getpid(),
        host=socket.gethostname(),
        started=time.time(),
        command=command,
        token=os.urandom(8).hex(),
    )
    try:
        folder.mkdir(parents=True, exist_ok=True)
        took_over: Holder | None = None
        for _attempt in range(5):
            if _link_new(folder, holder, path):
                return Lock(path, holder, took_over, made)
            current = Holder.read(path)
            if current is None:
                # A lock file appears complete (it is linked whole), so this is no uvms lock.
                raise LockError(f"{path} is not a uvms lock file; remove it if no uvms command runs there")
            if current.alive():
                raise LockHeld(path, current)
            # Stale: move it aside under a name of our own, check that it is the one we judged.
            aside = folder / f"{LOCK}.stale-{holder.token}"
            try:
                os.rename(path, aside)
            except FileNotFoundError:  # somebody else took it over first: try again
                continue
            moved = Holder.read(aside)
            if moved is not None and moved.token != current.token and moved.alive():
                try:  # a live lock taken over between our read and our rename: give it back
                    os.link(aside, path)
                finally:
                    aside.unlink()
                raise LockHeld(path, moved)
            aside.unlink()
            took_over = current
        raise LockError(f"{path}: could not take the lock (other writers keep taking it)")
    except OSError as exc:
        if made:
            with contextlib.suppress(OSError):
                folder.rmdir()
        reason = exc.strerror or str(exc)
        raise LockError(f"cannot write to {folder}: {reason}") from None
