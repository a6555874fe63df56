"""The irregular-sea bow clearance H_c - trough depth, with the trough depth an env argument."""

import gymnasium as gym
import numpy as np
import pytest

import aalc_gym  # noqa: F401  (registers the ids)
from aalc_gym.envs import JeffBEnv


@pytest.mark.parametrize("ratio", [0.0, 0.313, 0.5, 0.7])
def test_clearance_is_cushion_height_minus_trough_depth(ratio):
    env = gym.make("aalc_gym/JeffB-v1", sea_state=3, trough_depth_ratio=ratio)
    _, info = env.reset(seed=0)
    assert info["clearance_m"] == pytest.approx(1.524 - ratio * info["hs_m"], rel=1e-12)


def test_default_trough_is_half_the_significant_height():
    _, info = JeffBEnv(sea_state=4).reset(seed=0)
    assert info["clearance_m"] == pytest.approx(1.524 - 1.98 / 2, rel=1e-12)


def test_regular_waves_keep_half_their_height():
    env = JeffBEnv(trough_depth_ratio=0.2)
    _, info = env.reset(seed=0, options={"waves": "regular", "wave_height_m": 0.7, "wavelength_m": 49.1})
    assert info["clearance_m"] == pytest.approx(1.524 - 0.35, rel=1e-12)


def test_shallower_trough_gives_fewer_contacts():
    """Same seed, same waves: a larger clearance can only remove contacts."""
    counts = []
    for ratio in (0.5, 0.3):
        env = JeffBEnv(speed_kn=30.0, sea_state=4, trough_depth_ratio=ratio, max_duration_seconds=30.0)
        env.reset(seed=1)
        counts.append(sum(env.step(np.zeros(2, np.float32))[4]["contact"] for _ in range(env.max_steps)))
    assert counts[0] > counts[1]


@pytest.mark.parametrize("ratio", [-0.1, 1.5, float("nan")])
def test_bad_trough_depth_ratio_raises(ratio):
    pattern = r"trough_depth_ratio must be (a finite number )?in \[0, 1\].*" + str(ratio)[:3]
    with pytest.raises(ValueError, match=pattern):
        JeffBEnv(trough_depth_ratio=ratio)


def test_trough_reaching_the_cushion_is_refused():
    env = JeffBEnv(trough_depth_ratio=1.0)
    with pytest.raises(ValueError, match=r"trough depth \(.*\) must stay below the cushion height 1.524 m, got 1.980"):
        env.reset(seed=0, options={"sea_state": 4})
