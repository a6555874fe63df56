"""Table 2-style comparison of controllers on held-out seeds (``evaluate.py compare``).

Every controller faces the same wave realisations (episode seeds ``COMPARE_SEED + i``, distinct from the
training and evaluation seeds), so the % changes vs passive are paired. Significant values are 4 sigma of
the pooled records (Eq. 16); the contact fraction is the share of steps with the bow in the water; the RMS
command is the normalised compartment command (1 = dp_max on every compartment all the time).

The cost is the env's default reward per step with its sign turned (all its terms: the two normalised motion
terms, effort and contact), averaged over the episodes and divided by the passive craft's, so passive = 1;
the quadratic cost leaves out the contact term. The clairvoyant bound (:mod:`agents.clairvoyant`) minimises
that quadratic part with the whole episode's waves known: the share of the achievable cut,
(1 - quadratic cost) / (1 - the bound's quadratic cost), is 0 for the passive craft and 1 for the bound. The
best classical entry of a condition is the one of least cost among the classical designs (``classical``).
Per episode, the bound-normalised score (:mod:`aalc_gym.score`) is the same share on that episode's waves; an
entry scoring above 1 beyond the solver's tolerance is refused (:class:`EvaluationError`).

Every entry runs on one plant (:mod:`agents.plants`: the ideal actuator by default, or a vent valve), in the env
made with the plant's arguments and the entry's own ``env_kwargs`` (its observation layout); a learned policy
trained on another plant is run in its own layout and named, with the arguments that differ.
"""

from __future__ import annotations

import csv
import json
import math
import multiprocessing
import pickle
import signal
import sys
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import aalc_gym  # noqa: F401  (registers the env ids)
from aalc_gym.craft import CONDITIONS, Craft
from aalc_gym.envs import ENV_KWARGS
from aalc_gym.envs.bounds import TP_RANGE_S, speed
from aalc_gym.envs.control import ControlModel
from aalc_gym.presets import SEA_STATES
from aalc_gym.score import bound_normalised_score
from aalc_gym.table2 import RUNS
from aalc_gym.validation import integer, one_of, real

from .config import COMPARE_SEED
from .controller import Controller, batch, single
from .files import staged_files
from .plants import describe, differences, plant_kwargs
from .progress import ProgressLog

DEFAULT_SEA_TIME_S = 600.0
"""Sea time per condition and controller, s (10 episodes of 60 s)."""

MAX_SEA_TIME_S = 7200.0
"""Most sea time per condition and controller, s: the records of 4 controllers, about 150 MB."""

MAX_WORKERS = 1024
"""Most processes that may share the rollouts."""

EPISODE_S = 60.0
"""Length of one comparison episode, s."""

MIN_CONDITION_HS_M = 0.01
"""Least Hs of a ``--condition``, m. Every cost is a ratio to the passive craft's, which vanishes as Hs^2 once its
motions fall below the reward's floor (:data:`aalc_gym.envs.task.STD_FLOOR`, the sensors' noise): at Hs 1e-7 m a
learned policy's small calm-water commands cost 1e11 times the passive craft's, and at 1e-300 m the passive cost
is 0. The env itself takes any Hs."""

ENV_ID = "aalc_gym/JeffB-v1"

OUTPUT_FILES = ("comparison.md", "comparison.csv", "comparison.json", "episodes.csv", "bow_accel_spectra.png",
                "bow_clearance.png", "reductions.png")
"""What :func:`write_outputs` writes, all together or none."""

METRICS = {  # JSON key: (table heading, number format)
    "heave_m": ("Heave (m)", "{:.3f}"),
    "pitch_deg": ("Pitch (deg)", "{:.2f}"),
    "bow_accel_g": ("Bow accel. (g)", "{:.3f}"),
    "rel_bow_motion_m": ("Rel. bow motion (m)", "{:.3f}"),
    "contact_fraction": ("Contact fraction", "{:.4f}"),
    "rms_command": ("RMS command", "{:.3f}"),
    "cost": ("Cost", "{:.3f}"),
    "quadratic_cost": ("Quadratic cost", "{:.3f}"),
}

PHYSICAL = ("heave_m", "pitch_deg", "bow_accel_g", "rel_bow_motion_m")
"""The metrics shown with their % change vs passive."""


