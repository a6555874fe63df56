"""N JEFF(B) crafts stepped together in one batched numpy operation: the native vector env of the ids."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..validation import integer
from . import bounds
from .blas import one_blas_thread
from .control import ControlModel, control_model
from .episode import draw_episodes
from .jeffb import env_spaces
from .settings import EnvSettings
from .stepper import BatchStepper


class JeffBVectorEnv(VectorEnv):
    """``num_envs`` sub-envs of :class:`~aalc_gym.envs.jeffb.JeffBEnv` (same arguments, dynamics, waves,
    observation, reward and info: see its manual), stepped as one batch.

    ```python
    import gymnasium as gym
    import aalc_gym

    envs = gym.make_vec("aalc_gym/JeffB-v1", num_envs=1024, vectorization_mode="vector_entry_point")
    obs, info = envs.reset(seed=0)  # obs (1024, 9) float32; sub-env i is JeffBEnv reset with seed 0 + i
    obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
    ```

    * **Seeds**: ``reset(seed=s)`` seeds sub-env i with ``s + i`` (as Gymnasium's ``SyncVectorEnv`` and
      SB3's ``make_vec_env`` do), or with ``s[i]`` for a list. Sub-env i then reproduces
      ``JeffBEnv(**kwargs).reset(seed=s + i)`` step by step, and its later episodes continue from the same
      generator as the single env's later resets.
    * **Episodes and autoreset** (``AutoresetMode.NEXT_STEP``, Gymnasium's default): episodes never
      terminate and all last ``max_duration_seconds``, so the sub-envs run in lock-step and truncate on the
      same step. The step after that resets every sub-env from its own generator (actions ignored;
      reward 0, terminated and truncated False; the reset info). ``reset(options=...)`` applies the
      options to every sub-env; autoresets use the constructor's settings, as in ``SyncVectorEnv``.
    * **Episode length**: ``max_duration_seconds``, cut to ``max_episode_steps`` if that is shorter (the
      registered value is the id's episode length), as ``gymnasium.make``'s ``TimeLimit`` cuts the single env.
    * **Info**: the single env's keys as arrays over the sub-envs (``pressures_pa`` (N, n)), each with its
      ``_key`` mask (all True); the reset info adds ``speed_kn``, ``condition``, ``clearance_m``, ``hs_m``
      and ``tp_s`` (and ``model_parameters``, a dict of arrays with their masks, when the crafts are drawn or
      given).
    * **Observations** are a transposed (Fortran-ordered) view of a fresh (n + 7 + n_c + 2 H, N) array.
    * **Memory**: the episodes' wave record, max_steps x 6 float32 per sub-env (28.8 kB for 60 s of sea
      time, 4.8 kB per further second), reported by :attr:`bytes_per_env`.
    * **Cost**: sub-envs that share speed and condition (``JeffB-v1``) share one matrix product per step and
      one cached episode set-up; each reset synthesises every sub-env's waves by FFT. A speed drawn from a
      range (``JeffBRandom-v1``, ``JeffBTrain-v1``) gives every sub-env its own model at each reset: the
      set-ups of all the sub-envs are built in one batch (:func:`~aalc_gym.envs.episode.draw_episodes`:
      one matrix exponential call, the passive sigmas and wave transfers on stacked arrays, the records
      synthesised together; :mod:`aalc_gym.batch_setup`), the same set-ups to rounding as one env's. With
      ``setup_bank`` B the set-ups are drawn from the B built once, their spectra prepared once, and a reset
      is the wave synthesis (see :class:`~aalc_gym.envs.jeffb.JeffBEnv`'s ``setup_bank``).
      ``python benchmarks/throughput.py --autoreset`` prints the env-steps/s with these resets.
    * No rendering: render a :class:`~aalc_gym.envs.jeffb.JeffBEnv` with the same seed.

    For stable-baselines3, wrap it in :class:`~aalc_gym.envs.sb3.SB3VecEnv`.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, render_mode: str | None = None, max_episode_steps: int | None = None,
                 **kwargs):
        if render_mode is not None:
            raise ValueError("JeffBVectorEnv does not render; render a JeffBEnv with the same seed")
        self.settings = EnvSettings.from_arguments(kwargs)
        """The settings every sub-env shares (:class:`~aalc_gym.envs.settings.EnvSettings`)."""
        sensor_channels = self.settings.n_compartments + 6 if self.settings.sensor_noise_scale > 0 else 0
        self.num_envs = bounds.num_envs(num_envs, self.settings.max_steps, sensor_channels)
        self.render_mode = None
        self.single_action_space, self.single_observation_space = env_spaces(self.settings)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.max_steps = self.settings.max_steps
        if max_episode_steps is not None:  # gymnasium.make_vec passes the id's, as gymnasium.make adds a TimeLimit
            self.max_steps = min(self.max_steps, integer("max_episode_steps", max_episode_steps, 1))
        self._stepper = BatchStepper(self.settings, self.num_envs)
        self._generators: list[np.random.Generator] | None = None
        self._autoreset = False
        self._masks: dict[str, np.ndarray] = {}
        self.episodes: list = []
        """The current episode of each sub-env (:class:`~aalc_gym.envs.episode.Episode`)."""

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None:
            if isinstance(seed, (list, tuple, np.ndarray)):
                seeds = [integer(f"seed[{i}]", s, 0) for i, s in enumerate(seed)]
            else:
                seeds = [integer("seed", seed, 0) + i for i in range(self.num_envs)]
            if len(seeds) != self.num_envs:
                raise ValueError(f"need {self.num_envs} seeds, got {len(seeds)}")
            self._generators = [seeding.np_random(s)[0] for s in seeds]
        elif self._generators is None:
            self._generators = [seeding.np_random()[0] for _ in range(self.num_envs)]
        return self._start(options)

    def _start(self, options: dict[str, Any] | None) -> tuple[np.ndarray, dict[str, Any]]:
        assert self._generators is not None  # made by reset
        with one_blas_thread():
            self.episodes = draw_episodes(self.settings, self._generators, options)
            self._stepper.start(self.episodes)
        self._autoreset = False
        info: dict[str, Any] = self._info(np.zeros(self.num_envs, bool))
        extras = [e.reset_info() for e in self.episodes]
        for key, first in extras[0].items():
            if isinstance(first, dict):  # model_parameters: a dict of arrays over the sub-envs, as reward_terms
                nested: dict[str, Any] = {name: np.array([extra[key][name] for extra in extras]) for name in first}
                nested.update({"_" + name: self._mask(name) for name in first})
                info[key] = nested
            else:
                info[key] = np.array([extra[key] for extra in extras])
            info["_" + key] = self._mask(key)
        return self._stepper.observation(), info

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self._generators is None:
            raise RuntimeError("call reset() before step()")
        if self._autoreset:
            obs, reset_info = self._start(None)
            false = np.zeros(self.num_envs, bool)
            return obs, np.zeros(self.num_envs), false, false.copy(), reset_info
        reward, contact = self._stepper.step(actions)
        self._autoreset = self._stepper.k >= self.max_steps
        info: dict[str, Any] = self._info(contact)
        terms: dict[str, Any] = self._stepper.reward_terms()
        terms.update({"_" + key: self._mask(key) for key in list(terms)})
        info["reward_terms"], info["_reward_terms"] = terms, self._mask("reward_terms")
        return (self._stepper.observation(), reward, np.zeros(self.num_envs, bool),
                np.full(self.num_envs, self._autoreset), info)

    def _info(self, contact: np.ndarray) -> dict[str, np.ndarray]:
        info = self._stepper.info(contact)
        info.update({"_" + key: self._mask(key) for key in list(info)})
        return info

    def _mask(self, key: str) -> np.ndarray:
        """The all-True ``_key`` mask of an info key (one read-only array per key)."""
        if key not in self._masks:
            mask = np.ones(self.num_envs, bool)
            mask.setflags(write=False)
            self._masks[key] = mask
        return self._masks[key]

    @property
    def state(self) -> np.ndarray:
        """(N, n_x) the sub-envs' continuous states (see :attr:`JeffBEnv.state`)."""
        return self._stepper.state

    @property
    def command(self) -> np.ndarray:
        """(N, n) the sub-envs' commands applied in the last step (see :attr:`JeffBEnv.command`)."""
        return self._stepper.command

    @property
    def time_s(self) -> float:
        """Sea time since the sub-envs' reset, s (they run in lock-step)."""
        return self._stepper.k * self.settings.dt_s

    def control_model(self, index: int = 0, true_plant: bool = False) -> ControlModel:
        """The :class:`~aalc_gym.envs.control.ControlModel` of sub-env ``index``'s episode, of the nominal craft
        or with ``true_plant`` of the episode's true one (see :meth:`JeffBEnv.control_model`)."""
        if not self.episodes:
            raise RuntimeError("call reset() before control_model()")
        e = self.episodes[integer("index", index, 0, self.num_envs - 1)]
        return control_model(e.setup if true_plant else e.nominal_setup, self.settings)

    @property
    def measured_state(self) -> np.ndarray:
        """(N, n_x) the sub-envs' states as their sensors measure them (see :attr:`JeffBEnv.measured_state`)."""
        return self._stepper.measured_state

    @property
    def bytes_per_env(self) -> float:
        """Memory of the per-episode arrays (wave record, state, per-craft constants) per sub-env, bytes."""
        return self._stepper.nbytes / self.num_envs
