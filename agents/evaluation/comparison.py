"""Table 2-style comparison of controllers on held-out seeds (``evaluate.py compare``).

Every controller faces the same wave realisations (episode seeds ``COMPARE_SEED + i``, distinct from the
training and evaluation seeds), so the % changes vs passive are paired. Significant values are 4 sigma of
the pooled records (Eq. 16); the contact fraction is the share of steps with the bow in the water; the RMS
command is the normalised compartment command (1 = dp_max on every compartment all the time).

The cost is the env's default reward per step with its sign turned (all its terms: the two normalised motion
terms, effort and contact), averaged over the episodes and divided by the passive craft's, so passive = 1;
the quadratic cost leaves out the contact term. The clairvoyant bound (:mod:`agents.controllers.clairvoyant`) minimises
that quadratic part with the whole episode's waves known: the share of the achievable cut,
(1 - quadratic cost) / (1 - the bound's quadratic cost), is 0 for the passive craft and 1 for the bound. The
best classical entry of a condition is the one of least cost among the classical designs (``classical``).
Per episode, the bound-normalised score (:mod:`aalc_gym.score`) is the same share on that episode's waves; an
entry scoring above 1 beyond the solver's tolerance is refused (:class:`EvaluationError`).

The causal reference of a condition (:func:`causal_reference`, a reference, not a controller) is the analytic,
unconstrained, stationary quadratic cost of the optimal causal law on the record of every measured channel (the
state, the bow acceleration and the bow probe) at their documented white noise
(:func:`aalc_gym.envs.reference.causal_reference`, docs/model.md section 12), relative to the analytic passive
cost; each entry's gap to it is its quadratic cost over the reference, minus 1. Nothing clips in the reference and
its sensors are noisy, so an entry whose actuator clips sits above it by clipping's cost too (read with the
bound-normalised score), and an entry on the env's exact sensors (the default) can sit below it.

Every entry runs on one plant (:mod:`agents.common.plants`: the ideal actuator by default, or a vent valve), in the env
made with the plant's arguments and the entry's own ``env_kwargs`` (its observation layout); a learned policy
trained on another plant is run in its own layout and named, with the arguments that differ.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from aalc_gym.envs import ENV_KWARGS
from aalc_gym.envs.reference import causal_reference as sensors_reference
from aalc_gym.score import bound_normalised_score
from aalc_gym.validation import real

from ..common.plants import describe, differences, plant_kwargs
from ..common.progress import ProgressLog
from ..controllers.controller import Controller, single
from ..runs.config import COMPARE_SEED
from .rollouts import ENV_ID, EPISODE_S, Condition, Records, rollouts

DEFAULT_SEA_TIME_S = 600.0
"""Sea time per condition and controller, s (10 episodes of 60 s)."""

MIN_SEA_TIME_S = 1.0
"""Least sea time per condition and controller, s: 20 control steps, over which every significant value (4
sigma) is defined; figures from so short a time are for smoke tests (one step gives sigmas of 0 and NaN
changes)."""

MAX_SEA_TIME_S = 7200.0
"""Most sea time per condition and controller, s: the records of 4 controllers, about 150 MB."""


class EvaluationError(ValueError):
    """An entry's result that no controller can reach on its episodes: a bound-normalised score above 1."""


def episode_scores(records: dict[str, Records], name: str) -> np.ndarray | None:
    """The bound-normalised score of each episode of entry ``name`` among a condition's ``records`` (entry ->
    :class:`Records`), None without the clairvoyant bound; :class:`EvaluationError` above 1 + the tolerance."""
    if "clairvoyant" not in records:
        return None
    passive, bound = (records[key].episode_quadratic_costs() for key in ("passive", "clairvoyant"))
    try:
        return bound_normalised_score(records[name].episode_quadratic_costs(), passive, bound)
    except ValueError as err:
        raise EvaluationError(f"{name}: {err}") from None