@dataclass(frozen=True)
class Condition:
    """One comparison condition: speed (kn), sea (Hs m, Tp s) and loading; ``sea_state`` None if custom."""

    row: int
    speed_kn: float
    sea_state: int | None
    condition: str
    hs_m: float
    tp_s: float

    @property
    def reset_options(self) -> dict:
        return {"speed_kn": self.speed_kn, "condition": self.condition, "hs_m": self.hs_m, "tp_s": self.tp_s}

    @property
    def label(self) -> str:
        ss = f"SS{self.sea_state} " if self.sea_state is not None else ""
        return f"{self.speed_kn:g} kn {ss}Hs {self.hs_m:g} m Tp {self.tp_s:.2f} s {self.condition}"


def table2_conditions() -> list[Condition]:
    """The five conditions of Table 2 (speed, sea state, loading, basin Hs), Tp from the sea-state preset."""
    return [Condition(run.row, run.speed_kn, run.sea_state, run.condition, run.hs_m, SEA_STATES[run.sea_state][1])
            for run in RUNS]


def parse_condition(text: str, row: int) -> Condition:
    """A condition from ``"speed_kn/hs_m/tp_s"`` or ``"speed_kn/hs_m/tp_s/loading"``, e.g. ``35/1.2/8``."""
    parts = text.split("/")
    if len(parts) not in (3, 4):
        raise ValueError(f"condition {text!r}: expected speed_kn/hs_m/tp_s[/loading], e.g. 35/1.2/8/design")
    try:
        speed_kn, hs, tp = (float(p) for p in parts[:3])
        checked = (speed("speed", speed_kn), real("Hs", hs, MIN_CONDITION_HS_M, 2 * Craft().cushion_height_m,
                                                     unit="m", high_open=True),
                   real("Tp", tp, *TP_RANGE_S, unit="s"))
        loading = one_of("loading", parts[3] if len(parts) == 4 else "design", CONDITIONS)
    except ValueError as err:
        raise ValueError(f"condition {text!r}: {err}") from None
    return Condition(row, checked[0], None, loading, checked[1], checked[2])


@dataclass
class Records:
    """Per-step records of one controller in one condition, episodes concatenated: heave (m), pitch (deg),
    bow acceleration (g), relative bow motion (m), contact flags, the clipped command (steps, n), the cost
    (minus the reward) and its contact part, the bow clearance (m), the steps per episode and the control step
    (s)."""

    heave_m: np.ndarray
    pitch_deg: np.ndarray
    bow_accel_g: np.ndarray
    rel_bow_motion_m: np.ndarray
    contact: np.ndarray
    command: np.ndarray
    cost: np.ndarray
    contact_cost: np.ndarray
    clearance_m: float
    episode_steps: int
    dt_s: float

    def significant(self) -> dict[str, float]:
        return {
            "heave_m": 4 * float(np.std(self.heave_m)),
            "pitch_deg": 4 * float(np.std(self.pitch_deg)),
            "bow_accel_g": 4 * float(np.std(self.bow_accel_g)),
            "rel_bow_motion_m": 4 * float(np.std(self.rel_bow_motion_m)),
            "contact_fraction": float(np.mean(self.contact)),
            "rms_command": float(np.sqrt(np.mean(self.command**2))),
            "cost": float(np.mean(self.cost)),
            "quadratic_cost": float(np.mean(self.cost - self.contact_cost)),
        }

    def episode_quadratic_costs(self) -> np.ndarray:
        """(episodes,) the quadratic cost of each episode: the mean per step of the cost without its contact part."""
        return (self.cost - self.contact_cost).reshape(-1, self.episode_steps).mean(axis=1)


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


STEP_KEYS = ("heave_m", "pitch_deg", "bow_accel_g", "rel_bow_motion_m", "contact")
"""The info keys recorded at every step (with the cost, minus the reward, and the applied command)."""


