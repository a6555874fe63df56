"""stable-baselines3 ``VecEnv`` over the batched :class:`~aalc_gym.envs.vector.JeffBVectorEnv`.

```python
import gymnasium as gym
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

import aalc_gym
from aalc_gym.envs.sb3 import SB3VecEnv

envs = gym.make_vec("aalc_gym/JeffB-v1", num_envs=64, vectorization_mode="vector_entry_point")
venv = VecNormalize(VecMonitor(SB3VecEnv(envs)))
venv.seed(0)  # sub-env i: seed 0 + i, as make_vec_env seeds its envs
model = PPO("MlpPolicy", venv).learn(100_000)
```

SB3 resets an env in the step that ends its episode; the adapter does so for every sub-env at once (their
episodes end together), with ``terminal_observation`` and ``TimeLimit.truncated`` in each sub-env's info
dict. The physical infos (bow acceleration, relative bow motion, ...) stay out of SB3's per-env dicts, which
would cost a dict per sub-env and key per step: :attr:`SB3VecEnv.last_info` holds the last step's info
arrays instead, for long evaluation records.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from .vector import JeffBVectorEnv


class SB3VecEnv(VecEnv):
    """SB3's ``VecEnv`` interface on a :class:`~aalc_gym.envs.vector.JeffBVectorEnv` (see the module docstring)."""

    def __init__(self, envs: gym.vector.VectorEnv):
        if not isinstance(envs.unwrapped, JeffBVectorEnv):
            raise TypeError(f"SB3VecEnv needs a JeffBVectorEnv, got {type(envs.unwrapped).__name__}")
        self.envs = envs.unwrapped
        super().__init__(self.envs.num_envs, self.envs.single_observation_space, self.envs.single_action_space)
        self.last_info: dict[str, np.ndarray] = {}
        """The Gymnasium info arrays of the last transition (or reset): a step that ends the episodes keeps
        its own, not the next episodes' reset info."""
        self._actions: np.ndarray | None = None

    def reset(self):
        seeds = [s for s in self._seeds if s is not None]
        if 0 < len(seeds) < self.num_envs:
            raise TypeError(f"the sub-envs reset together: seed every sub-env or none, got {self._seeds}")
        options = self._options[0] if self._options else None
        if any(o != options for o in self._options):
            raise ValueError("the sub-envs reset together: give every sub-env the same options")
        obs, self.last_info = self.envs.reset(seed=seeds or None, options=options or None)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("call step_async() before step_wait()")
        obs, reward, terminated, truncated, self.last_info = self.envs.step(self._actions)
        done = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if done.any():  # every sub-env's episode ends on this step: reset them all now, as SB3 expects
            for i, info in enumerate(infos):
                info["terminal_observation"] = obs[i]
                info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            obs, _ = self.envs.reset()
        return obs, reward.astype(np.float32), done, infos

    def close(self) -> None:
        self.envs.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The vector env's attribute, once per sub-env in ``indices``."""
        return [getattr(self.envs, attr_name)] * len(list(self._get_indices(indices)))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise NotImplementedError("the sub-envs share their settings: make a new JeffBVectorEnv instead")

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs):
        raise NotImplementedError("the sub-envs are one batched env: call SB3VecEnv.envs directly")

    def env_is_wrapped(self, wrapper_class, indices: VecEnvIndices = None) -> list[bool]:
        return [False] * len(list(self._get_indices(indices)))
