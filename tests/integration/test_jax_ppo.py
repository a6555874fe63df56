"""The PPO compiled on the JAX env (``library: jax``, agents/training/jax_ppo.py): its GAE and loss against a direct
numpy computation of stable-baselines3's, a short training of two seeds at once into run folders that the loader
opens and whose torch policies act as the JAX ones, and the configuration's checks."""

import numpy as np
import pytest

pytest.importorskip("jax", reason="library jax needs the jax extra")
pytest.importorskip("optax", reason="library jax needs optax (the sbx extra)")

import jax.numpy as jnp  # noqa: E402

from agents.runs import run_folder  # noqa: E402
from agents.runs.config import TrainConfig  # noqa: E402
from agents.training import jax_ppo  # noqa: E402
from agents.training.train import train, train_jax  # noqa: E402

RTOL = 1e-5
"""float32 networks: XLA and numpy/torch sum a layer's products in different orders (about 1e-7 relative each)."""


def numpy_gae(rewards, values, dones, last_value, gamma, lam):
    """stable-baselines3's RolloutBuffer.compute_returns_and_advantage, its loop as written there."""
    advantages, last = np.zeros_like(rewards), 0.0
    for t in reversed(range(len(rewards))):
        next_value = last_value if t == len(rewards) - 1 else values[t + 1]
        live = 1.0 - dones[t]
        delta = rewards[t] + gamma * next_value * live - values[t]
        last = delta + gamma * lam * live * last
        advantages[t] = last
    return advantages, advantages + values


def test_gae_equals_stable_baselines3s_loop():
    rng = np.random.default_rng(0)
    rewards, values = rng.normal(size=(9, 3)), rng.normal(size=(9, 3))
    dones = (rng.uniform(size=(9, 3)) < 0.3).astype(float)
    last = rng.normal(size=3)
    expected = numpy_gae(rewards, values, dones, last, 0.97, 0.9)
    got = jax_ppo.gae(*(jnp.asarray(a, jnp.float32) for a in (rewards, values, dones, last)), 0.97, 0.9)
    for a, b in zip(got, expected, strict=True):
        np.testing.assert_allclose(a, b, rtol=RTOL, atol=RTOL)


def numpy_network(network, obs, activation=np.tanh):
    def mlp(layers, x):
        for layer in layers:
            x = activation(x @ layer["w"] + layer["b"])
        return x

    mean = mlp(network["pi"], obs) @ network["mu"]["w"] + network["mu"]["b"]
    return mean, (mlp(network["vf"], obs) @ network["v"]["w"] + network["v"]["b"])[:, 0]


def numpy_loss(network, batch, clip, ent_coef, vf_coef):
    """stable-baselines3's PPO.train loss of one minibatch, in numpy."""
    mean, value = numpy_network(network, batch.obs)
    std = np.exp(network["log_std"])
    logp = np.sum(-0.5 * ((batch.action - mean) / std) ** 2 - np.log(std) - 0.5 * np.log(2 * np.pi), axis=1)
    adv = (batch.advantage - batch.advantage.mean()) / (batch.advantage.std(ddof=1) + 1e-8)
    ratio = np.exp(logp - batch.log_prob)
    policy = -np.mean(np.minimum(adv * ratio, adv * np.clip(ratio, 1 - clip, 1 + clip)))
    value_loss = np.mean((batch.returns - value) ** 2)
    entropy = np.sum(0.5 + 0.5 * np.log(2 * np.pi) + np.log(std))
    return policy - ent_coef * entropy + vf_coef * value_loss


