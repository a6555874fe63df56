"""The comparison's batched path (every episode of a condition in one vector env) against its single-env path,
controller by controller, and the commands it records: the applied ones."""

import multiprocessing

import gymnasium as gym
import numpy as np
import pytest

from agents.controllers.clairvoyant import Clairvoyant
from agents.controllers.controller import Controller, Passive
from agents.controllers.lqr import LQR, ProbeLQR
from agents.controllers.policy import PRETRAINED_DIR, PRETRAINED_IMITATION_PPO_DIR, SB3Policy
from agents.evaluation.comparison import compare
from agents.evaluation.rollouts import ENV_ID, Condition, Records, _context, run_episodes, start_workers

SEA_STATE_4 = Condition(3, 30.0, 4, "design", 1.98, 8.8)  # saturates the actuators
SEEDS = [5, 6, 7]
EPISODE_S = 4.0

CONTROLLERS = {
    "passive": Passive,
    "lqr": LQR,
    "probe_lqr": ProbeLQR,
    "ppo": lambda: SB3Policy.from_run(PRETRAINED_DIR, name="ppo"),
    "imitation_ppo": lambda: SB3Policy.from_run(PRETRAINED_IMITATION_PPO_DIR, name="imitation_ppo"),
    "clairvoyant": Clairvoyant,
}


def assert_same_records(batch: Records, single: Records, rtol: float = 1e-9) -> None:
    """Every per-step record equal to ``rtol`` of its largest value, the flags exactly, the metrics to ``rtol``."""
    for key in ("heave_m", "pitch_deg", "bow_accel_g", "rel_bow_motion_m", "command", "cost", "contact_cost"):
        b, s = getattr(batch, key), getattr(single, key)
        assert b.shape == s.shape, key
        np.testing.assert_allclose(b, s, rtol=0, atol=rtol * max(np.abs(s).max(), 1e-300), err_msg=key)
    np.testing.assert_array_equal(batch.contact, single.contact)
    assert (batch.clearance_m, batch.episode_steps, batch.dt_s) == (single.clearance_m, single.episode_steps,
                                                                   single.dt_s)
    for key, value in single.significant().items():
        assert batch.significant()[key] == pytest.approx(value, rel=rtol, abs=1e-300), key


@pytest.mark.parametrize("name", CONTROLLERS)
def test_batched_rollout_equals_single_env_rollouts(name):
    make = CONTROLLERS[name]
    controller = make()
    assert controller.batched
    batch = run_episodes(controller, SEA_STATE_4, SEEDS, EPISODE_S)
    single = run_episodes(make(), SEA_STATE_4, SEEDS, EPISODE_S, batched=False)
    assert batch.heave_m.shape == (len(SEEDS) * 80,)
    assert batch.contact.any() and np.abs(batch.command).max() > 0.999 or name == "passive"
    assert_same_records(batch, single)


class Alternating(Controller):
    """Full command, sign alternating every step, in an env with a rate limit: a controller that cannot batch."""

    name = "alternating"
    env_kwargs = {"rate_limit_pa_s": 2e3}

    def reset(self, env: gym.Env) -> None:
        self.sign = 1.0

    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        self.sign = -self.sign
        return np.full(env.action_space.shape, -self.sign, np.float32)


def test_records_hold_the_applied_command_and_unbatched_controllers_run_one_env_at_a_time():
    """Under a rate limit the command recorded is the rate-limited one the craft got, not the one requested."""
    env = gym.make(ENV_ID, **Alternating.env_kwargs)
    env.reset(seed=0, options=SEA_STATE_4.reset_options)
    step = env.unwrapped.control_model().command_slew_per_step
    assert 0 < step < 0.5
    records = run_episodes(Alternating(), SEA_STATE_4, SEEDS, EPISODE_S)
    command = records.command.reshape(len(SEEDS), -1, 2)
    np.testing.assert_allclose(command[:, 0], step, rtol=1e-12)  # from 0 towards +1 by one step
    np.testing.assert_allclose(np.abs(np.diff(command, axis=1)), step, rtol=1e-9)
    assert np.abs(command).max() < 2 * step  # the requested +-1 never reached
    with pytest.raises(NotImplementedError, match="one env at a time"):
        run_episodes(Alternating(), SEA_STATE_4, SEEDS, EPISODE_S, batched=True)


def test_vector_env_declares_each_sub_env_s_control_model():
    envs = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(RuntimeError, match="reset"):
        envs.unwrapped.control_model()
    envs.reset(seed=3, options={"speed_kn": 35.0})
    env = gym.make(ENV_ID)
    env.reset(seed=4, options={"speed_kn": 35.0})
    vector, single = envs.unwrapped.control_model(1), env.unwrapped.control_model()
    np.testing.assert_array_equal(vector.discrete.phi, single.discrete.phi)
    assert (vector.passive_std, vector.clearance_m, vector.max_steps, vector.sea) == (
        single.passive_std, single.clearance_m, single.max_steps, single.sea)
    with pytest.raises(ValueError, match=r"index must be an integer \[0, 1\], got 2"):
        envs.unwrapped.control_model(2)


def test_workers_take_many_policies():
    """Thirty policies (about 400 tensors) reach the workers: by value, not as file descriptors of shared memory,
    of which a fork server passes at most 256."""
    policies = [SB3Policy.from_run(PRETRAINED_DIR, name=f"ppo_{i}") for i in range(30)]
    assert sum(len(p.policy.state_dict()) for p in policies) > 256
    comp = compare([Passive(), *policies], [SEA_STATE_4], EPISODE_S / 10, workers=2)
    costs = {comp.results[0][p.name]["cost"] for p in policies}
    assert len(costs) == 1 and costs.pop() < 1  # the same policy, better than passive


@pytest.mark.parametrize("start_method", ["forkserver", "spawn"])
def test_worker_processes_give_the_records_of_one_process(start_method, monkeypatch):
    """The rollouts shared by two workers (forked from a server where the platform has one, else spawned), each
    with its own copy of the controllers, against this process's: the same arithmetic (one BLAS thread in
    both), so the same records to the last bits; ``workers`` out of range is refused before any rollout."""
    if start_method not in multiprocessing.get_all_start_methods():
        pytest.skip(f"no {start_method} on this platform")
    if start_method == "spawn":  # as on a platform without a fork server
        monkeypatch.setattr(multiprocessing, "get_all_start_methods", lambda: ["spawn"])
    assert _context().get_start_method() == start_method
    start_workers()
    controllers = [Passive(), ProbeLQR(), CONTROLLERS["ppo"](), Clairvoyant()]
    conditions = [SEA_STATE_4, Condition(1, 40.0, 3, "design", 1.22, 7.0)]
    here = compare(controllers, conditions, 2 * EPISODE_S)
    shared = compare(controllers, conditions, 2 * EPISODE_S, workers=2)
    for a, b in zip(shared.results, here.results, strict=True):
        assert a == {name: pytest.approx(metrics, rel=1e-15, abs=1e-300) for name, metrics in b.items()}
    for a, b in zip(shared.records, here.records, strict=True):
        assert list(a) == list(b)
        for name in a:
            assert_same_records(a[name], b[name], rtol=1e-15)
    with pytest.raises(ValueError, match=r"workers must be .*\[1, 1024\], got 0"):
        compare(controllers, conditions, EPISODE_S, workers=0)
