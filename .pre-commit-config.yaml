# pre-commit install  (pip install ".[dev]"): the checks of the test command, before each commit.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: ruff check --fix
        language: system
        types: [python]
      - id: mypy
        name: mypy (aalc_gym, agents)
        entry: mypy
        language: system
        types: [python]
        pass_filenames: false
