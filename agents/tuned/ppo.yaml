# Tuned by: python -m agents.tune --algo ppo --env-id aalc_gym/JeffBTrain-v1 --trials 10 --timesteps 1200000 --time-budget 200 --prune-warmup 0 --out runs/tune_ppo
# Optuna TPE (sampler seed 0), median pruning after 4 complete trials and 0 steps; 10 trials (6 complete), each at most 1,200,000 steps and 200 s of training (645 s of training in all) on 2 cores, training seeds 10000..10009
# Objective: relative cost (passive 1) on 4 x 60 s episodes per Table 2 row, seeds 2000000..2000003: best trial 1, 0.2319 (rows 0.178 0.212 0.403 0.194 0.172); the starting point (trial 0) 0.2636
# Tuned: batch_size, clip_range, gae_lambda, learning_rate, log_std_init, lr_schedule, n_epochs, n_steps, net_arch; total_timesteps 1,200,000 as the trials'; the rest as the configuration's (ppo).
algo: ppo
env_id: aalc_gym/JeffBTrain-v1
env_kwargs:
  condition:
  - design
  - lcg_fwd_5pct
  - overweight
  max_duration_seconds: 30.0
  history_steps: 10
total_timesteps: 1200000
n_envs: 16
vec_env: batched
torch_threads: 1
learning_rate: 0.00035384535909065536
lr_schedule: constant
batch_size: 512
gamma: 0.99
net_arch:
- 128
- 128
pi_net_arch: null
activation: tanh
norm_obs: true
norm_reward: true
clip_obs: 10.0
eval_freq_steps: 100000
n_eval_episodes: 8
checkpoint_freq_steps: 250000
n_steps: 256
n_epochs: 10
gae_lambda: 0.95
clip_range: 0.3
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
log_std_init: -0.44368649810029903
use_sde: false
sde_sample_freq: -1
critic_warmup_steps: 0
