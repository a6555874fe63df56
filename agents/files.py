"""Writing into an output folder: atomic files (a reader sees the old file or the new one, never half of
one) and no writing through a symbolic link that leads out of the folder."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

_UMASK = os.umask(0)
os.umask(_UMASK)


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to; on success it replaces ``path`` in one rename (which
    replaces a symbolic link at ``path`` rather than writing where it points), else it is removed."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp" + path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp's file is private: give it a new file's usual permissions
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)


def write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def escaping_links(folder: str | Path) -> list[Path]:
    """The symbolic links under ``folder`` that point outside it (or nowhere)."""
    root = Path(folder).resolve()
    found = []
    for dirpath, dirnames, filenames in os.walk(root):  # does not descend into linked folders
        for name in dirnames + filenames:
            path = Path(dirpath, name)
            if path.is_symlink():
                target = path.resolve()
                if not target.exists() or not target.is_relative_to(root):
                    found.append(path)
    return found


def check_no_escaping_links(folder: str | Path) -> None:
    """Raise ValueError if writing into ``folder`` could follow a symbolic link out of it."""
    links = escaping_links(folder)
    if links:
        names = ", ".join(f"{p} -> {os.readlink(p)}" for p in links[:5])
        raise ValueError(f"{folder} holds symbolic links that lead out of it ({names}): refusing to write "
                         f"through them; remove them or choose another folder")


def clear_folder(folder: str | Path) -> None:
    """Remove everything inside ``folder`` (symbolic links are removed, never followed)."""
    for entry in Path(folder).iterdir():
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()
