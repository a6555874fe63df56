"""Optional dependencies: which ``pip install "aalc-gym[EXTRA]"`` brings a missing module.

The core install (numpy, scipy, gymnasium) runs the environment; training, plots, sweeps, rl-zoo3, the
statistics and the JAX backend of the env are extras (``pyproject.toml``). :func:`hint` turns the
``ModuleNotFoundError`` of a missing extra into a one-line message naming it.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

EXTRA_OF_MODULE = {
    "stable_baselines3": "train",
    "sb3_contrib": "train",
    "torch": "train",
    "safetensors": "train",
    "threadpoolctl": "train",
    "yaml": "train",
    "tqdm": "train",
    "rich": "train",
    "matplotlib": "plots",
    "PIL": "plots",
    "ray": "sweep",
    "rl_zoo3": "zoo",
    "tensorboard": "tensorboard",
    "rliable": "benchmark",
    "optuna": "tune",
    "jax": "jax",
}
"""Top-level module -> the extra that installs it."""


def message(err: ModuleNotFoundError) -> str | None:
    """The one-line install hint for ``err``, or None if the module is not one of an extra."""
    module = (err.name or "").split(".")[0]
    extra = EXTRA_OF_MODULE.get(module)
    if extra is None:
        return None
    return f'{module} is not installed; it comes with the {extra} extra: pip install "aalc-gym[{extra}]"'


@contextmanager
def hint(exit: bool = False) -> Iterator[None]:
    """Re-raise a missing extra's ``ModuleNotFoundError`` with :func:`message`; with ``exit=True`` (command
    lines) as ``SystemExit``, so the user sees that one line instead of a traceback."""
    try:
        yield
    except ModuleNotFoundError as err:
        text = message(err)
        if text is None:
            raise
        if exit:
            raise SystemExit(text) from None
        raise ModuleNotFoundError(text, name=err.name) from None
