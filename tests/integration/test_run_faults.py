"""Training under faults: killed at random moments, on a full disk, beside a second writer; the run folder's
guards (only a run folder is overwritten, a cut checkpoint is skipped, the checkpoint bound holds what is written);
a comparison stopped by Ctrl-C.

``python tests/integration/test_run_faults.py full-disk MOUNT OUT`` is the full-disk driver, run by the test in a
mount namespace of its own (``unshare``), where it mounts a small tmpfs at MOUNT.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import traceback
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
TRIALS = 20
TINY = {"n_envs": 2, "n_steps": 16, "batch_size": 32, "n_epochs": 1, "net_arch": [8], "eval_freq_steps": 32,
        "n_eval_episodes": 1, "checkpoint_freq_steps": 32, "total_timesteps": 128, "vec_env": "batched",
        "torch_threads": 1}
"""A run of 128 steps with a checkpoint and an evaluation every 32 (episodes of 1 s)."""
KILLED = 1024
"""Steps of the runs killed at random moments: 32 checkpoints, so most of a run's life is spent training."""
LONG = 30_000
"""Steps of a tiny run that trains for minutes (938 checkpoints)."""


def tiny_config(folder: Path, **fields) -> Path:
    """The :data:`TINY` configuration (with ``fields``) as a YAML file in ``folder``."""
    from agents.runs.config import DEFAULT_CONFIG

    config = yaml.safe_load(DEFAULT_CONFIG.read_text())
    config.update(TINY, env_kwargs={**config["env_kwargs"], "max_duration_seconds": 1.0}, **fields)
    path = folder / "tiny.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def fork_train(argv: list[str], log: Path) -> int:
    """``train.py argv`` in a forked child (the modules already imported), its stdout and stderr into
    ``log``.out/.err; the child's pid. Its exit status is train.py's."""
    pid = os.fork()
    if pid:
        return pid
    code = 1
    try:
        for fd, suffix in ((1, ".out"), (2, ".err")):
            os.dup2(os.open(f"{log}{suffix}", os.O_WRONLY | os.O_CREAT | os.O_TRUNC), fd)
        sys.stdout = open(1, "w", buffering=1, closefd=False)
        sys.stderr = open(2, "w", buffering=1, closefd=False)
        from agents.cli.train import main

        main([*argv, "--no-progress", "--compare-seconds", "0"])
        code = 0
    except SystemExit as err:
        code = err.code if isinstance(err.code, int) else 1
    except BaseException:  # noqa: BLE001  (reported as the child's failure)
        traceback.print_exc()
    finally:
        sys.stderr.flush()
        os._exit(code)


def wait(pid: int) -> int:
    return os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])


def run_train(argv: list[str], log: Path) -> tuple[int, str]:
    """``train.py argv`` to its end in a forked child: its exit status and stderr."""
    code = wait(fork_train(argv, log))
    return code, Path(f"{log}.err").read_text()


def snapshot(folder: Path, skip: Path) -> dict[str, str]:
    """Every file under ``folder`` but under ``skip``, with its content's hash."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
            for p in sorted(folder.rglob("*")) if not p.is_relative_to(skip)}


def curve_steps(run: Path) -> list[int]:
    with open(run / "learning_curve.csv") as f:
        return [int(r["timesteps"]) for r in csv.DictReader(f)]


def is_one_line_refusal(code: int, stderr: str) -> bool:
    """train.py's refusal: exit status 2, no traceback, argparse's one line last."""
    return code == 2 and "Traceback" not in stderr and ": error: " in stderr.strip().splitlines()[-1]


@pytest.fixture(scope="module")
def imported():
    """The modules a training imports, loaded before any child is forked (so that a trial times the training,
    not seconds of imports): also those imported on first use, by torch's Adam and by the learning curve."""
    import torch._dynamo  # noqa: F401

    import agents.cli.train  # noqa: F401
    import agents.evaluation.plots  # noqa: F401
    import agents.training.train  # noqa: F401


@pytest.mark.slow  # two minutes on two busy cores
def test_sigkill_at_random_moments_then_resume(tmp_path, imported):
    """At least 20 seeded trials: each run is killed at a random moment of its life, then resumed; each either
    completes with a learning curve of strictly increasing steps or is refused with one line, and nothing
    outside its run folder changes."""
    config = tiny_config(tmp_path, total_timesteps=KILLED)
    for name in ("cold", "untouched"):  # the second run's length: without the first's caches to fill
        started = time.perf_counter()
        code, err = run_train(["--config", str(config), "--out", str(tmp_path / name)], tmp_path / name)
        assert code == 0, err
        lifetime = time.perf_counter() - started
    rng = np.random.default_rng(19)
    outcomes = []
    for trial in range(TRIALS):
        folder, logs = tmp_path / f"trial{trial}", tmp_path / f"logs{trial}"
        (folder / "tmp").mkdir(parents=True)
        logs.mkdir()
        (folder / "neighbour.txt").write_text("not part of the run")
        run = folder / "run"
        before = snapshot(folder, run)
        os.environ["TMPDIR"] = str(folder / "tmp")
        try:
            pid = fork_train(["--config", str(config), "--out", str(run)], logs / "first")
            time.sleep(rng.uniform(0, 1.2 * lifetime))
            os.kill(pid, signal.SIGKILL)
            wait(pid)
            code, err = run_train(["--resume", "--out", str(run)], logs / "resume")
        finally:
            del os.environ["TMPDIR"]
        if code == 0:
            assert json.loads((run / "status.json").read_text())["status"] == "complete"
            steps = curve_steps(run)
            assert steps == sorted(set(steps)) and steps[-1] == KILLED, steps
            outcomes.append("resumed")
        else:
            assert is_one_line_refusal(code, err), err
            outcomes.append("refused")
        assert snapshot(folder, run) == before  # nothing outside the run folder changed, the temp folder empty
    print(Counter(outcomes))
    assert outcomes.count("resumed") >= TRIALS // 4, outcomes  # the kills land while it trains, not only after


