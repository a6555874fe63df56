"""Shared test configuration.

The tests are arranged by level, and each test is marked with its folder's level so that one level can run
alone (``pytest -m unit``):

- ``unit/``: one module of the physics core or one declared interface, against closed forms and its own
  contracts (milliseconds to seconds);
- ``integration/``: the env, the vector env, the agents, the command-line tools and the run folders working
  together, including the validation triangle (time domain against frequency domain) and the bad-input suite;
- ``acceptance/``: what the package claims against the paper: Table 2 within its stated accuracy, the
  paper's statements about the craft (in the frequency domain and through the env), the passive report.
"""

from __future__ import annotations

from pathlib import Path

import pytest

LEVELS = ("unit", "integration", "acceptance")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        level = Path(item.fspath).parent.name
        if level in LEVELS:
            item.add_marker(getattr(pytest.mark, level))

