# Tuned by: python -m agents.tune --algo sac --env-id aalc_gym/JeffBTrain-v1 --trials 8 --timesteps 1000000 --time-budget 120 --prune-warmup 0 --out runs/tune_sac
# Optuna TPE (sampler seed 0), median pruning after 4 complete trials and 0 steps; 8 trials (4 complete), each at most 1,000,000 steps and 120 s of training (594 s of training in all) on 2 cores, training seeds 10000..10007
# Objective: relative cost (passive 1) on 4 x 60 s episodes per Table 2 row, seeds 2000000..2000003: best trial 3, 0.2467 (rows 0.189 0.216 0.398 0.229 0.203); the starting point (trial 0) 0.2585
# Tuned: batch_size, gradient_steps, learning_rate, learning_starts, net_arch, tau, train_freq; total_timesteps 1,000,000 as the trials'; the rest as the configuration's (sac).
algo: sac
env_id: aalc_gym/JeffBTrain-v1
env_kwargs:
  condition:
  - design
  - lcg_fwd_5pct
  - overweight
  max_duration_seconds: 30.0
  history_steps: 10
total_timesteps: 1000000
n_envs: 8
vec_env: batched
torch_threads: 1
learning_rate: 0.0016898360018769677
lr_schedule: constant
batch_size: 128
gamma: 0.99
net_arch:
- 256
- 256
pi_net_arch: null
activation: relu
norm_obs: true
norm_reward: false
clip_obs: 10.0
eval_freq_steps: 25000
n_eval_episodes: 8
checkpoint_freq_steps: 50000
buffer_size: 300000
learning_starts: 1000
train_freq: 4
gradient_steps: 2
ent_coef: auto
n_critics: 2
tau: 0.005
