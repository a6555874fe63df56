"""The JAX backend (aalc_gym/envs/jax_env.py) against the numpy vector env: the same episode draws give the same
trajectories over whole episodes on every id, in float64 to rounding and in float32 within the bound measured;
and the functional API's shapes, jit and vmap."""

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

jax = pytest.importorskip("jax", reason="the JAX backend needs the jax extra (pip install aalc-gym[jax])")
import jax.numpy as jnp  # noqa: E402

import aalc_gym  # noqa: E402, F401
from aalc_gym.envs import ENV_IDS, jax_env  # noqa: E402

N_ENVS = 3

CASES = [(env_id, {}) for env_id in ENV_IDS] + [
    # what no id has: a sensor delay, the slow orifice valve with a drawn craft, a rate-limited ideal actuator on
    # four compartments observing its command, the memory's filters (of sensed and of exact signals)
    ("aalc_gym/JeffBValveNonlinear-v1", {"valve": "slow", "speed_kn": (30.0, 45.0), "model_error_band": 0.3,
                                         "sensor_noise_scale": 2.0, "sensor_delay_steps": 3, "history_steps": 4,
                                         "memory_channels": 6, "max_duration_seconds": 20.0}),
    ("aalc_gym/JeffB-v1", {"n_compartments": 4, "rate_limit_pa_s": 20_000.0, "observe_command": True,
                           "sensor_delay_steps": 2, "memory_channels": 3, "memory_time_constant_s": 2.0,
                           "max_duration_seconds": 20.0}),
]
CASE_IDS = [env_id.split("/")[1] + ("+" if kwargs else "") for env_id, kwargs in CASES]
FAST = {"float64": ("JeffBTrain-v1", "JeffBValveNonlinear-v1+", "JeffB-v1+"), "float32": ("JeffBTrain-v1",)}
"""The cases run by default; the other ids' whole episodes are marked slow."""


def cases(kind: str) -> list:
    return [pytest.param(*case, id=name, marks=() if name in FAST[kind] else pytest.mark.slow)
            for case, name in zip(CASES, CASE_IDS, strict=True)]


def numpy_episode(env_id: str, kwargs: dict, seed: int):
    """A whole episode of N_ENVS sub-envs of the numpy vector env under seeded random actions: its episodes, the
    wave record it synthesised (max_steps, 6, N), the reset observation, and per step the actions, observations,
    rewards, contact flags and truncations."""
    steps = {"max_episode_steps": None} if kwargs else {}  # the settings' episode length, not the id's
    envs = gym.make_vec(env_id, num_envs=N_ENVS, vectorization_mode="vector_entry_point", **steps, **kwargs)
    obs0, _ = envs.reset(seed=seed)
    stepper = envs.unwrapped._stepper
    record = stepper._record.copy()  # read before the steps, for the JAX steps from the same record
    rng = np.random.default_rng(seed)
    rows: dict[str, list] = {"action": [], "obs": [], "reward": [], "contact": [], "truncated": []}
    for _ in range(stepper.max_steps):
        action = rng.uniform(-1.2, 1.2, (N_ENVS, stepper.n_u))
        obs, reward, terminated, truncated, info = envs.step(action)
        assert not terminated.any()
        for key, value in zip(rows, (action, obs, reward, info["contact"], truncated), strict=True):
            rows[key].append(value)
    return envs.unwrapped, record, obs0, {key: np.stack(value) for key, value in rows.items()}


