"""A policy's classes, constructor arguments and spaces as JSON (``policy.json`` of a run folder), checked as
they are read: only library classes of the right kind, bounded sizes, finite numbers."""

from __future__ import annotations

import importlib
import math
from pathlib import Path
from typing import Any, TypeGuard

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy

from aalc_gym.validation import show

MAX_DIGITS = 20
"""Most digits of an integer in a JSON file of a run folder (an int64 has 19)."""
MAX_SPACE_SIZE = 65_536
"""Largest number of elements of an observation or action space."""
MAX_PARAMETERS = 50_000_000
"""Bound on the parameters a ``policy.json`` may ask to build (200 MB in float32), all networks counted."""
MAX_LAYERS = 16
"""Most entries of a list in ``policy_kwargs`` (the layers of a ``net_arch``), as a training config allows."""
MAX_NETWORKS = 10
"""Most copies of a network (``n_critics``) or stacked layers (``n_lstm_layers``) a ``policy.json`` may ask for:
with :data:`MAX_LAYERS`, a bound on the modules, hence on the time, of counting the parameters."""

STEP_KWARGS = ("renorm_warmup_steps",)
"""Policy arguments that count training steps, not sizes (CrossQ's batch renormalisation warm-up): not bounded by
:data:`MAX_SPACE_SIZE`."""

ALGORITHM_PACKAGES = ("stable_baselines3", "sb3_contrib")
CLASS_PACKAGES = ("stable_baselines3.", "sb3_contrib.", "torch.nn.modules.", "torch.optim.")


def constructor_parameters(policy: BasePolicy) -> dict[str, Any]:
    """The arguments that rebuild ``policy``: SB3's record of them and, for sb3-contrib's LSTM policies (which
    leave them out of it), the LSTM's."""
    kwargs = policy._get_constructor_parameters()
    lstm = getattr(policy, "lstm_actor", None)
    if isinstance(lstm, torch.nn.LSTM):
        kwargs.update(lstm_hidden_size=lstm.hidden_size, n_lstm_layers=lstm.num_layers,
                      shared_lstm=policy.shared_lstm, enable_critic_lstm=policy.enable_critic_lstm,
                      lstm_kwargs=policy.lstm_kwargs)
    return kwargs


def algorithm_class(name: Any, source: Path | str):
    """The SB3 or sb3-contrib algorithm class called ``name`` (e.g. ``"PPO"``, ``"RecurrentPPO"``)."""
    from stable_baselines3.common.base_class import BaseAlgorithm

    for package in ALGORITHM_PACKAGES:
        try:
            module = importlib.import_module(package)
        except ImportError:
            continue
        cls = getattr(module, name, None) if isinstance(name, str) and name in getattr(module, "__all__", ()) \
            else None
        if isinstance(cls, type) and issubclass(cls, BaseAlgorithm):
            return cls
    raise ValueError(f"{source}: unknown algorithm {show(name)}; valid: the algorithms of stable-baselines3 and "
                     f"sb3-contrib (e.g. PPO, SAC, TD3, RecurrentPPO)")


def _class_name(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def _resolve_class(name: Any, base: tuple[type, ...]) -> type:
    """The class at the dotted ``name``: only in :data:`CLASS_PACKAGES`, only a subclass of ``base``."""
    if not (isinstance(name, str) and name.startswith(CLASS_PACKAGES) and "." in name):
        raise ValueError(f"class {show(name, 100)} is not allowed (only classes of {', '.join(CLASS_PACKAGES)})")
    module_name, _, attr = name.rpartition(".")
    try:
        cls = getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError, ValueError):
        raise ValueError(f"no class {show(name, 100)}") from None
    if not (isinstance(cls, type) and issubclass(cls, base)):
        raise ValueError(f"{name} is not a {' or '.join(b.__name__ for b in base)}")
    return cls


