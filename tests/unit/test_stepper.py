"""BatchStepper against a straightforward reference: x_{k+1} = phi x_k + gamma u_k + d_k, the outputs
y = C x + w, with d and w summed directly from the episode's wave components (float64), and the action path
(clipping to [-1, 1], the rate limit per step)."""

import numpy as np
import pytest

from aalc_gym.constants import GRAVITY_M_S2
from aalc_gym.envs.episode import draw_episode
from aalc_gym.envs.settings import EnvSettings
from aalc_gym.envs.stepper import BatchStepper
from aalc_gym.envs.task import output_matrix

STEPS = 80


def episodes(settings, n, seed=0):
    rng = np.random.default_rng(seed)
    return [draw_episode(settings, rng, None) for _ in range(n)]


def wave_sums(episode, steps):
    """(steps + 1, 4) d_k and (steps + 1, 2) w_k = [a_w (m/s^2), eta_B (m)] at t_k = k dt, and the passive
    steady state x_0 (4,), summed over the components."""
    s = episode.setup
    t = np.arange(steps + 1) * s.dynamics.discrete.dt_s
    phasor = s.components.amplitude_m * np.exp(1j * (np.outer(t, s.transfer.omega_e_rad_s) + episode.phase_rad))
    d = (phasor @ s.transfer.channels[:, :4]).real
    w = (phasor @ s.transfer.channels[:, 4:]).real
    return d, w, (phasor[0] @ s.transfer.initial_state).real


@pytest.mark.parametrize("n, speed_kn", [(1, 40.0), (3, (25.0, 50.0))])
def test_step_is_the_discrete_recursion(n, speed_kn):
    """One shared matrix (n = 1) and each craft's own (speeds drawn from a range); the float32 wave record
    holds 7 digits, so the states agree to 1e-5 of their scale."""
    settings = EnvSettings(speed_kn=speed_kn, sea_state=4)
    eps = episodes(settings, n)
    stepper = BatchStepper(settings, n)
    stepper.start(eps)
    actions = np.random.default_rng(1).uniform(-1.2, 1.2, (STEPS, n, settings.n_compartments))
    states, infos = [stepper.state], [stepper.info_values()]
    for a in actions:
        stepper.step(a)
        states.append(stepper.state)
        infos.append(stepper.info_values())
    states, infos = np.array(states), np.array(infos)  # (k, N, n_x), (k, n_x + 2, N)
    for i, e in enumerate(eps):
        dyn = e.setup.dynamics
        d, w, x0 = wave_sums(e, STEPS)
        x = np.zeros(dyn.discrete.phi.shape[0])
        x[:4] = x0
        expected = [x]
        for k in range(STEPS):
            x = dyn.discrete.phi @ x + dyn.discrete.gamma @ np.clip(actions[k, i], -1, 1)
            x[:4] += d[k]
            expected.append(x)
        expected = np.array(expected)
        scale = np.abs(expected).max(axis=0)
        assert np.abs(states[:, i] - expected).max(axis=0) / scale == pytest.approx(0, abs=1e-5)
        outputs = expected @ output_matrix(dyn).T + w  # a_B (m/s^2), s (m)
        got = np.stack([infos[:, -2, i] * GRAVITY_M_S2, infos[:, -1, i]], axis=1)
        assert np.abs(got - outputs).max(axis=0) / np.abs(outputs).max(axis=0) == pytest.approx(0, abs=1e-5)


def test_commands_superpose_exactly():
    """Two steppers on the same waves, one commanded and one passive, differ by phi, gamma alone: float64."""
    settings = EnvSettings(n_compartments=4)
    (e,) = episodes(settings, 1)
    active, passive = BatchStepper(settings, 1), BatchStepper(settings, 1)
    active.start([e])
    passive.start([e])
    phi, gamma = e.setup.dynamics.discrete.phi, e.setup.dynamics.discrete.gamma
    x = np.zeros(phi.shape[0])
    for a in np.random.default_rng(2).uniform(-1, 1, (STEPS, 1, 4)):
        active.step(a)
        passive.step(np.zeros_like(a))
        x = phi @ x + gamma @ a[0]
        np.testing.assert_allclose(active.state[0] - passive.state[0], x, rtol=1e-9, atol=1e-12 * np.abs(x).max())


@pytest.mark.parametrize("rate_limit_pa_s", [np.inf, 4000.0])
def test_action_path_clips_then_rate_limits(rate_limit_pa_s):
    settings = EnvSettings(rate_limit_pa_s=rate_limit_pa_s)
    eps = episodes(settings, 2)
    stepper = BatchStepper(settings, 2)
    stepper.start(eps)
    limit = rate_limit_pa_s * settings.dt_s / eps[0].setup.dynamics.max_pressure_pa  # fraction of dp_max per step
    previous = np.zeros((2, 2))
    for a in np.random.default_rng(3).uniform(-1.5, 1.5, (40, 2, 2)).astype(np.float32):
        stepper.step(a)
        expected = np.clip(np.clip(a, -1, 1), previous - limit, previous + limit)
        np.testing.assert_allclose(stepper.command, expected, rtol=1e-12, atol=1e-15)
        effort = settings.effort_weight * (expected**2).mean(axis=1)
        np.testing.assert_allclose(-stepper.reward_terms()["effort"], effort, rtol=1e-12)
        previous = stepper.command
    if rate_limit_pa_s == np.inf:
        assert (np.abs(stepper.command) == 1).any()  # the clip acted


def test_step_refuses_bad_actions_and_steps_past_the_end():
    settings = EnvSettings(max_duration_seconds=0.1)  # two steps
    stepper = BatchStepper(settings, 2)
    stepper.start(episodes(settings, 2))
    with pytest.raises(ValueError, match="action shape"):
        stepper.step(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="NaN or infinite"):
        stepper.step(np.array([[0.0, np.nan], [0.0, 0.0]]))
    with pytest.raises(TypeError, match="dtype"):
        stepper.step(np.array([["a", "b"], ["c", "d"]]))
    stepper.step(np.zeros((2, 2)))
    stepper.step(np.zeros((2, 2)))
    with pytest.raises(RuntimeError, match="reset first"):
        stepper.step(np.zeros((2, 2)))
