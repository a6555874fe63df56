"""agents.common.files and agents.runs.lock: atomic and staged writes, a full disk named as such, one writer per
folder."""

from __future__ import annotations

import errno
import os
from pathlib import Path

import pytest

from agents.common.files import DiskFullError, atomic_path, check_output_folder, staged_files, write_text
from agents.runs.lock import LOCK_FILE, FolderInUseError, locked

fcntl = pytest.importorskip("fcntl")  # the lock's own: POSIX


def test_a_write_that_finds_no_space_names_the_file_and_leaves_the_old_one(tmp_path):
    path = tmp_path / "status.json"
    path.write_text("old")
    with pytest.raises(DiskFullError) as raised:
        with atomic_path(path) as tmp:
            tmp.write_text("half")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    assert str(raised.value) == f"no space left on device: {path}"
    assert path.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["status.json"]


def test_a_library_error_that_wraps_no_space_is_a_full_disk(tmp_path):
    """safetensors reports the operating system's error inside its own exception."""
    with pytest.raises(DiskFullError):
        with atomic_path(tmp_path / "policy.safetensors"):
            raise RuntimeError(f"Error while serializing: I/O error: {os.strerror(errno.ENOSPC)} (os error 28)")


def test_staged_files_replace_together_or_not_at_all(tmp_path):
    outside = tmp_path / "outside.md"
    outside.write_text("not to be touched")
    out = tmp_path / "out"
    out.mkdir()
    (out / "comparison.md").symlink_to(outside)
    (out / "comparison.csv").write_text("previous")
    with pytest.raises(KeyboardInterrupt):
        with staged_files(out) as stage:
            (stage / "comparison.md").write_text("new")
            raise KeyboardInterrupt
    assert (out / "comparison.csv").read_text() == "previous" and (out / "comparison.md").is_symlink()
    with staged_files(out) as stage:
        (stage / "comparison.md").write_text("new")
        (stage / "comparison.csv").write_text("new")
    assert outside.read_text() == "not to be touched"  # the link was replaced, not written through
    assert sorted(p.name for p in out.iterdir()) == ["comparison.csv", "comparison.md"]
    assert not (out / "comparison.md").is_symlink() and (out / "comparison.csv").read_text() == "new"


def test_output_folders_are_checked_before_writing(tmp_path):
    (tmp_path / "file").write_text("x")
    (tmp_path / "link").symlink_to(tmp_path)
    for bad, error in (("file", NotADirectoryError), ("file/below", NotADirectoryError), ("link", ValueError)):
        with pytest.raises(error, match="--out"):
            check_output_folder(tmp_path / bad)
    assert check_output_folder(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    assert not (tmp_path / "new").exists()  # checked, not created


def test_one_writer_per_folder(tmp_path):
    with locked(tmp_path):
        assert (tmp_path / LOCK_FILE).read_text() == f"{os.getpid()}\n"
        with pytest.raises(FolderInUseError, match=f"in use by process {os.getpid()}"):
            with locked(tmp_path):
                pass
    assert not (tmp_path / LOCK_FILE).exists()


def test_a_stale_lock_is_taken_over(tmp_path):
    """A lock file whose process is gone holds no lock (the kernel released it): the next writer takes it."""
    (tmp_path / LOCK_FILE).write_text("999999999\n")
    with locked(tmp_path):
        write_text(tmp_path / "status.json", "{}")
    assert not (tmp_path / LOCK_FILE).exists()


def test_a_lock_held_elsewhere_is_refused_and_kept(tmp_path):
    fd = os.open(tmp_path / LOCK_FILE, os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        os.write(fd, b"4242\n")
        with pytest.raises(FolderInUseError, match="in use by process 4242"):
            with locked(tmp_path):
                pass
        assert Path(tmp_path / LOCK_FILE).read_text() == "4242\n"
    finally:
        os.close(fd)


def test_a_link_at_the_lock_is_refused(tmp_path):
    (tmp_path / LOCK_FILE).symlink_to(tmp_path / "elsewhere")
    with pytest.raises(OSError, match="symbolic link"):
        with locked(tmp_path):
            pass
    assert not (tmp_path / "elsewhere").exists()
