"""The core install: the environment runs without any extra, and a missing extra names itself."""

import subprocess
import sys
from pathlib import Path

import pytest

from aalc_gym import extras

ROOT = Path(__file__).resolve().parents[2]

BLOCK_EXTRAS = f"""
import sys
for name in {sorted(extras.EXTRA_OF_MODULE)!r}:
    sys.modules[name] = None  # as if not installed: importing it raises ModuleNotFoundError
"""


def run_without_extras(code: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", BLOCK_EXTRAS + code, *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


def test_env_runs_without_extras():
    result = run_without_extras("""
import gymnasium as gym
import numpy as np
import aalc_gym
env = gym.make("aalc_gym/JeffB-v1", render_mode="rgb_array")
env.reset(seed=0)
env.step(np.zeros(env.action_space.shape, np.float32))
frame = env.render()
envs = gym.make_vec("aalc_gym/JeffBRandom-v1", num_envs=3, vectorization_mode="vector_entry_point")
envs.reset(seed=0)
envs.step(np.zeros(envs.action_space.shape, np.float32))
print(frame.shape, [name for name, module in sys.modules.items() if module is not None
                    and name.split(".")[0] in ("torch", "matplotlib", "stable_baselines3", "PIL")])
""")
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "(320, 640, 3) []"


@pytest.mark.parametrize("argv", [["train.py", "--timesteps", "8", "--out", "{tmp}"], ["evaluate.py", "passive"],
                                  ["-m", "aalc_gym", "demo"]])
def test_a_missing_extra_is_one_line_naming_it(argv, tmp_path):
    """(Each command's help needs no extra: tests/integration/test_wheel.py runs them on the light install.)"""
    argv = [a.format(tmp=tmp_path / "run") for a in argv]
    run = "runpy.run_module(argv[1], run_name='__main__')" if argv[0] == "-m" else \
        "runpy.run_path(argv[0], run_name='__main__')"
    code = f"import runpy\nargv = {argv!r}\nsys.argv = argv[1:] if argv[0] == '-m' else argv\n{run}\n"
    result = run_without_extras(code)
    assert result.returncode == 1
    line = result.stderr.strip()
    assert "\n" not in line and 'pip install "aalc-gym[' in line, result.stderr
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("command", [[], ["demo"], ["passive"], ["compare"], ["train"]])
def test_every_help_needs_no_extra(command):
    code = (f"import runpy\nsys.argv = ['python', *{command!r}, '--help']\n"
            "runpy.run_module('aalc_gym', run_name='__main__')\n")
    result = run_without_extras(code)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith(" ".join(["usage: python -m aalc_gym", *command]))


def test_message_names_the_extra():
    err = ModuleNotFoundError("No module named 'ray'", name="ray")
    assert extras.message(err) == 'ray is not installed; it comes with the sweep extra: pip install "aalc-gym[sweep]"'
    assert extras.message(ModuleNotFoundError("x", name="nonexistent_module")) is None
    with pytest.raises(SystemExit, match=r"aalc-gym\[train\]"), extras.hint(exit=True):
        raise ModuleNotFoundError("No module named 'torch'", name="torch")
    with pytest.raises(ModuleNotFoundError, match="nonexistent"), extras.hint(exit=True):
        raise ModuleNotFoundError("No module named 'nonexistent'", name="nonexistent")
