"""The run folder: a trained stable-baselines3 policy stored so that opening it never unpickles.

- ``policy.json``: the algorithm (``PPO``, ``SAC``, ``RecurrentPPO``, ...), the policy class, its constructor
  arguments and the observation and action spaces (JSON);
- ``policy.safetensors``: the policy's weights (safetensors: tensors only);
- ``vecnormalize.json``: the VecNormalize statistics (observation mean, variance and count, clips, epsilon,
  gamma, flags);
- ``status.json``: ``running``, ``interrupted``, ``checkpoint`` or ``complete``, and the steps done and asked for
  (a finished training also its seconds, load averages and CPU);
- ``config.yaml``: the training configuration (read with ``yaml.safe_load``);
- ``optimizer.pt``: the optimizers' state, read only to resume training (``torch.load(weights_only=True)``).

:func:`load_run` rebuilds the policy from ``policy.json``: classes are named there, and only library classes
(stable-baselines3, sb3-contrib, torch.nn, torch.optim) are accepted, each checked to be a policy, a network
module or an optimizer. Only regular files are read, each up to a bound of bytes (:mod:`agents.common.files`); the
policy's parameters are counted in full on torch's meta device (no memory) and bounded before it is built,
and its weights must have the dtype of the policy's own and be finite. Every file is written atomically.

**Trust boundary.** A folder of stable-baselines3's own format (``model.zip``, ``vecnormalize.pkl``, as
``model.save`` and rl-zoo3 write them: :mod:`agents.runs.run_layouts` finds them) is a pickle: loading it runs
whatever code the file carries. :func:`load_run` refuses such a folder with :class:`PickledRunError` unless
``trust_pickle=True``; only pass it for files whose source you trust. :func:`convert_pickled_run` turns a
trusted one into this format.
"""

from __future__ import annotations

import io
import json
import pickle
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from unittest import mock

import numpy as np
import safetensors
import safetensors.torch
import torch
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.vec_env import VecNormalize

from aalc_gym.validation import show

from ..common.files import atomic_path, check_regular, read_bytes, read_text, read_yaml, write_bytes, write_text
from .normalization import Normalization
from .policy_spec import (
    MAX_DIGITS,
    MAX_PARAMETERS,
    _check_structure,
    _class_name,
    _decode,
    _decode_space,
    _encode,
    _encode_space,
    _is_int,
    _resolve_class,
    algorithm_class,
    constructor_parameters,
)
from .sbx_models import is_sbx, torch_policy

POLICY_SPEC_FILE = "policy.json"
WEIGHTS_FILE = "policy.safetensors"
STATS_FILE = "vecnormalize.json"
STATUS_FILE = "status.json"
CONFIG_FILE = "config.yaml"
OPTIMIZER_FILE = "optimizer.pt"
IMITATION_FILE = "imitation.json"
"""Written by :mod:`agents.training.imitation`: the folder's policy was learned by imitation, not by its algorithm."""
SWEEP_RESULT_FILE = "sweep_result.json"
"""Written by a sweep (:mod:`agents.training.sweep`) into each of its trials' run folders."""
EVALUATIONS_FILE = "evaluations.npz"
"""The evaluations during training (EvalCallback's arrays, with the seconds of training at each)."""
CURVE_FILE = "learning_curve.csv"
CHECKPOINTS_DIR = "checkpoints"
"""The folder of a run's checkpoints, each a run folder named by its steps (nine digits)."""
PICKLED_MODEL_FILE = "model.zip"
PICKLED_STATS_FILE = "vecnormalize.pkl"

FORMAT = "aalc-gym run folder"
VERSION = 1
STATUSES = ("running", "interrupted", "checkpoint", "complete")

