# Tuned by: python -m agents.tune --algo sac --env-id aalc_gym/JeffBTrain-v1 --trials 8 --timesteps 1000000 --time-budget 120 --prune-warmup 0 --out runs/tune_sac
# Optuna TPE (sampler seed 0), median pruning after 4 complete trials and 0 steps; 8 trials (4 complete), each at most 1,000,000 steps and 120 s of training (594 s of training in all) on 2 cores, training seeds 10000..10007
# Objective: relative cost (passive 1) on 4 x 60 s episodes per Table 2 row, seeds 2000000..2000003: best trial 3, 0.2467 (rows 0.189 0.216 0.398 0.229 0.203); the starting point (trial 0) 0.2585
# Tuned: batch_size, gradient_steps, learning_rate, learning_starts, net_arch, tau, train_freq; total_timesteps 1,000,000 as the trials'; the rest as the configuration's (sac).
aalc_gym/JeffBTrain-v1:
  n_timesteps: 1000000.0
  policy: MlpPolicy
  n_envs: 8
  normalize: '{''norm_obs'': True, ''norm_reward'': False, ''clip_obs'': 10.0}'
  learning_rate: 0.0016898360018769677
  buffer_size: 300000
  learning_starts: 1000
  train_freq: 4
  gradient_steps: 2
  ent_coef: auto
  tau: 0.005
  batch_size: 128
  gamma: 0.99
  policy_kwargs: dict(net_arch=[256, 256], n_critics=2)