@dataclass
class Comparison:
    conditions: list[Condition]
    controllers: list[str]
    results: list[dict[str, dict[str, float]]]  # per condition: controller -> metrics
    records: list[dict[str, Records]]
    sea_time_s: float
    episode_s: float
    seeds: list[int]
    dt_s: float
    bounds: list[str]  # the entries that are bounds (non-causal references), not controllers
    classical: list[str]  # the classical designs, among which best_classical is chosen
    plant: str  # the plant's name (agents/common/plants.py) or env id
    plant_kwargs: dict[str, Any]  # the env arguments that make it
    trained_elsewhere: dict[str, dict[str, tuple[Any, Any]]]  # learned entry -> plant argument -> (trained, here)
    training_seeds: dict[str, int] = field(default_factory=dict)  # learned entry -> its run's training seed
    references: list[dict[str, Any] | None] = field(default_factory=list)  # per condition: causal_reference

    def gap_to_reference_pct(self, i: int, controller: str) -> float | None:
        """100 (quadratic cost / the causal reference - 1) of ``controller`` in condition ``i``, None without the
        reference."""
        reference = self.references[i] if i < len(self.references) else None
        if reference is None:
            return None
        return 100 * (self.results[i][controller]["quadratic_cost"] / reference["cost"] - 1)

    def best_classical(self, i: int) -> str | None:
        """The classical entry of least cost in condition ``i`` (the first of equals), None without one."""
        return min(self.classical, key=lambda name: self.results[i][name]["cost"], default=None)

    def change_pct(self, i: int, controller: str) -> dict[str, float]:
        base = self.results[i]["passive"]
        return {k: (100 * (v / base[k] - 1) if base[k] > 0 else math.nan)
                for k, v in self.results[i][controller].items()}

    def cut_share(self, i: int, controller: str) -> float | None:
        """(1 - quadratic cost) / (1 - the clairvoyant bound's), or None without the bound."""
        if "clairvoyant" not in self.results[i]:
            return None
        best = self.results[i]["clairvoyant"]["quadratic_cost"]
        return (1 - self.results[i][controller]["quadratic_cost"]) / (1 - best)

    def scores(self, i: int, controller: str) -> dict[str, Any] | None:
        """The bound-normalised score of ``controller`` in condition ``i``: its mean and its value per episode
        (seed by seed), or None without the bound."""
        scores = episode_scores(self.records[i], controller)
        return None if scores is None else {"mean": float(np.mean(scores)), "episodes": scores.tolist()}