def run_episodes(controller: Controller, condition: Condition, seeds: list[int], episode_s: float,
                 batched: bool | None = None, plant: dict[str, Any] | None = None) -> Records:
    """Roll ``controller`` out for one episode per seed in ``condition``, in the env made with the ``plant``'s
    arguments (:func:`agents.plants.plant_kwargs`; default: none, the ideal actuator) and the controller's
    ``env_kwargs``: all episodes at once in the vector env if ``batched`` (default: if the controller acts on a
    batch), else one after the other in the single env (sub-env i of the vector env reproduces the single env
    seeded ``seeds[i]``)."""
    batched = controller.batched if batched is None else batched
    rollout = batch_rollout if batched else single_rollouts
    env_kwargs = {**(plant or {}), **controller.env_kwargs}
    steps, commands, model = rollout(controller, condition, [int(s) for s in seeds], episode_s, env_kwargs)
    data = steps.reshape(-1, steps.shape[-1])  # episodes concatenated
    contact = data[:, 4].astype(bool)
    return Records(data[:, 0], data[:, 1], data[:, 2], data[:, 3], contact, commands.reshape(-1, commands.shape[-1]),
                   data[:, 5], model.weights.contact * contact, model.clearance_m, model.max_steps, model.dt_s)


def batch_rollout(controller: Controller, condition: Condition, seeds: list[int], episode_s: float,
                  env_kwargs: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, ControlModel]:
    """The episodes of ``seeds`` stepped together in the env made with ``env_kwargs``: (episodes, steps, 6) the
    :data:`STEP_KEYS` and the cost, (episodes, steps, n) the applied commands, and the first episode's control
    model."""
    envs = batch(gym.make_vec(ENV_ID, num_envs=len(seeds), vectorization_mode="vector_entry_point",
                              max_duration_seconds=episode_s, **env_kwargs))
    obs, _ = envs.reset(seed=seeds, options=condition.reset_options)
    controller.reset_batch(envs)
    model = envs.control_model()
    steps = np.empty((model.max_steps, len(STEP_KEYS) + 1, len(seeds)))
    commands = np.empty((model.max_steps, len(seeds), model.n_compartments))
    for k in range(model.max_steps):
        obs, reward, _, _, info = envs.step(controller.act_batch(obs, envs))
        steps[k] = *(info[key] for key in STEP_KEYS), -reward
        commands[k] = envs.command
    envs.close()
    return steps.transpose(2, 0, 1), commands.transpose(1, 0, 2), model


def single_rollouts(controller: Controller, condition: Condition, seeds: list[int], episode_s: float,
                    env_kwargs: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, ControlModel]:
    """As :func:`batch_rollout`, one episode after the other in the single env."""
    env = gym.make(ENV_ID, max_duration_seconds=episode_s, **env_kwargs)
    steps, commands = [], []
    for seed in seeds:
        obs, _ = env.reset(seed=seed, options=condition.reset_options)
        controller.reset(env)
        done = False
        while not done:
            obs, reward, terminated, truncated, info = env.step(controller.act(obs, env))
            steps.append((*(info[key] for key in STEP_KEYS), -float(reward)))
            commands.append(single(env).command)
            done = terminated or truncated
    model = single(env).control_model()
    env.close()
    shape = (len(seeds), model.max_steps)
    return np.array(steps, float).reshape(*shape, -1), np.array(commands).reshape(*shape, -1), model


Job = tuple[list[Controller], list[Condition], list[int], float, dict[str, Any]]
"""The rollouts' controllers, conditions, seeds, episode length (s) and plant arguments."""
_WORKER: Job | None = None
"""The job of this process's rollouts."""


PRELOAD = ("agents.compare", "torch", "stable_baselines3", "sb3_contrib")
"""What the process the workers are forked from imports once (those installed)."""


def _context() -> Any:
    """The workers' start method: forkserver where the platform has it (a clean process that has done the
    imports once; each pool forks from it in milliseconds), else spawn. Never a fork of this process, whose
    torch and BLAS thread pools may be running."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(list(PRELOAD))
    return context


def start_workers() -> None:
    """Start the process the workers of :func:`rollouts` fork from (where there is one), so that its imports
    run beside the caller's set-up: a command calls this before it builds its controllers."""
    if _context().get_start_method() == "forkserver":
        from multiprocessing import forkserver

        forkserver.ensure_running()


def _start_worker(job: bytes) -> None:
    global _WORKER
    _WORKER = pickle.loads(job)
    from threadpoolctl import threadpool_limits  # the train extra's (the commands' parsers import this module)

    threadpool_limits(1)  # for the worker's life; its matrices are small (see rollouts)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole group: the parent ends the pool


def _rollout(task: tuple[int, int]) -> tuple[tuple[int, int], Records]:
    assert _WORKER is not None
    controllers, conditions, seeds, episode_s, plant_args = _WORKER
    i, j = task
    return task, run_episodes(controllers[j], conditions[i], seeds, episode_s, plant=plant_args)


