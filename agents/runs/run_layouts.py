"""Folders of stable-baselines3's pickled files, of any SB3 or sb3-contrib algorithm: where the model, the
optional VecNormalize statistics and the algorithm's name are, in ``train.py``'s old layout and in rl-zoo3's
(the controller that runs a policy is :class:`agents.controllers.policy.SB3Policy`).

* ``train.py`` before the safe format: ``DIR/model.zip``, ``DIR/vecnormalize.pkl``, ``DIR/config.yaml``
  (``algo`` if not PPO).
* rl-zoo3 (``python -m rl_zoo3.train ... -f logs``; ``DIR`` = ``logs/<algo>/<env>_<n>``): ``DIR/<env>.zip``
  (or ``best_model.zip``), ``DIR/<env>/vecnormalize.pkl`` if it normalised, ``DIR/<env>/args.yml`` (``algo``)
  and ``DIR/<env>/config.yml`` (its hyperparameters), ``<env>`` being the id with ``/`` as ``-``.

The algorithm is ``--algo`` if given, else the folder's record of it, else read from the model's ``data``
(JSON, no unpickling). Reading the names is safe; loading the model and statistics unpickles them
(stable-baselines3's ``load`` and ``VecNormalize``), so :func:`agents.runs.run_folder.load_run` does it only for
folders it is told to trust. ``train.py`` itself writes the safe format of :mod:`agents.runs.run_folder`.
"""

from __future__ import annotations

import importlib
import json
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from aalc_gym.validation import show

from ..common.files import PlainLoader, check_regular, read_yaml

ALGOS = {  # name (rl-zoo3's) -> (module, class)
    "a2c": ("stable_baselines3", "A2C"),
    "ddpg": ("stable_baselines3", "DDPG"),
    "ppo": ("stable_baselines3", "PPO"),
    "sac": ("stable_baselines3", "SAC"),
    "td3": ("stable_baselines3", "TD3"),
    "ars": ("sb3_contrib", "ARS"),
    "crossq": ("sb3_contrib", "CrossQ"),
    "ppo_lstm": ("sb3_contrib", "RecurrentPPO"),
    "tqc": ("sb3_contrib", "TQC"),
    "trpo": ("sb3_contrib", "TRPO"),
}
"""The continuous-action algorithms a run folder may hold (rl-zoo3's names; ``recurrentppo`` = ``ppo_lstm``)."""

ALIASES = {"recurrentppo": "ppo_lstm", "recurrent_ppo": "ppo_lstm"}
POLICY_MODULES = {  # the policy class's module in the model's data -> algorithm (PPO vs A2C: by their keys)
    "stable_baselines3.sac.policies": "sac",
    "sb3_contrib.tqc.policies": "tqc",
    "sb3_contrib.crossq.policies": "crossq",
    "sb3_contrib.common.recurrent.policies": "ppo_lstm",
    "sb3_contrib.ars.policies": "ars",
}

TRAIN_MODEL, TRAIN_STATS, TRAIN_CONFIG = "model.zip", "vecnormalize.pkl", "config.yaml"
MAX_MODEL_BYTES = 2**30
MAX_DATA_BYTES = 16 * 2**20
"""Largest ``data`` entry (JSON) of a model read for its algorithm, bytes uncompressed."""


@dataclass(frozen=True)
class RunFiles:
    """Where a run folder keeps its parts: ``layout`` ``"train.py"`` or ``"rl-zoo3"``, the model, the
    VecNormalize statistics (None if it did not normalise) and the algorithm (a key of :data:`ALGOS`)."""

    folder: Path
    layout: str
    model: Path
    stats: Path | None
    algo: str


def algo_name(name: str) -> str:
    """The key of :data:`ALGOS` for ``name`` (case-insensitive), or ValueError naming the valid ones."""
    key = ALIASES.get(name.lower(), name.lower())
    if key not in ALGOS:
        raise ValueError(f"unknown algorithm {show(name)}; valid: {', '.join(ALGOS)} (recurrentppo = ppo_lstm)")
    return key


def algo_key(class_name: str) -> str:
    """The key of :data:`ALGOS` of an algorithm class's name (``"PPO"`` -> ``"ppo"``, ``"RecurrentPPO"`` ->
    ``"ppo_lstm"``), or the lower-cased name for an algorithm outside :data:`ALGOS`."""
    return next((key for key, (_, cls) in ALGOS.items() if cls == class_name), class_name.lower())