def compare(controllers: list[Controller], conditions: list[Condition], sea_time_s: float = DEFAULT_SEA_TIME_S,
            first_seed: int = COMPARE_SEED, progress: bool = False, plant: str = "ideal",
            workers: int = 1) -> Comparison:
    """Evaluate every controller in every condition on the same seeds and ``plant`` (a name of
    :data:`agents.common.plants.PLANTS` or an env id); the first must be the passive one. A learned policy trained on
    another plant (its ``trained_env_kwargs``) gets a warning line on stderr naming the arguments that differ.
    ``progress``: progress lines (:class:`~agents.common.progress.ProgressLog`) as each controller finishes a condition;
    ``workers``: processes that share the rollouts (:func:`rollouts`; the same results)."""
    if not controllers or controllers[0].name != "passive":
        raise ValueError("the first controller must be the passive one (the % changes are relative to it)")
    names = [c.name for c in controllers]
    if len(set(names)) != len(names):
        raise ValueError(f"controller names must be distinct, got {names}")
    sea_time_s = real("sea_time_s", sea_time_s, MIN_SEA_TIME_S, MAX_SEA_TIME_S, unit="s")
    plant_args = plant_kwargs(plant)
    trained_elsewhere = {}
    for c in controllers:
        trained = getattr(c, "trained_env_kwargs", None)
        diff = differences(trained, {**ENV_KWARGS[ENV_ID], **plant_args, **c.env_kwargs}) if trained else {}
        if diff:
            trained_elsewhere[c.name] = diff
            print(f"warning: {c.name} was trained on another plant than {plant!r}, run here in its own observation "
                  f"layout: {describe(diff)}", file=sys.stderr)
    episode_s = min(EPISODE_S, sea_time_s)
    seeds = list(range(first_seed, first_seed + math.ceil(sea_time_s / episode_s - 1e-9)))
    results, records = [], []
    log = ProgressLog("compare", len(conditions) * len(controllers) * len(seeds), "episodes", show=progress)
    done: dict[tuple[int, int], Records] = {}
    for (i, j), recs_ij in rollouts(controllers, conditions, seeds, episode_s, plant_args, workers):
        done[i, j] = recs_ij
        log.advance(len(seeds), f"row {conditions[i].row} {names[j]}")
    for i, condition in enumerate(conditions):
        recs = {name: done[i, j] for j, name in enumerate(names)}
        for name in recs:
            try:
                episode_scores(recs, name)
            except EvaluationError as err:
                raise EvaluationError(f"row {condition.row} ({condition.label}), {err}") from None
        records.append(recs)
        metrics = {name: r.significant() for name, r in recs.items()}
        passive = dict(metrics["passive"])
        for values in metrics.values():  # costs relative to the passive craft's
            values["cost"] /= passive["cost"]
            values["quadratic_cost"] /= passive["quadratic_cost"]
        results.append(metrics)
    dt_s = records[0]["passive"].dt_s
    bounds = [c.name for c in controllers if c.bound]
    classical = [c.name for c in controllers if c.classical]
    seeds_of = {c.name: getattr(c, "training_seed", None) for c in controllers}  # a learned policy's run's seed
    training_seeds = {name: seed for name, seed in seeds_of.items() if seed is not None}
    references = [causal_reference(c, plant_args, seeds[0]) for c in conditions]
    return Comparison(list(conditions), names, results, records, len(seeds) * episode_s, episode_s, seeds, dt_s,
                      bounds, classical, plant, plant_args, trained_elsewhere, training_seeds, references)


def causal_reference(condition: Condition, plant_args: dict[str, Any], seed: int) -> dict[str, Any] | None:
    """The causal reference of ``condition`` (see the module docstring) from the nominal design model of the
    episode ``seed`` on the plant, relative to the analytic passive cost: ``cost``, ``sensor_noncausal_cost``
    (the same channels measured over all time), ``noncausal_cost`` (every wave known in advance, unconstrained),
    ``noise_scale`` (of the documented noise) and ``label`` (what it is, for the reports); None in a regular
    wave. Computed once per condition, plant and seed in a process (seconds each)."""
    key = repr((sorted(condition.reset_options.items()), sorted(plant_args.items()), seed))
    if key not in _REFERENCES:
        _REFERENCES[key] = _reference(condition, plant_args, seed)
    reference = _REFERENCES[key]
    return None if reference is None else dict(reference)


_REFERENCES: dict[str, dict[str, Any] | None] = {}
"""The causal references computed in this process, by condition, plant and seed."""


def _reference(condition: Condition, plant_args: dict[str, Any], seed: int) -> dict[str, Any] | None:
    env = single(gym.make(ENV_ID, **plant_args))
    env.reset(seed=seed, options=condition.reset_options)
    model = env.control_model()
    env.close()
    if model.sea is None:
        return None
    reference = sensors_reference(model)
    passive = reference.passive_cost
    return {"cost": reference.relative_cost, "sensor_noncausal_cost": reference.sensor_noncausal_cost / passive,
            "noncausal_cost": reference.noncausal_cost / passive, "noise_scale": reference.noise_scale,
            "label": "every sensor at its documented white noise, unconstrained, stationary"}