MAX_JSON_BYTES = 16 * 2**20
MAX_WEIGHTS_BYTES = 256 * 2**20
"""Largest weights file opened, bytes (a 64x64 MLP policy is 40 kB)."""
MAX_OPTIMIZER_BYTES = 3 * MAX_WEIGHTS_BYTES
"""Largest ``optimizer.pt`` opened, bytes (Adam keeps two moments per parameter)."""
MAX_EVALUATIONS_BYTES = 64 * 2**20
"""Largest ``evaluations.npz`` opened, bytes, its arrays uncompressed."""
MAX_PICKLED_BYTES = 4 * MAX_WEIGHTS_BYTES
"""Largest pickled model or statistics file opened (trusted folders only), bytes."""


class PickledRunError(ValueError):
    """A run folder that only a pickle can open, refused because it was not trusted."""


@dataclass
class Run:
    """A loaded run folder: ``policy`` (an SB3 ``BasePolicy`` on the CPU, in evaluation mode; ``predict``
    gives actions), its observation ``normalization`` (None if the policy takes raw observations), the
    ``status`` (None for a folder without ``status.json``) and the training ``config``."""

    path: Path
    algorithm: str
    policy: BasePolicy
    normalization: Normalization | None
    status: dict[str, Any] | None = None
    config: dict[str, Any] = field(default_factory=dict)

    @property
    def interrupted(self) -> bool:
        return self.status is not None and self.status.get("status") != "complete"


# -- saving ------------------------------------------------------------------------------------------------



def save_policy(folder: str | Path, algorithm: str, policy: BasePolicy, normalized: bool) -> None:
    """``policy.json`` and ``policy.safetensors`` of ``policy``, trained by ``algorithm`` (e.g. ``"PPO"``) on
    observations normalised by VecNormalize (``normalized``) or raw."""
    folder = Path(folder)
    kwargs = {k: v for k, v in constructor_parameters(policy).items()
              if k not in ("observation_space", "action_space", "lr_schedule")}
    spec = {"format": FORMAT, "version": VERSION, "algorithm": algorithm, "policy_class": _class_name(type(policy)),
            "policy_kwargs": _encode(kwargs), "observation_space": _encode_space(policy.observation_space),
            "action_space": _encode_space(policy.action_space), "normalized": bool(normalized)}
    with atomic_path(folder / WEIGHTS_FILE) as tmp:
        safetensors.torch.save_model(policy, str(tmp))
    write_json(folder / POLICY_SPEC_FILE, spec)


def save_normalization(folder: str | Path, stats: Normalization | VecNormalize) -> None:
    if isinstance(stats, VecNormalize):
        stats = Normalization.from_vecnormalize(stats)
    write_json(Path(folder) / STATS_FILE, stats.to_json())


