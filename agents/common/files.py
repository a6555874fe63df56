"""Reading the files a user hands in and writing into an output folder.

Reading: only regular files (a link to one is followed; devices, pipes and sockets are refused before a byte is
read), at most a bound of bytes (one more is read to tell a file at the bound from a larger one), YAML without
aliases; the errors name the file and never echo what it holds. Writing: atomic files (a reader sees the old
file or the new one, never half of one), sets of files that replace their namesakes together, no writing
through a symbolic link that leads out of the folder, output folders checked before a long computation and a
full disk reported as such.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import os
import shutil
import signal
import stat
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import yaml

_UMASK = os.umask(0)
os.umask(_UMASK)


def check_regular(path: str | Path, max_bytes: int) -> int:
    """The size of ``path`` in bytes if it is a regular file (or a link to one) of at most ``max_bytes``;
    FileNotFoundError if there is none, ValueError for a device, pipe, socket or folder or a larger file."""
    return _checked_size(os.stat(path), path, max_bytes)


def _checked_size(status: os.stat_result, path: str | Path, max_bytes: int) -> int:
    if not stat.S_ISREG(status.st_mode):
        kind = "a folder" if stat.S_ISDIR(status.st_mode) else "a device, pipe or socket"
        raise ValueError(f"{path} is {kind}, not a regular file: refusing to read it")
    if status.st_size > max_bytes:
        raise ValueError(f"{path} is {status.st_size} bytes, more than the {max_bytes} it may have")
    return status.st_size


def read_bytes(path: str | Path, max_bytes: int) -> bytes:
    """The bytes of the regular file ``path`` (:func:`check_regular`), reading at most ``max_bytes`` + 1 of them
    (a file that grows past the bound while it is read is refused too)."""
    check_regular(path, max_bytes)  # a device or pipe is refused before it is opened
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    with os.fdopen(fd, "rb") as f:
        _checked_size(os.fstat(fd), path, max_bytes)  # the file opened, should it have changed since
        data = f.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise ValueError(f"{path} is more than the {max_bytes} bytes it may have")
    return data


def read_text(path: str | Path, max_bytes: int) -> str:
    """The UTF-8 text of the regular file ``path`` of at most ``max_bytes`` (:func:`read_bytes`)."""
    try:
        return read_bytes(path, max_bytes).decode()
    except UnicodeDecodeError as err:
        raise ValueError(f"{path} is not UTF-8 text (byte {err.start})") from None


MAX_YAML_BYTES = 32 * 2**10
"""Largest YAML file read, bytes (a training configuration is about 2 kB): PyYAML reads some 10 kB/s of the
worst text on a busy core."""
MAX_YAML_DEPTH = 32
"""Deepest nesting of a YAML document read (PyYAML's time grows with the square of the depth)."""


@functools.cache
def plain_loader() -> type[yaml.SafeLoader]:
    """``yaml.safe_load``'s loader without aliases (``*name``: a few hundred bytes of nested aliases stand for
    billions of values, and no file of this project holds one) and at most :data:`MAX_YAML_DEPTH` deep. Built
    on first use: PyYAML comes with the train extra, and the commands' parsers (``python -m aalc_gym --help``)
    import this module on the core install."""
    import yaml

    class PlainLoader(yaml.SafeLoader):
        depth = 0

        def compose_node(self, parent, index):
            problem = ("aliases (*name) are not allowed" if self.check_event(yaml.AliasEvent) else
                       f"nested more than {MAX_YAML_DEPTH} deep" if self.depth >= MAX_YAML_DEPTH else None)
            if problem:
                raise yaml.composer.ComposerError(None, None, problem, self.peek_event().start_mark)
            self.depth += 1
            try:
                return super().compose_node(parent, index)
            finally:
                self.depth -= 1

    return PlainLoader


def __getattr__(name: str) -> Any:
    """``files.PlainLoader``, :func:`plain_loader`'s class (which ``run_layouts`` subclasses)."""
    if name == "PlainLoader":
        return plain_loader()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def read_yaml(path: str | Path, max_bytes: int = MAX_YAML_BYTES, loader: type[yaml.SafeLoader] | None = None) -> Any:
    """The YAML document in the regular file ``path`` (:func:`read_text`), read by ``loader`` (default
    :func:`plain_loader`: safe, without aliases); ValueError naming the file and the place of an error, never its
    text."""
    import yaml

    loader = plain_loader() if loader is None else loader
    text = read_text(path, max_bytes)
    try:
        return yaml.load(text, Loader=loader)  # noqa: S506  (a safe loader)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ValueError(f"{path} is not readable YAML: {err.problem or err.context}{where}") from None
    except yaml.YAMLError as err:
        raise ValueError(f"{path} is not readable YAML ({type(err).__name__})") from None
    except RecursionError:
        raise ValueError(f"{path} is not readable YAML: nested too deeply") from None
    except ValueError as err:  # an integer of more digits than Python converts
        raise ValueError(f"{path} is not readable YAML: {str(err).split(';')[0]}") from None
class DiskFullError(OSError):
    """A write that found no space left on the device (or the user's disk quota used up)."""

    def __str__(self) -> str:
        return f"no space left on device: {self.filename}"


def _is_disk_full(err: BaseException) -> bool:
    """Whether ``err`` is the operating system's "no space" (or a library's wrapping of it: safetensors)."""
    if isinstance(err, OSError):
        return err.errno in (errno.ENOSPC, errno.EDQUOT)
    return os.strerror(errno.ENOSPC) in str(err)


def _raise_if_disk_full(err: BaseException, path: str | Path) -> None:
    """Raise :class:`DiskFullError` naming ``path`` if ``err`` is a full disk not yet reported as one."""
    if _is_disk_full(err) and not isinstance(err, DiskFullError):
        raise DiskFullError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path)) from None


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to; on success it replaces ``path`` in one rename (which
    replaces a symbolic link at ``path`` rather than writing where it points), else it is removed. Running out
    of space raises :class:`DiskFullError` naming ``path``; ``path`` is then as it was."""
    path = Path(path)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp" + path.suffix, dir=path.parent)
        os.close(fd)
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp's file is private: give it a new file's usual permissions
        os.replace(tmp, path)
    except Exception as err:
        _raise_if_disk_full(err, path)
        raise
    finally:
        if tmp is not None:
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


def check_output_folder(folder: str | Path, flag: str = "--out") -> Path:
    """Refuse, before any long computation, an output folder that cannot be written: a file, a symbolic link,
    one below a file or in a folder that is not writable."""
    folder = Path(folder)
    if folder.is_symlink():
        raise ValueError(f"{flag} {folder} is a symbolic link (to {os.readlink(folder)!r:.200}): refusing to write "
                         f"through it; give the folder itself")
    if folder.exists() and not folder.is_dir():
        raise NotADirectoryError(f"{flag} {folder} is a file, not a folder")
    existing = next(p for p in (folder.absolute(), *folder.absolute().parents) if p.exists())
    if not existing.is_dir():
        raise NotADirectoryError(f"{flag} {folder}: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise PermissionError(f"{flag} {folder}: {existing} is not writable")
    return folder


def check_apart(source: str | Path, dest: str | Path, source_flag: str, dest_flag: str) -> None:
    """Refuse writing into ``dest`` when it is the folder ``source`` read from, or one holds the other (links
    resolved): the source would be replaced, or written into."""
    a, b = Path(source).resolve(), Path(dest).resolve()
    if a == b or a.is_relative_to(b) or b.is_relative_to(a):
        relation = "is" if a == b else "is inside" if a.is_relative_to(b) else "holds"
        raise ValueError(f"{source_flag} {source} {relation} {dest_flag} {dest} ({a}): writing there would replace "
                         f"or change what it reads; give another {dest_flag}")


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """SIGINT and SIGTERM held back (in the main thread, where the platform can) until the block ends."""
    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


@contextlib.contextmanager
def temporary_folder(beside: Path) -> Iterator[Path]:
    """A new empty folder beside the path ``beside`` (hidden, named after it and this process's id), removed with
    what it still holds when the block ends; running out of space raises :class:`DiskFullError` naming
    ``beside``. Such folders left by a process that no longer runs (killed) are removed first."""
    remove_stale(beside)
    folder = None
    try:
        folder = Path(tempfile.mkdtemp(prefix=f".{beside.name}.{os.getpid()}.", suffix=".tmp", dir=beside.parent))
        os.chmod(folder, 0o777 & ~_UMASK)
        yield folder
    except Exception as err:
        _raise_if_disk_full(err, beside)
        raise
    finally:
        if folder is not None:
            shutil.rmtree(folder, ignore_errors=True)


def remove_stale(beside: Path) -> None:
    """Remove the temporary folders of :func:`temporary_folder` beside ``beside`` whose process has ended (a
    SIGKILL, or a SIGTERM during a write, leaves one; the files it replaces are whole either way)."""
    prefix = f".{beside.name}."
    with contextlib.suppress(FileNotFoundError):
        for entry in beside.parent.iterdir():
            pid = entry.name[len(prefix):].split(".", 1)[0]
            if (entry.name.startswith(prefix) and entry.name.endswith(".tmp") and pid.isascii() and pid.isdigit()
                    and not _running(int(pid)) and entry.is_dir() and not entry.is_symlink()):
                shutil.rmtree(entry, ignore_errors=True)


def _running(pid: int) -> bool:
    """Whether a process of id ``pid`` runs (ours or another user's)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


@contextlib.contextmanager
def staged_files(folder: str | Path) -> Iterator[Path]:
    """A temporary folder inside ``folder`` to write a set of files to (also in sub-folders); on success they
    replace their namesakes in ``folder`` together (each in one rename, signals held until the last is in
    place), else none does. A sub-folder of ``folder`` that is a symbolic link or a file is refused before any
    file is replaced. Running out of space raises :class:`DiskFullError`."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    with temporary_folder(folder / ".staged") as stage:
        yield stage
        files = sorted(p.relative_to(stage) for p in stage.rglob("*") if not p.is_dir())
        for sub in sorted({a for p in files for a in p.parents} - {Path(".")}):
            target = folder / sub
            if target.is_symlink() or (target.exists() and not target.is_dir()):
                raise ValueError(f"{target} is a symbolic link or a file: refusing to write the files of {sub} "
                                 f"there")
        with signals_held():
            for name in files:
                os.chmod(stage / name, 0o666 & ~_UMASK)
                (folder / name).parent.mkdir(parents=True, exist_ok=True)
                os.replace(stage / name, folder / name)


def replace_folder(source: Path, dest: Path) -> None:
    """Put the folder ``source`` at ``dest`` by renames, replacing what ``dest`` held (a symbolic link there is
    removed, never followed); ``source`` and ``dest`` are in the same folder."""
    if dest.is_symlink() or dest.is_file():
        dest.unlink()
    elif dest.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{dest.name}.", suffix=".old", dir=dest.parent))
        os.replace(dest, old / dest.name)
        os.replace(source, dest)
        shutil.rmtree(old)
        return
    os.replace(source, dest)


def clear_folder(folder: str | Path, keep: tuple[str, ...] = ()) -> None:
    """Remove everything inside ``folder`` but the names ``keep`` (symbolic links are removed, never followed)."""
    for entry in Path(folder).iterdir():
        if entry.name in keep:
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()
