# rl-zoo3 hyperparameters: SAC on the shipped policy's training variant. A starting point (not tuned
# like the PPO file): gamma 0.99 as for PPO (0.95 caps the achievable cost: a discounted LQR is worse).
#   python -m rl_zoo3.train --algo sac --env aalc_gym/JeffBTrain-v1 --gym-packages aalc_gym \
#       -conf agents/zoo/sac.yml --num-threads 1 --vec-env dummy
# --num-threads 1 matters: torch's default threads make each gradient step on a 64x64 network slower.
aalc_gym/JeffBTrain-v1:
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  n_envs: 8
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: !!float 3e-4
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  gamma: 0.99
  tau: 0.02
  train_freq: 1
  gradient_steps: 2
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"
