"""Progress lines a log can read: training, the comparison and the imitation print them when stdout is not a
terminal, and the lines change nothing the training computes."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents.controllers.controller import Passive
from agents.controllers.lqr import LQR
from agents.evaluation.comparison import compare
from agents.evaluation.rollouts import parse_condition
from agents.runs.config import DEFAULT_CONFIG, TrainConfig
from agents.training.imitation import imitate

ROOT = Path(__file__).resolve().parents[2]
STEPS, EVAL_STEPS = 1024, 256
LINE = re.compile(r"(\w+): ([\d,]+)/([\d,]+) (\w+) \(\d+%\), [\d.,]+ \4/s, elapsed \d+:\d\d, "
                  r"remaining (~\d+:\d\d|0:00|unknown)(, .*)?$")


def progress_lines(text: str) -> list[tuple[str, int, int, str]]:
    """(label, done, total, note) of each progress line of ``text``."""
    found = [LINE.match(line) for line in text.splitlines()]
    return [(m[1], int(m[2].replace(",", "")), int(m[3].replace(",", "")), (m[6] or "")[2:]) for m in found if m]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """The same STEPS-step run (2 envs, an evaluation every EVAL_STEPS) with progress lines and without."""
    tmp = tmp_path_factory.mktemp("progress")
    config = yaml.safe_load(DEFAULT_CONFIG.read_text())
    config.update(env_kwargs={**config["env_kwargs"], "max_duration_seconds": 5.0}, n_steps=128, batch_size=128,
                  n_epochs=1, eval_freq_steps=EVAL_STEPS, n_eval_episodes=1, checkpoint_freq_steps=10**6)
    (tmp / "tiny.yaml").write_text(yaml.safe_dump(config))
    runs = {}
    for name, extra in (("lines", []), ("quiet", ["--no-progress"])):
        done = subprocess.run([sys.executable, "train.py", "--config", str(tmp / "tiny.yaml"), "--timesteps",
                               str(STEPS), "--n-envs", "2", "--compare-seconds", "0", "--out", str(tmp / name), *extra],
                              cwd=ROOT, check=True, capture_output=True, text=True, timeout=600)  # stdout: a pipe
        runs[name] = (tmp / name, done.stdout)
    return runs


def test_training_logs_a_line_at_each_tenth(trained):
    lines = progress_lines(trained["lines"][1])
    assert {(label, total) for label, _, total, _ in lines} == {("train", STEPS)}
    done = [d for _, d, _, _ in lines]
    for k in range(1, 11):  # the first vector step (2 transitions) at or past each tenth
        tenth = -(-k * STEPS // 10)
        assert any(tenth <= d < tenth + 2 for d in done), (k, done)
    assert done == sorted(done) and done[-1] == STEPS
    notes = {d: note for _, d, _, note in lines}
    cost = notes[STEPS].split()[2]
    assert notes[done[0]] == "" and notes[STEPS] == f"held-out cost {cost} (at {STEPS:,} steps)"
    assert float(cost.removesuffix("/step")) > 0
    assert all(note.startswith("held-out cost") for d, note in notes.items() if d >= EVAL_STEPS)
    assert progress_lines(trained["quiet"][1]) == []


def test_progress_lines_change_nothing_the_training_computes(trained):
    for name in ("policy.safetensors", "vecnormalize.json"):
        assert (trained["lines"][0] / name).read_bytes() == (trained["quiet"][0] / name).read_bytes(), name
    with np.load(trained["lines"][0] / "evaluations.npz") as a, np.load(trained["quiet"][0] / "evaluations.npz") as b:
        assert a.files == b.files
        for key in a.files:  # all but the wall-clock seconds of each evaluation
            if key != "train_seconds":
                assert a[key].tobytes() == b[key].tobytes(), key


def test_the_comparison_logs_each_controller(capsys):
    comp = compare([Passive(), LQR()], [parse_condition("35/1.2/8", 1)], sea_time_s=4, progress=True)
    lines = progress_lines(capsys.readouterr().out)
    assert [(label, d, total, note) for label, d, total, note in lines] == [
        ("compare", 1, 2, "row 1 passive"), ("compare", 2, 2, "row 1 lqr")]
    compare([Passive(), LQR()], [parse_condition("35/1.2/8", 1)], sea_time_s=4)
    assert capsys.readouterr().out == "" and comp.seeds == [1_000_000]


def test_the_imitation_logs_each_round(tmp_path, capsys):
    data = yaml.safe_load(DEFAULT_CONFIG.read_text())
    data.update(env_kwargs={**data["env_kwargs"], "max_duration_seconds": 2.0}, n_envs=2, n_steps=64, batch_size=64)
    imitate(TrainConfig.from_mapping(data, "tiny"), 0, tmp_path / "run", rounds=2, episodes=3, epochs=1)
    lines = progress_lines(capsys.readouterr().out)
    fitted = [(d, note.split(":")[0]) for _, d, _, note in lines if "fitted" in note]
    assert fitted == [(3, "round 1/2 fitted"), (6, "round 2/2 fitted")]
    assert {(label, total) for label, _, total, _ in lines} == {("imitation", 6)}