def test_ppo_loss_equals_a_direct_numpy_computation():
    network = jax_ppo.init_network(3, 5, 2, (7,), (6, 4), -0.5)
    rng = np.random.default_rng(1)
    for layer in [*network["pi"], *network["vf"], network["mu"], network["v"]]:
        layer["b"] = rng.normal(size=layer["b"].shape).astype(np.float32) * 0.1  # biases off zero
        layer["w"] = layer["w"] * 10  # an action layer that matters
    n = 6
    batch = jax_ppo.Batch(rng.normal(size=(n, 5)), rng.normal(size=(n, 2)), rng.normal(size=n) - 1.0,
                          rng.normal(size=n), rng.normal(size=n), rng.normal(size=n))
    batch = jax_ppo.Batch(*(a.astype(np.float32) for a in batch))
    expected = numpy_loss(network, batch, 0.2, 0.01, 0.5)
    loss, (policy, value, entropy) = jax_ppo.ppo_loss(network, batch, 0.2, 0.01, 0.5)
    np.testing.assert_allclose(float(loss), expected, rtol=RTOL)
    ratio = np.exp(np.asarray(jax_ppo.log_prob(*numpy_network(network, batch.obs)[:1], network["log_std"],
                                               batch.action)) - batch.log_prob)
    assert (np.abs(ratio - 1) > 0.2).any()  # the clip is exercised


def test_orthogonal_initialisation():
    network = jax_ppo.init_network(0, 9, 2, (16, 8), (4,), -1.0)
    w = network["pi"][0]["w"]  # (9, 16): orthonormal rows times sqrt(2)
    np.testing.assert_allclose(w @ w.T, 2 * np.eye(9), atol=1e-5)
    mu = network["mu"]["w"]  # (8, 2): orthonormal columns times 0.01
    np.testing.assert_allclose(mu.T @ mu, 1e-4 * np.eye(2), atol=1e-9)
    assert network["log_std"].tolist() == [-1.0, -1.0]


