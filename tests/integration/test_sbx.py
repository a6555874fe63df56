"""SBX's SAC and TQC (``library: sbx``): their networks as torch policies (actor, critics and targets) against
SBX's own outputs, through a run folder, and the configuration's checks."""

import sys

import numpy as np
import pytest
import torch

from agents.runs import run_folder
from agents.runs.config import TrainConfig
from agents.training.train import normalized_env

pytest.importorskip("sbx")

from agents.runs.sbx_models import sbx_model, torch_policy  # noqa: E402

RTOL = 1e-5
"""float32 networks: XLA and torch sum a layer's products in different orders (about 1e-7 relative each)."""


def trained(algo: str):
    """An SBX model after a few hundred gradient steps on the training id, and its env."""
    cfg = TrainConfig(algo=algo, library="sbx", env_id="aalc_gym/JeffBTrain-v1", total_timesteps=800, n_envs=4,
                      vec_env="batched", learning_starts=200, batch_size=32, net_arch=(16, 8), pi_net_arch=(12,),
                      activation="relu", norm_reward=False, n_quantiles=5)
    env = normalized_env(cfg, cfg.n_envs, 0, cfg.vec_env)
    model = sbx_model(cfg, env, seed=0)
    model.learn(cfg.total_timesteps)
    return model, env


@pytest.fixture(scope="module", params=["sac", "tqc"])
def model(request):
    model, env = trained(request.param)
    yield model, env
    env.close()


def observations(model, n: int = 64) -> np.ndarray:
    return np.random.default_rng(1).normal(size=(n, *model.observation_space.shape)).astype(np.float32) * 2


def test_torch_policy_acts_and_values_as_the_sbx_model(model):
    model, _ = model
    twin = torch_policy(model)
    obs = observations(model)
    expected = model.predict(obs, deterministic=True)[0]
    actions = twin.predict(obs, deterministic=True)[0]
    np.testing.assert_allclose(actions, expected, rtol=RTOL, atol=RTOL)
    assert np.ptp(expected) > 0.05  # trained away from the initial zero-mean actor
    jax_policy, act = model.policy, np.random.default_rng(2).uniform(-1, 1, (len(obs), 2)).astype(np.float32)
    with torch.no_grad():
        for critic, which in ((twin.critic, "params"), (twin.critic_target, "target_params")):
            values = critic(torch.from_numpy(obs), torch.from_numpy(act))
            if type(model).__name__ == "SAC":  # a tuple over the critics of (N, 1)
                ours = np.stack([q.numpy() for q in values])
                theirs = np.asarray(jax_policy.qf.apply(getattr(jax_policy.qf_state, which), obs, act))
            else:  # TQC's critic: (N, critics, quantiles)
                ours = values.numpy().transpose(1, 0, 2)
                theirs = np.stack([np.asarray(jax_policy.qf.apply(getattr(state, which), obs, act))
                                   for state in (jax_policy.qf1_state, jax_policy.qf2_state)])
            np.testing.assert_allclose(ours, theirs, rtol=RTOL, atol=RTOL * np.abs(theirs).max())


def test_a_run_folder_of_an_sbx_model_opens_as_its_torch_policy(model, tmp_path):
    """save_run writes the torch policy (no optimizer state: SBX's cannot resume), load_run opens it without
    pickles, and its actions on the saved statistics' normalised observations are SBX's."""
    model, env = model
    run_folder.save_run(tmp_path, model, env, "complete")
    assert not (tmp_path / run_folder.OPTIMIZER_FILE).exists()
    run = run_folder.load_run(tmp_path)
    assert run.algorithm == type(model).__name__
    raw = observations(model)
    normalised = run.normalization.normalize_obs(raw)
    np.testing.assert_allclose(normalised, env.normalize_obs(raw), rtol=1e-6)
    np.testing.assert_allclose(run.policy.predict(normalised, deterministic=True)[0],
                               model.predict(normalised, deterministic=True)[0], rtol=RTOL, atol=RTOL)


def test_configuration_checks_the_library():
    with pytest.raises(ValueError, match=r"unknown library 'flax'; valid values: sb3, sbx, jax"):
        TrainConfig(algo="sac", library="flax")
    with pytest.raises(ValueError, match=r"library jax trains ppo, not sac"):
        TrainConfig(algo="sac", library="jax")
    with pytest.raises(ValueError, match=r"n_critics 3: SBX's TQC has two critics"):
        TrainConfig(algo="tqc", library="sbx", n_critics=3)
    with pytest.raises(ValueError, match=r"library sbx trains sac and tqc, not ppo"):
        TrainConfig.from_mapping({"algo": "ppo", "library": "sbx"}, "test.yaml")


def test_without_sbx_the_error_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "sbx", None)  # an import of it fails
    cfg = TrainConfig(algo="sac", library="sbx")
    with pytest.raises(ImportError, match=r"library: sbx needs SBX and JAX \(pip install 'aalc-gym\[sbx\]'\)"):
        sbx_model(cfg, None, seed=0)
