"""The agents use only what the env declares to a controller (``control_model()``, ``state``, ``command``,
``time_s`` and the spaces; docs/architecture.md): their code reads no env settings, dynamics or private
attributes."""

import io
import re
import tokenize
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FORBIDDEN = re.compile(r"(?<!\bsolver)\.settings\b|\.dynamics\b|unwrapped\._")  # solver.settings: a QP solver's options


def code_only(path: Path) -> list[tuple[int, str]]:
    """The lines of ``path`` without their strings and comments (docstrings name modules such as
    ``aalc_gym.envs.settings``), as (line number, code)."""
    lines: dict[int, str] = {}
    for token in tokenize.generate_tokens(io.StringIO(path.read_text()).readline):
        if token.type not in (tokenize.STRING, tokenize.COMMENT):
            lines[token.start[0]] = lines.get(token.start[0], "") + token.string
    return sorted(lines.items())


def test_agents_read_no_settings_dynamics_or_private_env_attributes():
    found = [f"{path.relative_to(ROOT)}:{number}: {code}" for path in sorted((ROOT / "agents").rglob("*.py"))
             for number, code in code_only(path) if FORBIDDEN.search(code)]
    assert not found, "\n".join(found)


def test_the_check_finds_a_reading_of_the_settings(tmp_path):
    source = tmp_path / "reader.py"
    source.write_text('"""Reads aalc_gym.envs.settings."""\npenalty = env.unwrapped.settings.contact_penalty  # .x\n'
                      "record = env.unwrapped._stepper\n")
    assert [number for number, code in code_only(source) if FORBIDDEN.search(code)] == [2, 3]