def tiny_config(**changes) -> TrainConfig:
    """A few hundred steps on the fixed condition with 4-s episodes (80 steps): three episodes per env."""
    fields = dict(algo="ppo", library="jax", env_id="aalc_gym/JeffB-v1", n_envs=2, n_steps=40, batch_size=32,
                  n_epochs=2, total_timesteps=240, eval_freq_steps=80, checkpoint_freq_steps=160, n_eval_episodes=2,
                  net_arch=[16, 8], pi_net_arch=[12], activation="relu", lr_schedule="linear", gamma=0.9,
                  env_kwargs={"max_duration_seconds": 4.0, "history_steps": 2})
    return TrainConfig(**{**fields, **changes})


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two seeds trained at once (vmapped) into two run folders, and their final JAX networks."""
    root = tmp_path_factory.mktemp("jax_ppo")
    folders = [root / "seed_0", root / "seed_5"]
    for folder in folders:
        folder.mkdir()
    config = tiny_config()
    networks = jax_ppo.train_seeds(config, [0, 5], folders, progress=False, bank_size=1)
    return config, folders, networks


def test_the_run_folders_open_and_their_torch_policies_act_as_the_jax_ones(runs):
    config, folders, networks = runs
    for folder, network in zip(folders, networks, strict=True):
        run = run_folder.load_run(folder)
        obs = np.random.default_rng(2).normal(size=(64, *run.policy.observation_space.shape), scale=3.0)
        obs = obs.astype(np.float32)
        assert run.algorithm == "PPO" and run.status["status"] == "complete"
        assert run.status["timesteps"] == 240 and run.status["seeds_together"] == 2
        assert run.normalization is not None  # counted: the first resets and every step
        assert run.normalization.obs_count == pytest.approx(2 + 240, abs=1e-3)
        assert run.config["seed"] in (0, 5) and run.config["library"] == "jax"
        mean, _ = numpy_network(network, obs, lambda x: np.maximum(x, 0))
        expected = np.clip(mean, -1, 1)
        actions = run.policy.predict(obs, deterministic=True)[0]
        np.testing.assert_allclose(actions, expected, rtol=RTOL, atol=RTOL)
        assert np.ptp(expected) > 1e-3
        # the curve and the checkpoints: every 80 and 160 steps, at the updates' ends
        curve = np.genfromtxt(folder / "learning_curve.csv", delimiter=",", names=True)
        assert curve["timesteps"].tolist() == [80, 160, 240] and np.isfinite(curve["mean_cost_per_step"]).all()
        checkpoint = run_folder.load_run(folder / "checkpoints" / "000000160")
        assert checkpoint.status["status"] == "checkpoint" and checkpoint.status["timesteps"] == 160
    first, second = (run_folder.load_run(f).policy.state_dict() for f in folders)
    assert not np.allclose(first["action_net.weight"], second["action_net.weight"])  # two seeds, two runs


def test_the_held_out_costs_are_the_numpy_envs_on_the_same_episodes(runs):
    """The final policy's evaluation in JAX against the numpy env's episodes of the same seeds (the torch policy
    on VecNormalize's normalisation): equal to float32 rounding."""
    import gymnasium as gym

    from agents.runs.config import EVAL_SEED_OFFSET

    config, folders, _ = runs
    run = run_folder.load_run(folders[0])
    totals = []
    for i in range(config.n_eval_episodes):
        env = gym.make(config.env_id, **config.make_env_kwargs())
        obs, _ = env.reset(seed=EVAL_SEED_OFFSET + i)
        total, done = 0.0, False
        while not done:
            action = run.policy.predict(run.normalization.normalize_obs(obs[None]), deterministic=True)[0][0]
            obs, reward, terminated, truncated, _ = env.step(action)
            total, done = total + reward, terminated or truncated
        totals.append(total)
    stored = run_folder.read_evaluations(folders[0] / "evaluations.npz")["results"][-1]
    np.testing.assert_allclose(stored, totals, rtol=1e-4)


def test_linear_learning_rate_follows_stable_baselines3s_progress():
    config = tiny_config(learning_rate=0.01)
    opt = jax_ppo.optimizer(config, 3)
    # rollouts of 80 transitions, 2 epochs of 3 minibatches (32, 32, 16): 6 steps per update; each of Adam's steps
    # of a constant gradient is the rate itself (to its epsilon)
    state = opt.init({"x": jnp.zeros(())})
    rates = []
    for _ in range(12):
        changes, state = opt.update({"x": jnp.ones(())}, state)
        rates.append(float(-changes["x"]))  # Adam's first step of a constant gradient: the rate itself
    expected = [0.01 * (1 - 80 / 240)] * 6 + [0.01 * (1 - 160 / 240)] * 6
    np.testing.assert_allclose(rates, expected, rtol=1e-4)


@pytest.mark.parametrize(("changes", "message"), [
    ({"algo": "sac", "library": "jax"}, "library jax trains ppo, not sac"),
    ({"library": "sbx"}, "library sbx trains sac and tqc, not ppo"),
    ({"library": "jax", "use_sde": True}, "library jax: no gSDE"),
    ({"library": "jax", "critic_warmup_steps": 100}, "critic warm-up"),
])
def test_configurations_it_cannot_train_are_refused(changes, message):
    fields = {"algo": "ppo", "env_id": "aalc_gym/JeffB-v1", **changes}
    with pytest.raises(ValueError, match=message):
        TrainConfig(**fields)


def test_train_refuses_what_a_jax_run_does_not_do(tmp_path):
    config = tiny_config()
    with pytest.raises(ValueError, match="starts afresh"):
        train(config, 0, tmp_path / "a", resume=True)
    with pytest.raises(ValueError, match="one run folder per distinct seed"):
        train_jax(config, [1, 1], [tmp_path / "b", tmp_path / "c"])
    with pytest.raises(ValueError, match="--time-budget"):
        train_jax(config, [1], [tmp_path / "d"], time_budget_s=-1.0)


@pytest.mark.parametrize(("argv", "message"), [
    (["--library", "jax", "--algo", "sac"], "library jax trains ppo, not sac"),
    (["--library", "jax", "--seeds", "0", "1", "--init-from", "runs/x"], "library jax: a run starts afresh"),
    (["--library", "jax", "--seeds", "0", "-3"], "--seeds"),
])
def test_the_command_refuses_what_a_jax_run_does_not_do(argv, message, tmp_path, capsys):
    from agents.cli import train as train_cli

    with pytest.raises(SystemExit):
        train_cli.main([*argv, "--out", str(tmp_path / "run")])
    assert message in capsys.readouterr().err
    assert not (tmp_path / "run").exists()
