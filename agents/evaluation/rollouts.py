"""The comparison's episodes: its conditions (Table 2 rows or given ones), the records of a controller's
episodes in a condition (:class:`Records`), and their rollouts, in the vector env or one env at a time, in this
process or in a pool of workers (:func:`rollouts`)."""

from __future__ import annotations

import multiprocessing
import pickle
import signal
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

import aalc_gym  # noqa: F401  (registers the env ids)
from aalc_gym.craft import CONDITIONS, Craft
from aalc_gym.envs.bounds import TP_RANGE_S, speed
from aalc_gym.envs.control import ControlModel
from aalc_gym.presets import SEA_STATES
from aalc_gym.table2 import RUNS
from aalc_gym.validation import integer, number, one_of, real

from ..controllers.controller import Controller, batch, single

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
        speed_kn, hs, tp = (number(name, p) for name, p in zip(("speed", "Hs", "Tp"), parts[:3], strict=True))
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



STEP_KEYS = ("heave_m", "pitch_deg", "bow_accel_g", "rel_bow_motion_m", "contact")
"""The info keys recorded at every step (with the cost, minus the reward, and the applied command)."""


def run_episodes(controller: Controller, condition: Condition, seeds: list[int], episode_s: float,
                 batched: bool | None = None, plant: dict[str, Any] | None = None) -> Records:
    """Roll ``controller`` out for one episode per seed in ``condition``, in the env made with the ``plant``'s
    arguments (:func:`agents.common.plants.plant_kwargs`; default: none, the ideal actuator) and the controller's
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


PRELOAD = ("agents.evaluation.rollouts", "torch", "stable_baselines3", "sb3_contrib")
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



def step_s() -> float:
    """The control step of the comparison's env, s: the shortest sea time a comparison can run."""
    from aalc_gym.envs.settings import EnvSettings

    return float(EnvSettings(**gym.spec(ENV_ID).kwargs).dt_s)