def save_run(folder: str | Path, model, venv: VecNormalize | None, status: str, optimizer: bool = True,
             **status_fields) -> None:
    """The policy of ``model`` (an SB3 algorithm; an SBX one's as its torch policy, :mod:`agents.runs.sbx_models`), the
    statistics of ``venv``, the optimizer's state (to resume; none for SBX) and ``status.json`` (written last: a
    folder marked ``status`` holds everything it says)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    jax = is_sbx(model)
    policy = torch_policy(model) if jax else model.policy
    save_policy(folder, type(model).__name__, policy, normalized=venv is not None and venv.norm_obs)
    if venv is not None:
        save_normalization(folder, venv)
    if optimizer and not jax:  # in memory: torch reports a failed write as "unexpected pos", not as a full disk
        buffer = io.BytesIO()
        torch.save({name: opt.state_dict() for name, opt in optimizers(model.policy).items()}, buffer)
        write_bytes(folder / OPTIMIZER_FILE, buffer.getvalue())
    write_status(folder, status, timesteps=int(model.num_timesteps), **status_fields)


def write_status(folder: str | Path, status: str, **fields) -> None:
    if status not in STATUSES:
        raise ValueError(f"unknown status {status!r}; valid: {', '.join(STATUSES)}")
    write_json(Path(folder) / STATUS_FILE, {"status": status, **fields})


def write_json(path: Path, data: Any) -> None:
    write_text(path, json.dumps(data, indent=1) + "\n")


# -- loading -----------------------------------------------------------------------------------------------


def load_run(folder: str | Path, trust_pickle: bool = False, algorithm: str | None = None) -> Run:
    """Open the run folder ``folder`` (see the module docstring). A folder of pickles (SB3's ``model.zip``
    and ``vecnormalize.pkl``, in ``train.py``'s old layout or rl-zoo3's: :mod:`agents.runs.run_layouts`) opens
    only with ``trust_pickle=True``; ``algorithm`` (e.g. ``"ppo"``, ``"sac"``) overrides the one it records."""
    from . import run_layouts

    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"no run folder at {folder}")
    status = read_status(folder)
    config = read_config(folder)
    if (folder / POLICY_SPEC_FILE).exists() or (folder / WEIGHTS_FILE).exists():
        name, policy, normalized = load_policy(folder)
        if algorithm is not None and run_layouts.algo_class(algorithm).__name__ != name:
            raise ValueError(f"{folder} holds a {name} policy, not {algorithm}")
        stats_path = folder / STATS_FILE
        stats = load_normalization(stats_path) if normalized or stats_path.exists() else None
        if stats is not None and stats.norm_obs != normalized:
            raise ValueError(f"{folder}: {POLICY_SPEC_FILE} says the policy takes "
                             f"{'normalised' if normalized else 'raw'} observations, {STATS_FILE} says norm_obs "
                             f"{str(stats.norm_obs).lower()}: the files contradict each other")
        return Run(folder, name, policy, stats if normalized else None, status, config)
    pickles = sorted(p.name for p in folder.iterdir() if p.suffix in (".zip", ".pkl"))
    pickles += sorted(f"{d.name}/" for d in folder.iterdir() if (d / "args.yml").is_file())  # rl-zoo3's layout
    if pickles:
        if not trust_pickle:
            raise PickledRunError(
                f"{folder} holds pickles ({', '.join(pickles)}), not a safe run folder: unpickling runs any code a "
                f"file carries, so it is refused. Only if you trust its source, open it with --trust-pickle "
                f"(trust_pickle=True), or convert it once with agents.runs.run_folder.convert_pickled_run")
        files = run_layouts.locate(folder, algorithm)
        run = load_pickled_run(files.model, files.stats, run_layouts.algo_class(files.algo).__name__)
        run.path, run.status, run.config = folder, status, config
        return run
    state = f" (status: {status['status']})" if status else ""
    raise FileNotFoundError(f"no policy in {folder}{state}: a run folder holds {POLICY_SPEC_FILE} and "
                            f"{WEIGHTS_FILE}; an unfinished run's checkpoints/ holds run folders too")


def load_policy(folder: Path) -> tuple[str, BasePolicy, bool]:
    """The algorithm's name, the policy rebuilt from ``policy.json`` with the weights of ``policy.safetensors``
    (on the CPU, evaluation mode), and whether ``policy.json`` says it takes normalised observations."""
    spec_path, weights_path = folder / POLICY_SPEC_FILE, folder / WEIGHTS_FILE
    spec = read_json(spec_path)
    expected = {"format", "version", "algorithm", "policy_class", "policy_kwargs", "observation_space",
                "action_space", "normalized"}
    if not isinstance(spec, dict) or not expected <= set(spec) or spec["format"] != FORMAT:
        raise ValueError(f"{spec_path} is not a run folder's policy spec (expected format {FORMAT!r} with "
                         f"{sorted(expected)})")
    if spec["version"] != VERSION:
        raise ValueError(f"{spec_path}: format version {show(spec['version'])}; this aalc-gym reads {VERSION}")
    algorithm = algorithm_class(spec["algorithm"], spec_path)
    if not isinstance(spec["normalized"], bool):
        raise ValueError(f"{spec_path}: normalized must be true or false, got {show(spec['normalized'])}")
    try:
        policy_cls = _resolve_class(spec["policy_class"], (BasePolicy,))
        policies = tuple(dict.fromkeys(algorithm.policy_aliases.values()))
        if policy_cls not in policies:
            raise ValueError(f"{spec['policy_class']} is not a policy of {algorithm.__name__} (its policies: "
                             f"{', '.join(_class_name(c) for c in policies)})")
        obs_space, action_space = _decode_space(spec["observation_space"]), _decode_space(spec["action_space"])
        kwargs = _decode(spec["policy_kwargs"])
        if not isinstance(kwargs, dict):
            raise ValueError("policy_kwargs must be a mapping")
        _check_structure(kwargs)
    except (ValueError, TypeError, KeyError, OverflowError, RecursionError) as err:
        raise ValueError(f"{spec_path}: {err}") from None
    build = lambda: _build(policy_cls, obs_space, action_space, kwargs, spec_path)  # noqa: E731
    n_parameters = meta_parameters(build)
    if n_parameters > MAX_PARAMETERS:
        raise ValueError(f"{spec_path}: its policy_kwargs (net_arch {show(kwargs.get('net_arch'), 60)}) build "
                         f"{n_parameters:.3g} parameters, more than the {MAX_PARAMETERS:.3g} a policy may have")
    if not weights_path.exists():
        raise FileNotFoundError(f"no weights at {weights_path}: {spec_path} needs them")
    weights = read_bytes(weights_path, MAX_WEIGHTS_BYTES)
    policy = build()
    _load_weights(policy, weights, weights_path, spec_path)
    policy.set_training_mode(False)
    return algorithm.__name__, policy, spec["normalized"]


def meta_parameters(build: Callable[[], torch.nn.Module]) -> int:
    """The parameters and buffers of the module ``build()`` returns, built on torch's meta device (no memory)."""
    with torch.device("meta"), mock.patch.object(torch.nn.Module, "to", lambda module, *args, **kw: module):
        # SB3 moves each sub-network .to(its device) as it builds it: a move kept on the meta device
        meta = build()
        return sum(t.numel() for t in (*meta.parameters(), *meta.buffers()))