def jax_episode(env, record, full_synthesis: bool):
    """The JAX env's episode of the numpy env's set-ups, phases, sensor draws and actions (vmapped over the
    sub-envs, the steps in one lax.scan); from the numpy record and initial values, or with ``full_synthesis``
    from its own synthesis of the same phases."""
    setups = [e.setup for e in env.episodes]
    shared = all(s is setups[0] for s in setups)
    params = jax_env.params_of(env.settings, setups[:1] if shared else setups)
    index = np.zeros(N_ENVS, np.int32) if shared else np.arange(N_ENVS, dtype=np.int32)
    phase = np.zeros((N_ENVS, params.components + 1), np.float32)  # and one past them: the bins without one
    for i, e in enumerate(env.episodes):
        phase[i, : e.phase_rad.size] = e.phase_rad
    n_channels = params.n_x + 2
    errors = np.stack([np.zeros((params.max_steps + 2, n_channels), np.float32) if e.sensor_errors is None
                       else e.sensor_errors for e in env.episodes], axis=1)  # (max_steps + 2, N, n_x + 2)
    synthesised, initial = jax.vmap(jax_env.synthesise, (None, 0, 0))(params, index, phase[:, :-1])
    if not full_synthesis:  # numpy's record, and its values at t = 0 by numpy's float32 cos and sin
        start = np.asarray(params.bank.start)[index]  # (N, 6, B + F)
        at_slots = np.take_along_axis(phase, np.asarray(params.bank.slot)[index], 1)[:, None]
        initial = (np.cos(at_slots) * start.real - np.sin(at_slots) * start.imag).sum(axis=2)
        synthesised = np.moveaxis(record, 2, 0)
    obs0, state = jax.vmap(jax_env.start, (None, 0, 0, 0, 0))(params, index, synthesised, initial,
                                                              errors[:2].swapaxes(0, 1))
    advance = jax.vmap(jax_env.advance, (None, 0, 0, 0))

    def one(state, inputs):
        obs, state, reward, contact = advance(params, state, *inputs)
        return state, (obs, reward, contact)

    return obs0, synthesised, one, state, errors[2:]


