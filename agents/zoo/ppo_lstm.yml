# rl-zoo3 hyperparameters: RecurrentPPO (sb3-contrib, rl-zoo3's "ppo_lstm") on the shipped policy's training
# variant: the PPO settings (agents/zoo/ppo.yml) with an LSTM, which can carry the wave history a memoryless
# policy lacks. A starting point, not tuned.
#   python -m rl_zoo3.train --algo ppo_lstm --env aalc_gym/JeffBTrain-v1 --gym-packages aalc_gym \
#       -conf agents/zoo/ppo_lstm.yml --num-threads 1 --vec-env dummy
aalc_gym/JeffBTrain-v1:
  n_timesteps: !!float 1.2e6
  policy: MlpLstmPolicy
  n_envs: 8
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  learning_rate: lin_3e-4
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0, lstm_hidden_size=64)"
