# rl-zoo3 hyperparameters: TQC (sb3-contrib) on the shipped policy's training variant; the SAC settings
# (agents/zoo/sac.yml) with TQC's quantile critics. A starting point, not tuned.
#   python -m rl_zoo3.train --algo tqc --env aalc_gym/JeffBTrain-v1 --gym-packages aalc_gym \
#       -conf agents/zoo/tqc.yml --num-threads 1 --vec-env dummy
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
  top_quantiles_to_drop_per_net: 2
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0, n_critics=2, n_quantiles=25)"