def test_a_second_writer_is_refused_while_a_run_trains(tmp_path, imported):
    """train.py --resume and --overwrite on a folder a run is training into: both refused with one line naming
    the process; the run, then stopped by SIGTERM, is saved whole."""
    config = tiny_config(tmp_path)
    run = tmp_path / "run"
    pid = fork_train(["--config", str(config), "--out", str(run), "--timesteps", str(LONG)], tmp_path / "first")
    try:
        deadline = time.monotonic() + 120
        while not (run / "checkpoints").is_dir():
            assert time.monotonic() < deadline and os.waitpid(pid, os.WNOHANG) == (0, 0)
            time.sleep(0.05)
        second = [subprocess.Popen([sys.executable, "train.py", *args, "--out", str(run), "--no-progress"], cwd=ROOT,
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                  for args in (["--resume"], ["--overwrite", "--config", str(config)])]
        for proc in second:
            _, err = proc.communicate(timeout=300)
            assert is_one_line_refusal(proc.returncode, err), err
            assert f"is in use by process {pid}" in err.splitlines()[-1]
    finally:
        os.kill(pid, signal.SIGTERM)
        code = wait(pid)
    assert code == 130, (tmp_path / "first.err").read_text()
    assert json.loads((run / "status.json").read_text())["status"] == "interrupted"
    assert not (run / ".lock").exists()


def test_overwrite_only_clears_a_run_folder(tmp_path, imported):
    from agents.training.train import prepare_folder, writing

    precious = tmp_path / "precious"
    (precious / ".git").mkdir(parents=True)
    (precious / "status.json").write_text('{"status": "complete"}')
    with pytest.raises(ValueError, match="not a run folder"):
        with writing(precious, overwrite=True):
            pass
    assert (precious / ".git").is_dir()
    link = tmp_path / "link"
    link.symlink_to(precious)
    with pytest.raises(ValueError, match="symbolic link"):
        with writing(link, overwrite=True):
            pass
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    (run / "status.json").write_text('{"status": "running"}')
    (run / ".policy.json.abc.tmp.json").write_text("a write cut short")
    prepare_folder(run, overwrite=True)
    assert not list(run.iterdir())


def test_resume_skips_a_cut_checkpoint(tmp_path, imported):
    """A run killed after its newest checkpoint was cut (optimizer.pt half written) resumes from the older one,
    with a note, and its learning curve stays strictly increasing."""
    config = tiny_config(tmp_path)
    run = tmp_path / "run"
    code, err = run_train(["--config", str(config), "--out", str(run)], tmp_path / "first")
    assert code == 0, err
    (run / "status.json").write_text(json.dumps({"status": "running", "timesteps": 128, "total_timesteps": 128}))
    newest = run / "checkpoints" / "000000128"
    cut = newest / "optimizer.pt"
    cut.write_bytes(cut.read_bytes()[: cut.stat().st_size // 2])
    (newest / "policy.safetensors").write_bytes(b"")
    code, err = run_train(["--resume", "--out", str(run)], tmp_path / "resume")
    assert code == 0, err
    assert f"skipping {newest}" in err
    assert json.loads((run / "status.json").read_text())["timesteps"] == 128
    assert curve_steps(run) == [32, 64, 96, 128]


def test_the_checkpoint_bound_holds_what_a_checkpoint_writes(tmp_path, imported):
    """The bytes :mod:`agents.runs.budget` counts per checkpoint bound those a checkpoint of the default network
    takes (after an update: Adam's moments written), and not by more than a third."""
    from agents.runs import budget
    from agents.runs.config import TrainConfig
    from agents.runs.run_folder import load_run

    config = tiny_config(tmp_path, net_arch=[64, 64])
    run = tmp_path / "run"
    code, err = run_train(["--config", str(config), "--out", str(run), "--timesteps", "64"], tmp_path / "first")
    assert code == 0, err
    written = sum(p.stat().st_size for p in (run / "checkpoints" / "000000064").iterdir())
    policy = load_run(run).policy
    n_obs = policy.observation_space.shape[0]
    parameters = sum(p.numel() for p in policy.parameters())
    assert parameters == budget.policy_parameters(TrainConfig.from_yaml(config), policy.observation_space,
                                                  policy.action_space)
    bound = budget.checkpoint_bytes(parameters, n_obs)
    assert written <= bound <= 4 / 3 * written, (written, bound)
    assert budget.checkpoints(64, TrainConfig.from_yaml(config).checkpoint_freq_steps, 2) == 2


@pytest.mark.parametrize(("workers", "group"), [("1", False), ("2", False), ("2", True)])
def test_ctrl_c_ends_a_comparison_in_one_line_and_writes_nothing(tmp_path, workers, group):
    """SIGINT to the command, or as a terminal's Ctrl-C to its whole process group (its worker processes too)."""
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "evaluate.py", "compare", "--condition", "35/1.2/8", "--sea-time", "600",
                             "--workers", workers, "--out", str(out)], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))  # even if this ignores it
    assert proc.stdout is not None
    line = proc.stdout.readline()  # the first progress line: the comparison is under way
    assert line.startswith("compare"), (line, proc.communicate())
    if group:
        os.killpg(proc.pid, signal.SIGINT)
    else:
        proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130 and "Traceback" not in err, err
    assert err.strip().splitlines()[-1] == f"interrupted during the comparison: nothing written to {out}"
    assert not out.exists()