def _encode(value: Any) -> Any:
    if isinstance(value, type):
        return {"class": _class_name(value)}
    if isinstance(value, dict):
        return {str(k): _encode(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_encode(v) for v in value]
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise ValueError(f"policy argument {value!r} cannot be stored in a run folder (not a number, string, list, "
                     f"mapping or class)")


def _decode(value: Any) -> Any:
    if isinstance(value, dict):
        if set(value) == {"class"}:
            return _resolve_class(value["class"], (torch.nn.Module, torch.optim.Optimizer))
        return {k: _decode(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_decode(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"policy argument {value!r} is not finite")
    return value


def _encode_space(space: spaces.Space) -> dict[str, Any]:
    if isinstance(space, spaces.Box):
        return {"type": "Box", "low": space.low.tolist(), "high": space.high.tolist(), "shape": list(space.shape),
                "dtype": str(space.dtype)}
    if isinstance(space, spaces.Discrete):
        return {"type": "Discrete", "n": int(space.n), "start": int(space.start)}
    raise ValueError(f"{type(space).__name__} spaces are not supported by the run folder format (Box, Discrete)")


def _decode_space(data: Any) -> spaces.Space:
    if not isinstance(data, dict) or data.get("type") not in ("Box", "Discrete"):
        raise ValueError(f"a space must be a Box or a Discrete, got {show(data, 100)}")
    if data["type"] == "Discrete":
        n, start = data.get("n"), data.get("start", 0)
        if not (_is_int(n) and 1 <= n <= MAX_SPACE_SIZE and _is_int(start) and abs(start) <= 2**31):
            raise ValueError(f"Discrete space needs 1 <= n <= {MAX_SPACE_SIZE} and |start| <= 2**31, got n "
                             f"{show(n)}, start {show(start)}")
        return spaces.Discrete(n, start=start)
    shape, dtype = data.get("shape"), data.get("dtype")
    if not (isinstance(shape, list) and all(_is_int(s) and s >= 1 for s in shape)
            and math.prod(shape) <= MAX_SPACE_SIZE):
        raise ValueError(f"Box shape must be a list of positive sizes of at most {MAX_SPACE_SIZE} elements, "
                         f"got {show(shape, 100)}")
    if dtype not in ("float32", "float64"):
        raise ValueError(f"Box dtype must be float32 or float64, got {show(dtype)}")
    low = np.array(data.get("low"), dtype=dtype)
    high = np.array(data.get("high"), dtype=dtype)
    if low.shape != tuple(shape) or high.shape != tuple(shape) or np.isnan(low).any() or not (low <= high).all():
        raise ValueError(f"Box bounds must be arrays of shape {shape} with low <= high")
    return spaces.Box(low, high, tuple(shape), dtype)


def _is_int(value: Any) -> TypeGuard[int]:
    return isinstance(value, int) and not isinstance(value, bool)


def _check_structure(kwargs: dict) -> None:
    """Refuse policy arguments that could not be counted quickly (:data:`MAX_LAYERS`, :data:`MAX_NETWORKS`) or
    hold absurd sizes; the count itself is the meta build's."""
    def items(value):
        if isinstance(value, dict):
            for k, v in value.items():
                if k not in STEP_KWARGS:
                    yield from items(v)
        elif isinstance(value, list):
            if len(value) > MAX_LAYERS:
                raise ValueError(f"policy arguments hold a list of {len(value)} entries, more than {MAX_LAYERS}")
            for v in value:
                yield from items(v)
        else:
            yield value

    if any(_is_int(n) and abs(n) > MAX_SPACE_SIZE for n in items(kwargs)):
        raise ValueError(f"policy arguments hold integers outside [-{MAX_SPACE_SIZE}, {MAX_SPACE_SIZE}]")
    for name in ("n_critics", "n_lstm_layers"):
        if name in kwargs and not (_is_int(kwargs[name]) and 1 <= kwargs[name] <= MAX_NETWORKS):
            raise ValueError(f"{name} must be an integer in [1, {MAX_NETWORKS}], got {show(kwargs[name])}")
    net_arch = kwargs.get("net_arch") or []
    for widths in net_arch.values() if isinstance(net_arch, dict) else [net_arch]:
        if not (isinstance(widths, list) and all(_is_int(w) and w >= 1 for w in widths)):
            raise ValueError(f"net_arch must be lists of positive layer widths, got {show(net_arch, 100)}")


def _finite(value: int | float) -> bool:
    return isinstance(value, int) and abs(value) < 2**1023 or isinstance(value, float) and math.isfinite(value)


def _finite_array(value: Any, name: str) -> np.ndarray:
    if not (isinstance(value, list) and 0 < len(value) <= MAX_SPACE_SIZE
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) and _finite(v) for v in value)):
        raise ValueError(f"{name} must be a list of at most {MAX_SPACE_SIZE} finite numbers")
    array = np.array(value, float)
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must be finite")
    return array