def algo_class(name: str) -> Any:
    """The stable-baselines3 / sb3-contrib class of algorithm ``name``."""
    module, cls = ALGOS[algo_name(name)]
    return getattr(importlib.import_module(module), cls)


def locate(folder: str | Path, algo: str | None = None) -> RunFiles:
    """The :class:`RunFiles` of ``folder`` (either layout); ``algo`` overrides the folder's algorithm."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"no run folder at {folder}")
    if (folder / TRAIN_MODEL).is_file():
        config = _yaml(folder / TRAIN_CONFIG)
        stats = folder / TRAIN_STATS
        if config.get("norm_obs", False) and not stats.is_file():
            raise FileNotFoundError(f"{folder}: trained on normalised observations but {TRAIN_STATS} is missing")
        recorded = config.get("algo")
        return RunFiles(folder, "train.py", folder / TRAIN_MODEL, stats if stats.is_file() else None,
                        _choose(algo, recorded, folder / TRAIN_MODEL))
    zoo = [d for d in folder.iterdir() if d.is_dir() and (d / "args.yml").is_file()]
    if len(zoo) == 1:
        sub = zoo[0]
        model = next((m for m in (folder / f"{sub.name}.zip", folder / "best_model.zip") if m.is_file()), None)
        if model is None:
            raise FileNotFoundError(f"{folder}: an rl-zoo3 run without {sub.name}.zip or best_model.zip")
        stats = sub / "vecnormalize.pkl"
        if _zoo_yaml(sub / "config.yml").get("normalize") not in (None, False, "False") and not stats.is_file():
            raise FileNotFoundError(f"{folder}: the run normalised its observations but {stats} is missing")
        recorded = _zoo_yaml(sub / "args.yml").get("algo")
        return RunFiles(folder, "rl-zoo3", model, stats if stats.is_file() else None, _choose(algo, recorded, model))
    raise FileNotFoundError(f"{folder} is not a run folder: expected {TRAIN_MODEL} (train.py) or one "
                            f"<env>/args.yml subfolder with <env>.zip (rl-zoo3)")


def _choose(given: str | None, recorded: str | None, model: Path) -> str:
    if given is not None:
        return algo_name(given)
    if recorded is not None:
        return algo_name(str(recorded))
    return algo_from_model(model)


def algo_from_model(path: Path) -> str:
    """The algorithm of a saved model, from its ``data`` JSON: the policy class's module, then the keys and
    settings that tell apart the algorithms sharing a policy (PPO / TRPO / A2C, TD3 / DDPG)."""
    check_regular(path, MAX_MODEL_BYTES)
    try:
        with zipfile.ZipFile(path) as z:
            if z.getinfo("data").file_size > MAX_DATA_BYTES:
                raise ValueError(f"its data entry is more than {MAX_DATA_BYTES} bytes")
            data = json.loads(z.read("data"))
        policy_class = data.get("policy_class", {}) if isinstance(data, dict) else {}
        module = policy_class.get("__module__", "") if isinstance(policy_class, dict) else ""
    except (zipfile.BadZipFile, KeyError, ValueError, RecursionError, OSError) as err:
        raise ValueError(f"{path} is not a stable-baselines3 model ({type(err).__name__}: "
                         f"{show(str(err), 200)})") from None
    if module in POLICY_MODULES:
        return POLICY_MODULES[module]
    if module == "stable_baselines3.common.policies":
        return "ppo" if "clip_range" in data else "trpo" if "cg_max_steps" in data else "a2c"
    if module == "stable_baselines3.td3.policies":  # DDPG = TD3 without delay or target smoothing
        return "ddpg" if data.get("policy_delay") == 1 and data.get("target_noise_clip") == 0 else "td3"
    raise ValueError(f"{path}: cannot tell the algorithm from its policy class ({show(module or 'none')}); pass "
                     f"--algo")


def _yaml(path: Path, loader: type[yaml.SafeLoader] = PlainLoader) -> dict:
    """The mapping in the YAML file ``path`` ({} if there is none)."""
    if not path.exists():
        return {}
    data = read_yaml(path, loader=loader) or {}
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping, got {type(data).__name__}")
    return data


class _ZooLoader(PlainLoader):
    """Safe YAML plus the one Python tag rl-zoo3 writes (an OrderedDict of its arguments), read as a dict."""


_ZooLoader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict",
                           lambda loader, node: dict(loader.construct_sequence(node.value[0], deep=True)))


def _zoo_yaml(path: Path) -> dict:
    return _yaml(path, _ZooLoader)