def default_controllers(runs: list[str | Path] | None = None, trust_pickle: bool = False,
                        algo: str | None = None, plant: str = "ideal") -> list[Controller]:
    """Passive, the classical designs (:func:`agents.controllers.classical.classical_controllers`), the learned policies
    and the clairvoyant bound (an estimate on the orifice valve), for a comparison on ``plant``
    (:mod:`agents.common.plants`).

    The learned policies are one per run folder in ``runs`` (:func:`agents.runs.run_folder.load_run`: any SB3 /
    sb3-contrib algorithm; folders of pickles, e.g. rl-zoo3's, only if ``trust_pickle``), named after its
    algorithm (``ppo``, ``sac``, ...; ``imitation`` for a policy learned by :mod:`agents.training.imitation`), with the
    folder's name if there are several; without ``runs``, the shipped ones: ``ppo`` (the default training
    run) and ``imitation_ppo`` (PPO from the imitated probe LQR, a model-informed agent)."""
    from ..controllers.clairvoyant import Clairvoyant
    from ..controllers.classical import classical_controllers
    from ..controllers.controller import Passive
    from ..controllers.policy import PRETRAINED_DIR, PRETRAINED_IMITATION_PPO_DIR, SB3Policy
    from ..runs import run_folder
    from ..runs.run_layouts import algo_key

    plant_kwargs(plant)  # first, so that a bad plant is refused before any run is read
    if algo is not None and not runs:
        raise ValueError(f"--algo {algo!r} names the algorithm of the --run folders: give --run DIR (the shipped "
                         f"policies record their own)")
    if runs is None:
        learned = [SB3Policy.from_run(PRETRAINED_DIR, name="ppo"),
                   SB3Policy.from_run(PRETRAINED_IMITATION_PPO_DIR, name="imitation_ppo")]
    else:
        learned = []
        folders = [Path(run).resolve() for run in runs]
        for i, run in enumerate(runs):
            if folders[i] in folders[:i]:
                raise ValueError(f"--run {run} is given twice")
            policy = SB3Policy.from_run(run, algo, trust_pickle=trust_pickle)
            key = "imitation" if (Path(run) / run_folder.IMITATION_FILE).is_file() else algo_key(policy.algorithm)
            policy.name = key if len(runs) == 1 else f"{key}:{Path(run).name}"
            learned.append(policy)
        names = [p.name for p in learned]
        if len(set(names)) != len(names):
            raise ValueError(f"--run: two run folders of one name ({', '.join(names)}): the comparison names each "
                             f"policy after its folder; give them distinct names")
    for policy in learned:
        check_learned(policy)
    return [Passive(), *classical_controllers(plant), *learned, Clairvoyant.for_plant(plant)]


def check_learned(policy) -> None:
    """Refuse a learned :class:`~agents.controllers.policy.SB3Policy` that cannot run in the comparison's env of its
    layout (``policy.env_kwargs``), before any episode: weights that are not finite, spaces that are not the env's."""
    import torch

    from aalc_gym.envs.jeffb import env_spaces
    from aalc_gym.envs.settings import EnvSettings

    bad = [name for name, p in policy.policy.state_dict().items() if torch.is_floating_point(p)
           and not torch.isfinite(p).all()]
    if bad:
        raise ValueError(f"{policy.source}: weights that are not finite (NaN or infinite) in "
                         f"{', '.join(bad[:5])}{', ...' if len(bad) > 5 else ''}")
    settings = EnvSettings.from_arguments({**gym.spec(ENV_ID).kwargs, **policy.env_kwargs})
    action_space, observation_space = env_spaces(settings)
    for what, ours, env in (("observations", policy.policy.observation_space, observation_space),
                            ("actions", policy.policy.action_space, action_space)):
        if ours.shape != env.shape:
            raise ValueError(f"{policy.source}: the policy has {what} of shape {ours.shape}, the env of its run "
                             f"({ENV_ID}, {policy.env_kwargs or 'default layout'}) {env.shape}")