# -- a full disk -----------------------------------------------------------------------------------------------


def can_mount_tmpfs() -> bool:
    if shutil.which("unshare") is None or sys.platform != "linux":
        return False
    probe = subprocess.run(["unshare", "-rm", "sh", "-c", "mount -t tmpfs -o size=64k tmpfs /mnt 2>/dev/null ||"
                            " mount -t tmpfs -o size=64k tmpfs /tmp"], capture_output=True)
    return probe.returncode == 0


def full_disk_driver(mount: Path, out: Path) -> None:
    """In a mount namespace of its own: a small tmpfs at ``mount``; a run into it, its disk filled once its
    first checkpoint is written; the run folder copied to ``out/after_full``; the filler removed and the run
    resumed; the folder copied to ``out/after_resume``; each command's exit status and stderr in
    ``out/result.json``."""
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=8m", "tmpfs", str(mount)], check=True)
    config = tiny_config(out)
    run = mount / "run"
    pid = fork_train(["--config", str(config), "--out", str(run), "--timesteps", str(LONG)], out / "first")
    while not (run / "checkpoints" / "000000032").is_dir() and os.waitpid(pid, os.WNOHANG) == (0, 0):
        time.sleep(0.01)
    with open(mount / "filler", "wb") as f:  # every byte left
        try:
            while True:
                f.write(b"\0" * 65536)
        except OSError:
            pass
    first = wait(pid)
    shutil.copytree(run, out / "after_full", symlinks=True)
    (mount / "filler").unlink()
    last = max(int(p.name) for p in (run / "checkpoints").glob("[0-9]" * 9))
    resumed, err = run_train(["--resume", "--out", str(run), "--timesteps", str(last + 64)], out / "resume")
    shutil.copytree(run, out / "after_resume", symlinks=True)
    result = {"first": first, "first_err": (out / "first.err").read_text(), "resume": resumed, "resume_err": err,
              "last": last}
    (out / "result.json").write_text(json.dumps(result))


@pytest.mark.skipif(not can_mount_tmpfs(), reason="no tmpfs mountable without root (unshare -rm)")
def test_a_full_disk_is_reported_and_the_last_checkpoint_resumes(tmp_path):
    mount = tmp_path / "mnt"
    mount.mkdir()
    driver = subprocess.run(["unshare", "-rm", sys.executable, __file__, "full-disk", str(mount), str(tmp_path)],
                            cwd=ROOT, capture_output=True, text=True, timeout=600,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert driver.returncode == 0, driver.stderr
    result = json.loads((tmp_path / "result.json").read_text())
    assert is_one_line_refusal(result["first"], result["first_err"]), result["first_err"]
    message = result["first_err"].strip().splitlines()[-1]
    assert "no space left on device: " + str(mount / "run") in message, message
    from agents.training.train import unreadable_save

    checkpoints = sorted((tmp_path / "after_full" / "checkpoints").iterdir())
    assert [p.name for p in checkpoints if p.name.startswith(".")] == []  # no half-written checkpoint
    assert unreadable_save(checkpoints[-1]) is None and int(checkpoints[-1].name) == result["last"]
    assert result["resume"] == 0, result["resume_err"]
    status = json.loads((tmp_path / "after_resume" / "status.json").read_text())
    assert status["status"] == "complete" and status["timesteps"] == result["last"] + 64
    steps = curve_steps(tmp_path / "after_resume")
    assert steps == sorted(set(steps)) and steps[-1] == result["last"] + 64


if __name__ == "__main__":
    if sys.argv[1:2] == ["full-disk"]:
        full_disk_driver(Path(sys.argv[2]), Path(sys.argv[3]))