def _build(policy_cls: type, obs_space: spaces.Space, action_space: spaces.Space, kwargs: dict,
           spec_path: Path) -> BasePolicy:
    try:
        return policy_cls(obs_space, action_space, lr_schedule=lambda _: 0.0, **kwargs)
    except Exception as err:  # noqa: BLE001  (any library error: the spec does not describe a policy)
        raise ValueError(f"{spec_path}: cannot build {_class_name(policy_cls)} from it "
                         f"({type(err).__name__}: {show(str(err).splitlines()[0] if str(err) else '', 200)})") \
            from None


def _load_weights(policy: BasePolicy, data: bytes, weights_path: Path, spec_path: Path) -> None:
    """Set ``policy``'s tensors to those of the safetensors bytes ``data``: every tensor of the policy (but one
    shared with a stored one, which safetensors stores once), of its dtype and shape, finite, nothing else."""
    try:
        tensors = safetensors.torch.load(data)
    except (safetensors.SafetensorError, RuntimeError, ValueError, OverflowError) as err:
        raise ValueError(f"{weights_path} is not a readable weights file for {spec_path} "
                         f"({type(err).__name__}: {show(str(err), 200)})") from None
    own = policy.state_dict()
    for name, tensor in tensors.items():
        if name in own and tensor.dtype != own[name].dtype:
            raise ValueError(f"{weights_path}: {show(name)} holds {tensor.dtype} values; the policy's are "
                             f"{own[name].dtype}")
        if tensor.is_floating_point() and not bool(torch.isfinite(tensor).all()):
            raise ValueError(f"{weights_path}: {show(name)} holds NaN or infinite weights")
    try:
        missing, unexpected = policy.load_state_dict(tensors, strict=False)
    except RuntimeError as err:  # shapes that do not fit
        raise ValueError(f"{weights_path} does not fit the policy of {spec_path}: "
                         f"{show(' '.join(str(err).split()), 300)}") from None
    stored = {own[name].untyped_storage().data_ptr() for name in tensors if name in own}
    missing = [name for name in missing if own[name].untyped_storage().data_ptr() not in stored]
    if missing or unexpected:
        raise ValueError(f"{weights_path} does not fit the policy of {spec_path}: missing "
                         f"{show(sorted(missing), 200)}, unexpected {show(sorted(unexpected), 200)}")