def rollouts(controllers: list[Controller], conditions: list[Condition], seeds: list[int], episode_s: float,
             plant_args: dict[str, Any], workers: int = 1) -> Iterator[tuple[tuple[int, int], Records]]:
    """The :func:`run_episodes` of every condition ``i`` and controller ``j``, as ``((i, j), records)`` in the
    order they finish: in this process, or in ``workers`` processes (:func:`_context`; each gets its own copy of
    the controllers, once). Every rollout runs on one BLAS thread: the matrices are small, and a second thread made
    the bound and the MPC slower, not faster; so the records are the same whatever ``workers``."""
    workers = integer("workers", workers, 1, MAX_WORKERS)
    tasks = [(i, j) for i in range(len(conditions)) for j in range(len(controllers))]
    if workers == 1:
        from threadpoolctl import threadpool_limits

        with threadpool_limits(1):
            for i, j in tasks:
                yield (i, j), run_episodes(controllers[j], conditions[i], seeds, episode_s, plant=plant_args)
        return
    # pickled here, tensors by value: multiprocessing's pickler would hand each policy tensor over as a file
    # descriptor of shared memory (torch's reductions), and a fork server passes at most 256 of them
    job = pickle.dumps((controllers, conditions, seeds, episode_s, plant_args))
    # the controllers in reverse: the bound and the learned policies, the longest to run, start first, so that the
    # pool's last tasks are short ones
    longest_first = sorted(tasks, key=lambda task: -task[1])
    with _context().Pool(min(workers, len(tasks)), _start_worker, (job,)) as pool:
        yield from pool.imap_unordered(_rollout, longest_first)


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
    plant: str  # the plant's name (agents/plants.py) or env id
    plant_kwargs: dict[str, Any]  # the env arguments that make it
    trained_elsewhere: dict[str, dict[str, tuple[Any, Any]]]  # learned entry -> plant argument -> (trained, here)
    training_seeds: dict[str, int] = field(default_factory=dict)  # learned entry -> its run's training seed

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
    :data:`agents.plants.PLANTS` or an env id); the first must be the passive one. A learned policy trained on
    another plant (its ``trained_env_kwargs``) gets a warning line on stderr naming the arguments that differ.
    ``progress``: progress lines (:class:`~agents.progress.ProgressLog`) as each controller finishes a condition;
    ``workers``: processes that share the rollouts (:func:`rollouts`; the same results)."""
    if not controllers or controllers[0].name != "passive":
        raise ValueError("the first controller must be the passive one (the % changes are relative to it)")
    names = [c.name for c in controllers]
    if len(set(names)) != len(names):
        raise ValueError(f"controller names must be distinct, got {names}")
    sea_time_s = real("sea_time_s", sea_time_s, step_s(), MAX_SEA_TIME_S, unit="s")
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
    return Comparison(list(conditions), names, results, records, len(seeds) * episode_s, episode_s, seeds, dt_s,
                      bounds, classical, plant, plant_args, trained_elsewhere, training_seeds)


# -- outputs -----------------------------------------------------------------------------------------------


def to_json(comp: Comparison) -> dict:
    """The ``comparison.json`` document: the plant (its name and env arguments) and the learned entries trained on
    another (argument -> trained and here values); per condition, each entry's metrics (with the relative costs),
    % changes vs passive, share of the achievable cut and bound-normalised score (its mean and per episode), and
    the best classical entry's; ``bounds`` names the entries that are not controllers, ``classical`` the classical
    designs."""
    return {
        "plant": comp.plant,
        "plant_kwargs": comp.plant_kwargs,
        "trained_on_another_plant": {name: {arg: {"trained": there, "here": ours}
                                            for arg, (there, ours) in diff.items()}
                                     for name, diff in comp.trained_elsewhere.items()},
        "sea_time_s": comp.sea_time_s,
        "episode_s": comp.episode_s,
        "seeds": comp.seeds,
        "bounds": comp.bounds,
        "classical": comp.classical,
        "conditions": [
            {**{k: v for k, v in asdict(c).items() if k != "condition"}, "condition": c.condition,
             "results": comp.results[i],
             "change_pct_vs_passive": {name: comp.change_pct(i, name) for name in comp.controllers[1:]},
             "achievable_cut_share": {name: comp.cut_share(i, name) for name in comp.controllers},
             "bound_normalised_score": {name: comp.scores(i, name) for name in comp.controllers},
             "best_classical": _best_classical_json(comp, i)}
            for i, c in enumerate(comp.conditions)
        ],
    }


def finite_or_null(value: Any) -> Any:
    """``value`` as JSON that strict parsers read (RFC 8259 has no NaN nor infinity): a NaN (e.g. a % change
    from a passive figure of 0) as None, an infinity (e.g. no rate limit) as the string ``"inf"`` or ``"-inf"``,
    which ``float()`` reads back."""
    if isinstance(value, dict):
        return {k: finite_or_null(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_null(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else str(value)
    return value


def _best_classical_json(comp: Comparison, i: int) -> dict | None:
    best = comp.best_classical(i)
    if best is None:
        return None
    return {"controller": best, "results": comp.results[i][best], "change_pct_vs_passive": comp.change_pct(i, best),
            "achievable_cut_share": comp.cut_share(i, best), "bound_normalised_score": comp.scores(i, best)}


def to_markdown(comp: Comparison) -> str:
    with_bound = "clairvoyant" in comp.controllers
    head = ["Row", "Condition", "Controller", *(h for h, _ in METRICS.values()), *(["Cut share"] * with_bound)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for i, cond in enumerate(comp.conditions):
        best = comp.best_classical(i)
        entries = [(name, f"{name} (bound)" if name in comp.bounds else name) for name in comp.controllers]
        for name, label in entries + ([(best, f"best classical: {best}")] if best else []):
            values = comp.results[i][name]
            change = comp.change_pct(i, name) if name != "passive" else {}
            cells = []
            for key, (_, fmt) in METRICS.items():
                cell = fmt.format(values[key])
                if key in change and math.isfinite(change[key]) and key in PHYSICAL:
                    cell += f" ({change[key]:+.0f}%)"
                cells.append(cell)
            if with_bound:
                cells.append(f"{comp.cut_share(i, name):.2f}")
            lines.append(f"| {cond.row} | {cond.label} | {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_csv(comp: Comparison, path: Path) -> None:
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["row", "speed_kn", "sea_state", "condition", "hs_m", "tp_s", "controller", *METRICS,
                         *(f"{k}_change_pct" for k in METRICS), "best_of"])
        for i, c in enumerate(comp.conditions):
            best = comp.best_classical(i)
            rows = [(name, name) for name in comp.controllers] + ([("best_classical", best)] if best else [])
            for entry, name in rows:
                change = comp.change_pct(i, name)
                writer.writerow([c.row, c.speed_kn, c.sea_state, c.condition, c.hs_m, c.tp_s, entry,
                                 *(f"{comp.results[i][name][k]:.6g}" for k in METRICS),
                                 *(f"{change[k]:.3f}" for k in METRICS), name if entry != name else ""])


def write_outputs(comp: Comparison, out: str | Path) -> str:
    """comparison.md, comparison.csv, comparison.json, the per-episode rows (:mod:`agents.episodes`) and the plots
    in ``out``; returns the Markdown."""
    from .episodes import FILE, write_episodes
    from .plots import clearance_plot, reduction_plot, spectra_plot

    table = to_markdown(comp)
    note = (f"Plant: {plant_label(comp)}, every entry on it. "
            f"Significant values (4 sigma) over {comp.sea_time_s:g} s of sea time per condition "
            f"({len(comp.seeds)} x {comp.episode_s:g} s episodes, seeds {comp.seeds[0]}..{comp.seeds[-1]}); "
            f"in brackets the change vs passive. Cost: minus the env's reward per step, passive = 1 (quadratic: "
            f"without the contact term).")
    if comp.classical:
        note += " Best classical: the classical design of least cost in the condition."
    if comp.bounds:
        note += (" The clairvoyant bound knows each episode's waves in advance (not a controller); the cut share "
                 "is (1 - quadratic cost) / (1 - the bound's).")
    elif any(name.startswith("clairvoyant") for name in comp.controllers):
        note += (" On this plant the clairvoyant plan is made on the linearised valve: its replay estimates the "
                 "optimum, it is not a bound, so no cut share.")
    for name, diff in comp.trained_elsewhere.items():
        note += f"\n\n{name} was trained on another plant, run here in its own observation layout: {describe(diff)}."
    note += "\n\n"
    with staged_files(out) as stage:  # a set of files replaced together, never followed through a link
        (stage / "comparison.md").write_text(note + table)
        write_csv(comp, stage / "comparison.csv")
        (stage / "comparison.json").write_text(json.dumps(finite_or_null(to_json(comp)), indent=2,
                                                          allow_nan=False) + "\n")
        write_episodes(comp, stage / FILE)
        spectra_plot(comp, stage / "bow_accel_spectra.png")
        clearance_plot(comp, stage / "bow_clearance.png")
        reduction_plot(comp, stage / "reductions.png")
    return note + table


def plant_label(comp: Comparison) -> str:
    """The plant's name and the env arguments that make it, e.g. ``valve (actuator='linear')``."""
    args = ", ".join(f"{k}={v!r}" for k, v in comp.plant_kwargs.items())
    return f"{comp.plant} ({args or f'the ideal actuator of {ENV_ID}'})"


