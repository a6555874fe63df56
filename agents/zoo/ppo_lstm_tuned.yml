# Tuned by: python -m agents.tune --algo ppo_lstm --env-id aalc_gym/JeffBTrain-v1 --trials 8 --timesteps 1200000 --time-budget 150 --out runs/tune_ppo_lstm
# Optuna TPE (sampler seed 0), median pruning after 4 complete trials and 300,000 steps; 8 trials (8 complete), each at most 1,200,000 steps and 150 s of training (1239 s of training in all) on 2 cores, training seeds 10000..10007
# Objective: relative cost (passive 1) on 4 x 60 s episodes per Table 2 row, seeds 2000000..2000003: best trial 4, 0.5015 (rows 0.368 0.437 0.604 0.564 0.534); the starting point (trial 0) 0.7015
# Tuned: batch_size, clip_range, gae_lambda, learning_rate, log_std_init, lr_schedule, lstm_hidden_size, n_epochs, n_steps, net_arch; total_timesteps 1,200,000 as the trials'; the rest as the configuration's (ppo_lstm).
aalc_gym/JeffBTrain-v1:
  n_timesteps: 1200000.0
  policy: MlpLstmPolicy
  n_envs: 8
  normalize: '{''norm_obs'': True, ''norm_reward'': True, ''clip_obs'': 10.0}'
  learning_rate: 0.000196028807993313
  n_steps: 512
  n_epochs: 10
  gae_lambda: 0.98
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_sde: false
  sde_sample_freq: -1
  batch_size: 512
  gamma: 0.99
  policy_kwargs: dict(net_arch=[64, 64], log_std_init=-0.17117546255130311, lstm_hidden_size=128,
    n_lstm_layers=1)
