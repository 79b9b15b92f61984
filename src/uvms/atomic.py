"""Files written whole or not at all: the one atomic writer of the package, and JSON through it.

A foundation module (it imports nothing of uvms), so that every layer can write its files the same
way: the sweep runner its chunks, :mod:`uvms.io` run folders and sweep stores, the plots their
figures, the report its page. A file is written to a temporary name in its own folder, flushed to
the disk (``fsync``), then renamed over the target, and the folder is flushed too, so a reader never
sees half a file, an interrupted write leaves the previous file intact, and a machine crash after
the rename cannot leave the new name on an empty file.

Every file that uvms writes and reads again is written through :func:`write_checked` (or
:func:`write_json_checked`): beside ``NAME`` it writes ``NAME.sha256``, a small JSON record of the
file's size and SHA-256 and of the result it belongs to (``group``: e.g. a sweep's fingerprint, or
the SHA-256 of a run's ``run.json``). Every reader calls :func:`verify` first, so a flipped byte, a
truncated, deleted or swapped file is never used: :class:`StoredFileError` says which file, in one
line, and what to do. The record is written before the file (both atomically): a writer killed
between the two leaves a pair that disagrees, which the reader refuses, never a file that passes
unchecked. A file of an older uvms (no record) is refused with the same one line, naming the rerun
that writes it again. An append-only file (the study journal) is checked on its first ``size``
bytes (:func:`verify` with ``prefix=True``): what was appended since the last record is unverified
and the caller decides (:func:`checked_prefix`).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

SIDECAR = ".sha256"
"""Suffix of a stored file's checksum record: ``runs.parquet`` has ``runs.parquet.sha256``."""
SIDECAR_FORMAT = 1
"""Format of the checksum record this uvms writes and reads."""


class StoredFileError(ValueError):
    """A stored file that fails its check (damaged, missing, of another result, unchecked): one line."""


def atomic_write(path: Path, write: Callable[[Path], object]) -> None:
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


# --- checked files: content checksums ------------------------------------------------------------


def sidecar(path: Path) -> Path:
    """The checksum record of ``path`` (``NAME.sha256`` beside it)."""
    return path.with_name(path.name + SIDECAR)


def file_digest(path: Path, size: int | None = None) -> str:
    """SHA-256 (hex) of ``path``'s bytes, or of its first ``size`` bytes."""
    digest = hashlib.sha256()
    left = -1 if size is None else size
    with path.open("rb") as handle:
        while left != 0:
            block = handle.read(1 << 20 if left < 0 else min(left, 1 << 20))
            if not block:
                break
            digest.update(block)
            left -= len(block) if left > 0 else 0
    return digest.hexdigest()


def write_sidecar(path: Path, group: str = "", size: int | None = None) -> None:
    """Write ``path``'s checksum record (of its first ``size`` bytes, or all), atomically."""
    size = path.stat().st_size if size is None else size
    record = {
        "format": SIDECAR_FORMAT,
        "file": path.name,
        "size": size,
        "sha256": file_digest(path, size),
        "group": group,
    }
    write_json(sidecar(path), record)


def write_checked(path: Path, write: Callable[[Path], object], group: str = "") -> str:
    """:func:`atomic_write` ``path`` and its checksum record (written first); the file's SHA-256.

    ``group`` names the result the file belongs to (a reader that knows it checks it: a part of
    another result is refused). The digest is taken of the temporary file before the rename, so
    the record describes exactly the bytes that are renamed into place.
    """
    record: dict[str, Any] = {}

    def write_and_record(tmp: Path) -> None:
        write(tmp)
        size = tmp.stat().st_size
        record.update(format=SIDECAR_FORMAT, file=path.name, size=size, sha256=file_digest(tmp), group=group)
        write_json(sidecar(path), record)

    atomic_write(path, write_and_record)
    return str(record["sha256"])


