"""The episode set-up on one BLAS thread (aalc_gym.envs.blas): the same bits as on the process's threads, and
the thread count restored after."""

import gymnasium as gym
import numpy as np
import pytest

import aalc_gym  # noqa: F401  (registers the ids)
from aalc_gym.envs import blas
from aalc_gym.envs.blas import one_blas_thread

threadpoolctl = pytest.importorskip("threadpoolctl")


def blas_threads() -> list[int]:
    return [info["num_threads"] for info in threadpoolctl.threadpool_info() if info["user_api"] == "blas"]


def test_the_limit_holds_inside_and_is_restored_after():
    before = blas_threads()
    with one_blas_thread():
        inside = blas_threads()
    assert inside == [1] * len(before)
    assert blas_threads() == before


@pytest.mark.parametrize("env_id", ["aalc_gym/JeffBTrain-v1", "aalc_gym/JeffBValveRandom-v1"])
def test_resets_on_one_thread_are_those_on_the_process_threads(env_id, monkeypatch):
    """The same seeds give bit-identical set-ups, observations and steps with and without the limit (a
    drawn craft's set-up goes through scipy's expm and the batch FRFs)."""
    runs = []
    for limited in (True, False):
        if not limited:
            monkeypatch.setattr(blas, "_controller", lambda: None)
        envs = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
        obs, _ = envs.reset(seed=11)
        steps = [envs.step(np.full((3, envs.single_action_space.shape[0]), 0.3))[0] for _ in range(3)]
        phi = [e.setup.dynamics.discrete.phi for e in envs.unwrapped.episodes]
        runs.append((obs, steps, phi, [e.setup.transfer.channels for e in envs.unwrapped.episodes]))
    (obs_a, steps_a, phi_a, ch_a), (obs_b, steps_b, phi_b, ch_b) = runs
    np.testing.assert_array_equal(obs_a, obs_b)
    for x, y in zip(steps_a + phi_a + ch_a, steps_b + phi_b + ch_b, strict=True):
        np.testing.assert_array_equal(x, y)
