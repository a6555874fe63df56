"""The installed commands work outside a clone: a wheel built from the sources, installed into a folder of its own,
runs ``aalc-gym`` from an empty folder with the repository off the path (the shipped policies, the default
training configuration and the package's data found in the installed package); and installed alone into a fresh
virtual environment (``pip install`` of the wheel with its dependencies numpy, scipy and gymnasium: the light
install), it runs the env and every command's help, and with the plots extra ``passive``."""

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ("pyproject.toml", "README.md", "LICENSE", "aalc_gym", "agents")
"""What the wheel is built from (a copy, so that the build leaves nothing in the clone)."""

pytestmark = pytest.mark.slow


PIP = [sys.executable, "-m", "pip", "--disable-pip-version-check", "--no-input"]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel built from a copy of the sources."""
    if not all(importlib.util.find_spec(name) for name in ("pip", "setuptools")):
        pytest.skip("building the wheel needs pip and setuptools")
    tmp = tmp_path_factory.mktemp("wheel")
    (tmp / "src").mkdir()
    for name in SOURCES:
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, tmp / "src" / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(source, tmp / "src" / name)
    subprocess.run([*PIP, "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-q", "-w", str(tmp / "dist"),
                    str(tmp / "src")], check=True, capture_output=True, text=True, timeout=300)
    (built,) = (tmp / "dist").glob("aalc_gym-*.whl")
    return built


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory) -> dict:
    """The wheel installed into ``site``: the environment to run it in, its console script and an empty folder."""
    tmp = tmp_path_factory.mktemp("installed")
    subprocess.run([*PIP, "install", "--no-deps", "--no-index", "-q", "--target", str(tmp / "site"), str(wheel)],
                   check=True, capture_output=True, text=True, timeout=300)
    dependencies = sorted({sysconfig.get_paths()[key] for key in ("purelib", "platlib")})  # this env's packages
    env = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
    env["PYTHONPATH"] = os.pathsep.join([str(tmp / "site"), *dependencies])
    (tmp / "empty").mkdir()
    return {"env": env, "site": tmp / "site", "script": str(tmp / "site" / "bin" / "aalc-gym"), "cwd": tmp / "empty"}


def run(installed: dict, *command: str) -> subprocess.CompletedProcess:
    return subprocess.run(command, cwd=installed["cwd"], env=installed["env"], capture_output=True, text=True,
                          timeout=600)


def test_the_packages_come_from_the_install(installed):
    found = run(installed, sys.executable, "-c",
                "import json, aalc_gym, agents, agents.runs.config, agents.controllers.policy as p; "
                "print(json.dumps([aalc_gym.__file__, agents.__file__, str(agents.runs.config.DEFAULT_CONFIG), "
                "str(p.PRETRAINED_DIR)]))")
    assert found.returncode == 0, found.stderr
    site = installed["site"].resolve()
    for path in json.loads(found.stdout):
        assert Path(path).resolve().is_relative_to(site), path
    assert not any(installed["cwd"].iterdir())


@pytest.mark.parametrize(("command", "usage", "options"), [
    (["aalc-gym", "--help"], "usage: aalc-gym", ["demo", "passive", "compare", "train"]),
    (["aalc-gym", "train", "--help"], "usage: aalc-gym train", ["--timesteps", "--config", "--seeds", "--no-progress"]),
    (["-m", "aalc_gym", "compare", "--help"], "usage: python -m aalc_gym compare", ["--run", "--sea-time", "--algo"]),
    (["-m", "aalc_gym", "passive", "--help"], "usage: python -m aalc_gym passive", ["--out"]),
])
def test_help(installed, command, usage, options):
    program = [installed["script"]] if command[0] == "aalc-gym" else [sys.executable]
    result = run(installed, *program, *command[1:] if command[0] == "aalc-gym" else command)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith(usage)
    for option in options:
        assert option in result.stdout, option


def test_compare_and_train_from_an_empty_folder(installed):
    compared = run(installed, installed["script"], "compare", "--sea-time", "2", "--out", "x")
    assert compared.returncode == 0, compared.stderr
    table = (installed["cwd"] / "x" / "comparison.md").read_text()
    assert "| ppo |" in table and "| imitation_ppo |" in table  # the shipped policies
    trained = run(installed, sys.executable, "-m", "aalc_gym", "train", "--timesteps", "512", "--n-envs", "4",
                  "--compare-seconds", "0", "--no-progress", "--out", "y")
    assert trained.returncode == 0, trained.stderr
    status = json.loads((installed["cwd"] / "y" / "status.json").read_text())
    assert status["status"] == "complete" and status["timesteps"] >= 512
    assert (installed["cwd"] / "y" / "policy.safetensors").stat().st_size > 0
    assert sorted(p.name for p in installed["cwd"].iterdir()) == ["x", "y"]  # the default paths: under the cwd


LIGHT_ENV = """
import gymnasium as gym
import numpy as np
import aalc_gym
env = gym.make("aalc_gym/JeffBValveRandom-v1")
env.reset(seed=0)
_, reward, *_ = env.step(np.ones(env.action_space.shape, np.float32))
print(np.isfinite(reward), sorted(name for name in __import__("sys").modules if name.split(".")[0] in
                                  ("agents", "yaml", "matplotlib", "torch")))
"""


def test_the_light_install_runs_the_env_and_every_help(wheel, tmp_path):
    """A fresh venv, ``pip install`` of the wheel alone (its dependencies from the configured index), then the
    plots extra's packages: the env and each command's help need no extra; ``passive`` the plots extra only."""
    subprocess.run([sys.executable, "-m", "venv", str(tmp_path / "venv")], check=True, capture_output=True,
                   timeout=300)
    python = str(tmp_path / "venv" / "bin" / "python")
    pip = [python, "-m", "pip", "--disable-pip-version-check", "--no-input", "install", "-q"]
    subprocess.run([*pip, str(wheel)], check=True, capture_output=True, text=True, timeout=600)
    env = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
    (tmp_path / "empty").mkdir()

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([python, *args], cwd=tmp_path / "empty", env=env, capture_output=True, text=True,
                              timeout=600)

    listed = run("-m", "pip", "list", "--format", "json")
    names = {p["name"].lower().replace("_", "-") for p in json.loads(listed.stdout)}
    assert {"aalc-gym", "gymnasium", "numpy", "scipy"} <= names
    assert not names & {"pyyaml", "matplotlib", "pillow", "torch", "threadpoolctl", "stable-baselines3"}, names
    ran = run("-c", LIGHT_ENV)
    assert ran.returncode == 0 and ran.stdout.strip() == "True []", ran.stderr
    for command in ([], ["demo"], ["passive"], ["compare"], ["train"]):
        helped = run("-m", "aalc_gym", *command, "--help")
        assert helped.returncode == 0, helped.stderr
        assert helped.stdout.startswith(" ".join(["usage: python -m aalc_gym", *command])), helped.stdout
    missing = run("-m", "aalc_gym", "passive", "--out", "out")
    assert missing.returncode == 1 and missing.stderr.strip().endswith('pip install "aalc-gym[plots]"')
    subprocess.run([*pip, f"{wheel}[plots]"], check=True, capture_output=True, text=True, timeout=600)
    passive = run("-m", "aalc_gym", "passive", "--out", "out")
    assert passive.returncode == 0, passive.stderr
    assert (tmp_path / "empty" / "out" / "table2.md").is_file()