def write_json_checked(path: Path, data: Any, group: str = "") -> str:
    """:func:`write_json` through :func:`write_checked`; the file's SHA-256."""
    text = json.dumps(json_safe(data), indent=2) + "\n"
    return write_checked(path, lambda tmp: tmp.write_text(text), group)


def read_sidecar(path: Path, again: str) -> dict[str, Any]:
    """``path``'s checksum record, checked for shape; a :class:`StoredFileError` naming ``path``."""
    record_path = sidecar(path)
    if not record_path.is_file():
        raise StoredFileError(
            f"{path}: no checksum record ({record_path.name}): written by an older uvms or by "
            f"hand, so it cannot be trusted; {again}"
        )
    try:
        record = json.loads(record_path.read_text(encoding="utf-8"))
        fields = (record["format"], record["file"], record["size"], record["sha256"], record["group"])
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
        raise StoredFileError(f"{record_path}: not a readable checksum record (damaged); {again}") from None
    if not isinstance(fields[0], int) or fields[0] > SIDECAR_FORMAT:
        raise StoredFileError(
            f"{record_path}: checksum record of format {fields[0]!r}, from a newer uvms (this one "
            f"reads {SIDECAR_FORMAT}); use that version"
        )
    # ``file`` is the name it was written under, for the eye: a copy under another name with its
    # record (``cp benchmark.json old.json``, and the record) is the same content.
    if not isinstance(fields[2], int) or not isinstance(fields[3], str):
        raise StoredFileError(f"{record_path}: not a readable checksum record (damaged); {again}")
    return dict(record)


def verify(path: Path, group: str | None = None, again: str = "", prefix: bool = False) -> dict[str, Any]:
    """Check ``path`` against its checksum record; the record.

    Parameters
    ----------
    path
        The stored file.
    group
        The result it must belong to (None: any).
    again
        What the user can do, appended to the message (e.g. ``rerun with --resume to rebuild it``).
    prefix
        Check only the first ``size`` bytes the record covers (an append-only file); the file may
        be longer.

    Raises
    ------
    StoredFileError
        One line naming the file: missing, no record (an older uvms), a size or SHA-256 that does
        not match (damaged or replaced), or a part of another result.
    """
    if not path.is_file():
        raise StoredFileError(f"{path}: missing (deleted?); {again}")
    record = read_sidecar(path, again)
    size = path.stat().st_size
    if size < record["size"] or (size != record["size"] and not prefix):
        raise StoredFileError(
            f"{path}: {size} bytes where its checksum record says {record['size']} (truncated or "
            f"changed); {again}"
        )
    if file_digest(path, record["size"] if prefix else None) != record["sha256"]:
        raise StoredFileError(f"{path}: its content does not match its checksum (a damaged file); {again}")
    if group is not None and record["group"] != group:
        raise StoredFileError(
            f"{path}: it belongs to another result (its record names {str(record['group'])[:12]}..., "
            f"this one is {group[:12]}...): a file copied from elsewhere; {again}"
        )
    return record


def verify_beside(path: Path, anchor: Path, again: str) -> dict[str, Any]:
    """:func:`verify` ``path``, of the same result as ``anchor`` where that has a record (its group).

    For a file that may be read alone (``tune.json`` given to ``benchmark --tuned``) but must not be
    another result's when its result's other files are there (``study.json`` beside it).
    """
    group = str(verify(anchor, None, again)["group"]) if sidecar(anchor).is_file() else None
    return verify(path, group, again)


def checked_prefix(path: Path, group: str | None, again: str) -> int:
    """Verify an append-only file's recorded prefix, cut what follows it; the bytes cut.

    What was appended after the last :func:`write_sidecar` is unverified (a writer killed after
    appending, a disk that filled mid-line), so it is removed and redone by the caller. A file
    without a record is left whole only if it is empty.
    """
    record = verify(path, group, again, prefix=True)
    extra = path.stat().st_size - int(record["size"])
    if extra:
        with path.open("r+b") as handle:
            handle.truncate(int(record["size"]))
            handle.flush()
            os.fsync(handle.fileno())
    return extra
