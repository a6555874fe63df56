"""BatchStepper.step_one, the single env's step on Python floats, against the batch step of the same craft: the
same rewards, contact flags, reward terms, observations and states, to the last bit."""

import numpy as np
import pytest

from aalc_gym.envs.episode import draw_episode
from aalc_gym.envs.settings import EnvSettings
from aalc_gym.envs.stepper import BatchStepper

STEPS = 200


def started_pair(settings):
    """Two steppers of one craft on the same episode."""
    episode = draw_episode(settings, np.random.default_rng(5), None)
    pair = BatchStepper(settings, 1), BatchStepper(settings, 1)
    for stepper in pair:
        stepper.start([episode])
    return pair


@pytest.mark.parametrize("kwargs", [
    {"sea_state": 4},  # contacts happen
    {"sea_state": 3, "n_compartments": 4, "rate_limit_pa_s": 4000.0, "history_steps": 3},
    {"sea_state": 3, "actuator": "nonlinear", "sensor_noise_scale": 1.0, "sensor_delay_steps": 2},
])
def test_step_one_is_the_batch_step_bit_for_bit(kwargs):
    settings = EnvSettings(**kwargs)
    single, batch = started_pair(settings)
    actions = np.random.default_rng(1).uniform(-1.2, 1.2, (STEPS, settings.n_compartments)).astype(np.float32)
    contacts = 0
    for a in actions:
        reward, contact = single.step_one(a)
        rewards, contact_flags = batch.step(a[None])
        assert type(reward) is float and type(contact) is bool
        assert np.float64(reward).tobytes() == rewards.tobytes() and contact == contact_flags[0]
        terms, batch_terms = single.reward_terms(), batch.reward_terms()
        assert terms.keys() == batch_terms.keys()
        for name, value in terms.items():
            assert type(value) is float and np.float64(value).tobytes() == batch_terms[name].tobytes(), name
        assert sum(terms.values()) == pytest.approx(reward, abs=1e-12)
        assert single.observation().tobytes() == batch.observation().tobytes()
        assert single.state.tobytes() == batch.state.tobytes()
        assert single.measured_state.tobytes() == batch.measured_state.tobytes()
        contacts += contact
    if kwargs.get("sea_state") == 4:
        assert contacts > 0  # the contact penalty's path is exercised


def test_step_one_checks_its_action_and_its_batch():
    settings = EnvSettings(max_duration_seconds=0.1)  # two steps
    single, _ = started_pair(settings)
    with pytest.raises(ValueError, match=r"action shape \(1, 2\) != expected \(2,\)"):
        single.step_one(np.zeros((1, 2)))
    with pytest.raises(ValueError, match="NaN or infinite"):
        single.step_one(np.array([0.0, np.inf]))
    with pytest.raises(TypeError, match="real numbers"):
        single.step_one(np.array([True, False]))
    single.step_one(np.zeros(2))
    single.step_one([0.5, -0.5])
    with pytest.raises(RuntimeError, match="reset first"):
        single.step_one(np.zeros(2))
    with pytest.raises(RuntimeError, match="single craft"):
        BatchStepper(settings, 2).step_one(np.zeros(2))
