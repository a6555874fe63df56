"""python -m aalc_gym: the sub-commands and the one-minute demo."""

import subprocess
import sys
from pathlib import Path

from PIL import Image

ROOT = Path(__file__).resolve().parents[2]


def aalc_gym(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aalc_gym", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)


def test_help_lists_the_sub_commands():
    result = aalc_gym("--help")
    assert result.returncode == 0
    for command in ("demo", "passive", "compare", "train"):
        assert command in result.stdout


def test_train_and_compare_are_the_scripts_commands():
    train = aalc_gym("train", "--help")
    assert train.returncode == 0 and train.stdout.startswith("usage: python -m aalc_gym train")
    assert "--seeds" in train.stdout and "--ray-address" in train.stdout
    compare = aalc_gym("compare", "--help")
    assert compare.returncode == 0 and "--algo" in compare.stdout
    script = subprocess.run([sys.executable, "train.py", "--help"], cwd=ROOT, capture_output=True, text=True)
    assert script.stdout.split("\n\n", 1)[1] == train.stdout.split("\n\n", 1)[1]  # the same options and help


def test_demo_writes_a_table_and_an_animation(tmp_path):
    result = aalc_gym("demo", "--seconds", "2", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    table = (tmp_path / "demo.md").read_text()
    assert "| passive |" in table and "| ppo |" in table and table in result.stdout
    gif = Image.open(tmp_path / "demo.gif")
    assert gif.size == (640, 640) and gif.n_frames == 10  # 40 steps, a frame every 4
    assert gif.info["duration"] == 200  # 4 steps of 0.05 s: sea-time speed
