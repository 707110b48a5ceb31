"""The one atomic file writer of the package (a bottom module: it imports nothing of ours).

A file is written under a temporary name in its own folder, flushed to disk and renamed over
the target, so a reader (or an interrupted run) only ever sees the old or the new complete
file. The temporary file is created with mode ``0o666`` filtered by the process's umask,
like any file ``open`` creates (0644 under the usual umask 022), not ``mkstemp``'s 0600.
"""

from __future__ import annotations

import io
import os
import secrets
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO

TEMPORARY_SUFFIX = ".tmp"
"""Suffix of the temporary files (a leftover one is never a result)."""


def _create_temporary(path: Path) -> tuple[int, Path]:
    while True:
        tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}{TEMPORARY_SUFFIX}")
        try:
            return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666), tmp
        except FileExistsError:
            continue


def write_atomic(path: str | os.PathLike, data: bytes | str) -> Path:
    """Write ``data`` (text is UTF-8 encoded) to ``path`` atomically; return the path."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    return write_atomic_with(path, lambda fh: fh.write(raw))


def write_atomic_with(path: str | os.PathLike, write: Callable[[BinaryIO], Any]) -> Path:
    """Call ``write(binary file)`` on a temporary file, then rename it to ``path``.

    For writers that want a file object (``savefig``, ``csv.writer`` over a text wrapper).
    If ``write`` or the rename fails, the temporary file is removed and ``path`` is left as
    it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = _create_temporary(path)
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def write_text_atomic(path: str | os.PathLike, write: Callable[[io.TextIOBase], Any]) -> Path:
    """Like :func:`write_atomic_with` for a UTF-8 text stream (newlines written as given)."""
    def binary(fh: BinaryIO) -> None:
        text = io.TextIOWrapper(fh, encoding="utf-8", newline="")
        write(text)
        text.flush()
        text.detach()

    return write_atomic_with(path, binary)