def default_controllers(runs: list[str | Path] | None = None, trust_pickle: bool = False,
                        algo: str | None = None, plant: str = "ideal") -> list[Controller]:
    """Passive, the classical designs (:func:`agents.classical.classical_controllers`), the learned policies and
    the clairvoyant bound (an estimate on the orifice valve), for a comparison on ``plant`` (:mod:`agents.plants`).

    The learned policies are one per run folder in ``runs`` (:func:`agents.run_folder.load_run`: any SB3 /
    sb3-contrib algorithm; folders of pickles, e.g. rl-zoo3's, only if ``trust_pickle``), named after its
    algorithm (``ppo``, ``sac``, ...; ``imitation`` for a policy learned by :mod:`agents.imitation`), with the
    folder's name if there are several; without ``runs``, the shipped ones: ``ppo`` (the default training
    run) and ``imitation_ppo`` (PPO from the imitated probe LQR, a model-informed agent)."""
    from . import run_folder
    from .clairvoyant import Clairvoyant
    from .classical import classical_controllers
    from .controller import Passive
    from .policy import PRETRAINED_DIR, PRETRAINED_IMITATION_PPO_DIR, SB3Policy
    from .run_layouts import algo_key

    plant_kwargs(plant)  # first, so that a bad plant is refused before any run is read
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
    """Refuse a learned :class:`~agents.policy.SB3Policy` that cannot run in the comparison's env of its layout
    (``policy.env_kwargs``), before any episode: weights that are not finite, spaces that are not the env's."""
    import torch

    from aalc_gym.envs.jeffb import env_spaces
    from aalc_gym.envs.settings import EnvSettings

    bad = [name for name, p in policy.policy.state_dict().items() if torch.is_floating_point(p)
           and not torch.isfinite(p).all()]
    if bad:
        raise ValueError(f"{policy.source}: weights that are not finite (NaN or infinite) in "
                         f"{', '.join(bad[:5])}{', ...' if len(bad) > 5 else ''}")
    action_space, observation_space = env_spaces(EnvSettings(**{**gym.spec(ENV_ID).kwargs, **policy.env_kwargs}))
    for what, ours, env in (("observations", policy.policy.observation_space, observation_space),
                            ("actions", policy.policy.action_space, action_space)):
        if ours.shape != env.shape:
            raise ValueError(f"{policy.source}: the policy has {what} of shape {ours.shape}, the env of its run "
                             f"({ENV_ID}, {policy.env_kwargs or 'default layout'}) {env.shape}")


def step_s() -> float:
    """The control step of the comparison's env, s: the shortest sea time a comparison can run."""
    from aalc_gym.envs.settings import EnvSettings

    return float(EnvSettings(**gym.spec(ENV_ID).kwargs).dt_s)


def compare_to_files(out: str | Path, runs: list[str | Path], sea_time_s: float = DEFAULT_SEA_TIME_S,
                     conditions: list[Condition] | None = None, algo: str | None = None,
                     progress: bool = False, plant: str = "ideal") -> str:
    """Compare the default controllers and the learned ``runs`` (``algo``: their algorithm if not the
    folders' own) over ``conditions`` (Table 2 by default) on ``plant`` and write the outputs to ``out``; returns
    the Markdown table."""
    comp = compare(default_controllers(runs, algo=algo, plant=plant), conditions or table2_conditions(), sea_time_s,
                   progress=progress, plant=plant)
    return write_outputs(comp, out)
