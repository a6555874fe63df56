"""One writer per run folder: the lock a training (and the comparison written into its folder) holds.

The writer holds ``.lock`` in the folder, a file it locks (``fcntl.flock``) and into which it writes its pid,
and removes it when done. A second writer finds the lock taken and is refused, naming that pid. The kernel
releases a lock when its process ends, however it ends (SIGKILL, a crash): a ``.lock`` left by a killed run is
stale, holds no lock, and the next writer takes it over. Where the platform has no ``flock`` (Windows) the lock
is the file itself, created exclusively: a stale one, its process gone, is removed by hand, as the refusal says.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

try:
    import fcntl
except ImportError:  # Windows
    fcntl = None  # type: ignore[assignment]

LOCK_FILE = ".lock"


class FolderInUseError(OSError):
    """A run folder that another process is writing."""


@contextlib.contextmanager
def locked(folder: str | Path) -> Iterator[None]:
    """Hold the lock of the existing folder ``folder`` for the block; :class:`FolderInUseError` if another
    process holds it."""
    path = Path(folder) / LOCK_FILE
    fd = _acquire(path, Path(folder))
    try:
        yield
    finally:
        if fcntl is None:  # the file is the lock (and an open file cannot be removed there)
            os.close(fd)
        with contextlib.suppress(FileNotFoundError):
            os.unlink(path)  # still locked: a writer that opened this file finds it gone once it locks, and retries
        if fcntl is not None:
            os.close(fd)


def _acquire(path: Path, folder: Path) -> int:
    flags = os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
    if fcntl is None:
        flags |= os.O_EXCL
    while True:
        try:
            fd = os.open(path, flags, 0o666)
        except FileExistsError:  # no flock: the file is the lock
            raise FolderInUseError(f"{folder} is in use by process {_holder(path)} (its {LOCK_FILE}); if that "
                                   f"process is gone, remove {path}") from None
        except OSError as err:
            raise OSError(f"cannot lock {folder}: {path} cannot be created ({os.strerror(err.errno or 0)}; a "
                          f"symbolic link there is refused)") from None
        if fcntl is None:
            break
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise FolderInUseError(f"{folder} is in use by process {_holder(path)}, which is writing it: wait for it "
                                   f"to end or stop it") from None
        with contextlib.suppress(FileNotFoundError):
            if os.stat(path, follow_symlinks=False).st_ino == os.fstat(fd).st_ino:
                break  # locked the file that is there now, not one its last holder has just removed
        os.close(fd)
    os.ftruncate(fd, 0)
    os.write(fd, f"{os.getpid()}\n".encode())
    return fd


def _holder(path: Path) -> str:
    """The pid written in the lock file ``path``, as text ("unknown" if unreadable)."""
    try:
        with open(path, "rb") as f:
            text = f.read(32).decode("ascii").strip()
    except (OSError, UnicodeDecodeError):
        return "unknown"
    return text if text.isdigit() else "unknown"