def load_normalization(path: Path) -> Normalization:
    if not path.exists():
        raise FileNotFoundError(f"no normalisation statistics at {path}: the policy was trained on normalised "
                                f"observations and cannot run without them")
    return Normalization.from_json(read_json(path), path)


def optimizers(policy: BasePolicy) -> dict[str, torch.optim.Optimizer]:
    """The optimizers of ``policy`` by module name ("" for the policy's own; SAC: "actor", "critic")."""
    return {name: m.optimizer for name, m in policy.named_modules()
            if isinstance(getattr(m, "optimizer", None), torch.optim.Optimizer)}


def restore_optimizers(policy: BasePolicy, folder: Path) -> None:
    """Load the optimizer states saved by :func:`save_run` (tensors and numbers only: ``weights_only``)."""
    path = Path(folder) / OPTIMIZER_FILE
    data = read_bytes(path, MAX_OPTIMIZER_BYTES)
    try:
        states = torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
        for name, opt in optimizers(policy).items():
            opt.load_state_dict(states[name])
    except pickle.UnpicklingError:  # torch's message advises unpickling it: never
        raise ValueError(f"{path} holds objects other than tensors and numbers: not an optimizer state, not "
                         f"read") from None
    except (RuntimeError, EOFError, KeyError, ValueError, TypeError, IndexError) as err:
        raise ValueError(f"{path} is not a readable optimizer state of this policy "
                         f"({type(err).__name__}: {show(str(err).splitlines()[0] if str(err) else '', 200)})") \
            from None


def is_complete(folder: str | Path) -> bool:
    """Whether ``folder`` holds a run marked ``complete``."""
    status = read_status(folder)
    return status is not None and status["status"] == "complete"


def read_status(folder: str | Path) -> dict[str, Any] | None:
    """``status.json`` of ``folder``, checked, or None if there is none."""
    path = Path(folder) / STATUS_FILE
    if not path.exists():
        return None
    data = read_json(path)
    if not isinstance(data, dict) or not any(data.get("status") == s for s in STATUSES):  # its text never echoed
        raise ValueError(f"{path}: expected a JSON object {{\"status\": one of {', '.join(STATUSES)}, ...}}, got "
                         f"{'one with another status' if isinstance(data, dict) else 'a ' + type(data).__name__}")
    for key in ("timesteps", "total_timesteps"):
        if key in data and not (_is_int(data[key]) and data[key] >= 0):
            raise ValueError(f"{path}: {key} must be an integer >= 0")
    return data


def read_config(folder: Path) -> dict[str, Any]:
    path = folder / CONFIG_FILE
    if not path.exists():
        return {}
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping, got {type(data).__name__}")
    return data


def read_json(path: Path) -> Any:
    """The JSON document in the regular file ``path`` (at most :data:`MAX_JSON_BYTES`, integers of at most
    :data:`MAX_DIGITS` digits); ValueError naming the file and the place of an error, never its text."""
    text = read_text(path, MAX_JSON_BYTES)
    try:
        return json.loads(text, parse_int=_short_int)
    except json.JSONDecodeError as err:
        raise ValueError(f"{path} is not readable JSON: {err.msg} at line {err.lineno}, column {err.colno}") \
            from None
    except RecursionError:
        raise ValueError(f"{path} is not readable JSON: nested too deeply") from None
    except ValueError as err:
        raise ValueError(f"{path} is not readable JSON: {err}") from None


def _short_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_DIGITS:
        raise ValueError(f"an integer of {len(text.lstrip('-'))} digits, more than the {MAX_DIGITS} any field has")
    return int(text)