@pytest.mark.parametrize(("env_id", "kwargs"), cases("float64"))
def test_float64_trajectories_equal_the_numpy_envs_to_rounding(env_id, kwargs):
    env, record, obs0, rows = numpy_episode(env_id, kwargs, seed=11)
    with jax.enable_x64(True):
        jax_obs0, _, one, state, errors = jax_episode(env, record, full_synthesis=False)
        _, (obs, reward, contact) = jax.lax.scan(one, state, (jnp.asarray(rows["action"]), jnp.asarray(errors)))
        assert reward.dtype == jnp.float64
    # the observations are float32 roundings of values equal to ~1e-14: at most one float32 step apart
    np.testing.assert_allclose(jax_obs0, obs0, rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(obs, rows["obs"], rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(reward, rows["reward"], rtol=1e-9)
    np.testing.assert_array_equal(contact, rows["contact"])
    assert rows["truncated"][-1].all() and not rows["truncated"][:-1].any()


@pytest.mark.parametrize(("env_id", "kwargs"), cases("float32"))
def test_float32_trajectories_with_the_jax_synthesis_agree_within_the_measured_bound(env_id, kwargs):
    """float32 throughout and the record by XLA's FFT: measured over these episodes at most 3.1e-6 apart in the
    observations, 1.0e-5 in the rewards (3.7e-5 relative) and no contact flag different; asserted at 1e-5, 5e-5
    and 1e-4."""
    env, record, obs0, rows = numpy_episode(env_id, kwargs, seed=11)
    jax_obs0, synthesised, one, state, errors = jax_episode(env, record, full_synthesis=True)
    # the records of the same phases, numpy's and XLA's float32 FFTs: measured 2.2e-7 of the largest value apart
    scale = np.abs(record).max()
    np.testing.assert_allclose(np.moveaxis(np.asarray(synthesised), 0, 2), record, rtol=0, atol=2e-6 * scale)
    _, (obs, reward, contact) = jax.lax.scan(one, state, (jnp.asarray(rows["action"], jnp.float32),
                                                          jnp.asarray(errors)))
    assert obs.dtype == reward.dtype == jnp.float32
    np.testing.assert_allclose(jax_obs0, obs0, atol=1e-5)
    np.testing.assert_allclose(obs, rows["obs"], rtol=0, atol=1e-5)
    np.testing.assert_allclose(reward, rows["reward"], rtol=1e-4, atol=5e-5)
    np.testing.assert_array_equal(contact, rows["contact"])


@pytest.mark.parametrize("env_id", ["aalc_gym/JeffBValveRandom-v1", "aalc_gym/JeffBTrain-v1"])
def test_reset_and_step_jit_and_vmap_in_gymnax_shape(env_id):
    params = jax_env.make_params(env_id, bank_size=8, seed=0)
    single = gym.make(env_id).unwrapped
    n_obs, n_u = single.observation_space.shape[0], single.action_space.shape[0]
    assert params.bank.step.shape[0] == 8 and params.n_obs == n_obs
    keys = jax.random.split(jax.random.key(3), 5)
    reset = jax.jit(jax.vmap(jax_env.reset, (0, None)))
    step = jax.jit(jax.vmap(jax_env.step, (0, 0, 0, None)))
    obs, state = reset(keys, params)
    assert obs.shape == (5, n_obs) and obs.dtype == jnp.float32
    assert state.record.shape == (5, params.max_steps, 6) and state.k.shape == (5,)
    assert ((state.index >= 0) & (state.index < 8)).all()
    again, _ = reset(keys, params)
    np.testing.assert_array_equal(obs, again)  # the same keys, the same episodes
    actions = jnp.zeros((5, n_u))
    obs, state, reward, done, info = step(keys, state, actions, params)
    assert obs.shape == (5, n_obs) and reward.shape == done.shape == info["contact"].shape == (5,)
    assert not done.any() and not info["terminated"].any()
    assert np.isfinite(obs).all() and (np.asarray(reward) < 0).all()
    one_obs, one_state = jax_env.reset(keys[0], params)  # the unbatched functions, unjitted
    assert one_obs.shape == (n_obs,)
    assert jax_env.step(keys[0], one_state, jnp.zeros(n_u), params)[0].shape == (n_obs,)


def test_episodes_truncate_after_max_steps():
    params = jax_env.make_params("aalc_gym/JeffB-v1", bank_size=2)
    assert params.bank.step.shape[0] == 1  # a fixed condition: one set-up, the numpy env's distribution
    key = jax.random.key(0)
    _, state = jax_env.reset(key, params)

    def one(state, key):
        _, state, _, done, _ = jax_env.step(key, state, jnp.zeros(params.n_u), params)
        return state, done

    _, done = jax.jit(lambda s: jax.lax.scan(one, s, jax.random.split(key, params.max_steps)))(state)
    assert done[-1] and not done[:-1].any()


def test_the_numpy_path_does_not_import_jax():
    code = ("import sys, gymnasium as gym, aalc_gym; env = gym.make('aalc_gym/JeffBValveRandom-v1'); "
            "env.reset(seed=0); env.step(env.action_space.sample()); print('jax' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


@pytest.mark.parametrize("env_id", ["aalc_gym/JeffBTrain-v1", "aalc_gym/JeffB-v1"])  # with a history, without
def test_reset_batch_is_the_vmapped_reset(env_id):
    params = jax_env.make_params(env_id, bank_size=4)
    keys = jax.random.split(jax.random.key(1), 5)
    vmapped = jax.jit(jax.vmap(jax_env.reset, (0, None)))(keys, params)
    batched = jax.jit(lambda k: jax_env.reset_batch(k, params, batch_size=2))(keys)
    jax.tree.map(lambda a, b: np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-7), vmapped, batched)


def test_the_gymnasium_vector_env_runs_the_jax_functions_and_autoresets():
    envs = jax_env.JaxVectorEnv({"max_duration_seconds": 1.0}, num_envs=3, bank_size=1)  # 20 steps an episode
    obs, _ = envs.reset(seed=5)
    assert obs.shape == (3, envs.params.n_obs) and obs.dtype == np.float32 and envs.observation_space.contains(obs)
    _, key = jax.random.split(jax.random.key(5))
    first, _ = jax_env.reset_batch(jax.random.split(key, 3), envs.params)
    np.testing.assert_allclose(obs, first, rtol=1e-6, atol=1e-7)  # compiled apart: rounding
    action = np.full((3, envs.params.n_u), 0.5)
    for k in range(20):
        obs, reward, terminated, truncated, info = envs.step(action)
        assert obs.shape == (3, envs.params.n_obs) and reward.shape == info["contact"].shape == (3,)
        assert not terminated.any() and truncated.all() == (k == 19) and truncated.any() == (k == 19)
    obs, reward, terminated, truncated, _ = envs.step(action)  # the autoreset
    assert not (reward.any() or terminated.any() or truncated.any())
    assert not np.array_equal(obs, first)  # new episodes (another key)
    with pytest.raises(ValueError, match="action shape"):
        envs.step(np.zeros((2, envs.params.n_u)))
    with pytest.raises(ValueError, match="finite"):
        envs.step(np.full((3, envs.params.n_u), np.nan))
