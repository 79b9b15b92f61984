"""Files written whole or not at all: the one atomic writer of the package, and JSON through it.

A foundation module (it imports nothing of uvms), so that every layer can write its files the same
way: the sweep runner its chunks, :mod:`uvms.io` run folders and sweep stores, the plots their
figures, the report its page. A file is written to a temporary name in its own folder, flushed to
the disk (``fsync``), then renamed over the target, and the folder is flushed too, so a reader never
sees half a file, an interrupted write leaves the previous file intact, and a machine crash after
the rename cannot leave the new name on an empty file.
"""

from __future__ import annotations

import json
import math
import os
import re
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any


def atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    """Call ``write(tmp)`` on a temporary file beside ``path``, then rename it to ``path``.

    The temporary name (``.<stem>.<random>.tmp<suffix>``, :data:`TEMPORARY`) keeps the suffix,
    from which some writers (Pillow, ffmpeg) take the format. The file is fsynced before the rename
    and its folder after it, so the rename is durable. On any error (or interrupt) the temporary
    file is removed and the target left as it was.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}", dir=path.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; results are for sharing
        _fsync(tmp, os.O_RDONLY)
        os.replace(tmp, path)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError) and exc.filename is None:  # e.g. pyarrow's: name the file
            code = exc.errno
            if code is None and (found := re.search(r"\[errno (\d+)\]", str(exc))):
                code = int(found.group(1))  # pyarrow puts the errno in its text only
            if code is not None:
                raise OSError(code, os.strerror(code), str(path)) from exc
        raise
    _fsync(path.parent, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))


def swap(new: Path, old: Path) -> bool:
    """Exchange two directories in one step (Linux ``renameat2(RENAME_EXCHANGE)``).

    Readers of ``old``'s name see either its old content or ``new``'s whole, never a mix or nothing.

    Returns False (nothing done) where the platform or the file system cannot exchange names;
    raises ``OSError`` for any other failure.
    """
    import ctypes
    import errno

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(new), at_fdcwd, os.fsencode(old), rename_exchange) != 0:
        code = ctypes.get_errno()
        if code in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP):
            return False
        raise OSError(code, os.strerror(code), str(new), None, str(old))
    _fsync(old.parent, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    return True


def _fsync(path: Path, flags: int) -> None:
    fd = os.open(path, flags)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


TEMPORARY = re.compile(r"^\..+\.tmp(\.[^.]+)?$")
"""Names of :func:`atomic_write`'s temporary files: what a killed writer leaves behind."""


def remove_temporaries(folder: Path) -> list[Path]:
    """Remove the temporary files a killed :func:`atomic_write` left in ``folder``; return them.

    Only for a folder nobody else is writing (its writer holds :mod:`uvms.lock`).
    """
    removed = []
    for entry in folder.iterdir() if folder.is_dir() else ():
        if TEMPORARY.match(entry.name) and not entry.name.startswith(".uvms.lock") and entry.is_file():
            entry.unlink(missing_ok=True)
            removed.append(entry)
    return removed


def json_safe(value: Any) -> Any:
    """``value`` in plain JSON types: NaN and infinities become None, tuples lists."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value


def write_json(path: Path, data: Any) -> None:
    """Write ``data`` as indented JSON (:func:`json_safe`), atomically."""
    text = json.dumps(json_safe(data), indent=2) + "\n"

    def write(tmp: Path) -> None:
        tmp.write_text(text)

    atomic_write(path, write)