def read_evaluations(path: Path) -> dict[str, np.ndarray]:
    """The arrays of an ``evaluations.npz`` (EvalCallback's ``timesteps``, ``results``, ``ep_lengths`` and, if
    recorded, ``train_seconds``): numbers only (never unpickled), at most :data:`MAX_EVALUATIONS_BYTES`
    uncompressed, one row per evaluation."""
    data = read_bytes(path, MAX_EVALUATIONS_BYTES)
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as z:
            if sum(info.file_size for info in z.infolist()) > MAX_EVALUATIONS_BYTES:
                raise ValueError(f"its arrays are more than {MAX_EVALUATIONS_BYTES} bytes")
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            arrays = {name: npz[name] for name in ("timesteps", "results", "ep_lengths", "train_seconds")
                      if name != "train_seconds" or name in npz.files}
    except (zipfile.BadZipFile, OSError, EOFError) as err:
        raise ValueError(f"{path} is not readable evaluations ({type(err).__name__})") from None
    except KeyError as err:
        raise ValueError(f"{path} is not readable evaluations: no array {err}") from None
    except ValueError as err:  # numpy's: object arrays (pickles), which are never read, or a bad header
        reason = "it holds objects, which are not read" if "allow_pickle" in str(err) else show(str(err), 200)
        raise ValueError(f"{path} is not readable evaluations: {reason}") from None
    steps, results, lengths = arrays["timesteps"], arrays["results"], arrays["ep_lengths"]
    seconds = arrays.get("train_seconds", steps)
    if not (steps.ndim == 1 and results.ndim == lengths.ndim == 2 and results.shape == lengths.shape
            and len(results) == len(steps) and seconds.shape == steps.shape
            and all(a.dtype.kind in "iuf" for a in arrays.values())):
        raise ValueError(f"{path}: expected numeric timesteps and train_seconds (N,), results and ep_lengths "
                         f"(N, episodes); got shapes {steps.shape}, {seconds.shape}, {results.shape}, {lengths.shape}")
    return arrays


# -- pickled (stable-baselines3) folders -------------------------------------------------------------------


def load_pickled_run(model_path: Path, stats_path: Path | None, algorithm: str = "PPO") -> Run:
    """A model saved by SB3 (``model.save``) and its ``VecNormalize.save`` statistics. UNPICKLES BOTH: only
    for files whose source you trust."""
    cls = algorithm_class(algorithm, model_path)
    for path in (model_path, stats_path):
        if path is not None:
            check_regular(path, MAX_PICKLED_BYTES)
    try:
        model = cls.load(model_path, device="cpu")
    except (zipfile.BadZipFile, KeyError, EOFError, pickle.UnpicklingError, RuntimeError, ValueError,
            AssertionError) as err:
        raise ValueError(f"{model_path} is not a readable stable-baselines3 {algorithm} model "
                         f"({type(err).__name__}: {err})") from err
    stats = None
    if stats_path is not None:
        try:
            with open(stats_path, "rb") as f:
                venv = pickle.load(f)
        except (pickle.UnpicklingError, EOFError, AttributeError, ImportError, IndexError) as err:
            raise ValueError(f"{stats_path} is not a readable VecNormalize file ({type(err).__name__}: {err})") \
                from err
        if not isinstance(venv, VecNormalize):
            raise ValueError(f"{stats_path} holds a {type(venv).__name__}, expected VecNormalize statistics")
        stats = Normalization.from_vecnormalize(venv)
    model.policy.set_training_mode(False)
    return Run(Path(model_path).parent, cls.__name__, model.policy, stats)


def convert_pickled_run(source: str | Path, dest: str | Path, algorithm: str | None = None) -> None:
    """Write the pickled run folder ``source`` (trusted: it is unpickled) into ``dest`` in the safe format."""
    run = load_run(source, trust_pickle=True, algorithm=algorithm)
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    normalized = run.normalization is not None and run.normalization.norm_obs
    save_policy(dest, run.algorithm, run.policy, normalized=normalized)
    if run.normalization is not None:
        save_normalization(dest, run.normalization)
