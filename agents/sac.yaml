# SAC hyperparameters for `python train.py --algo sac` (read by agents.config.TrainConfig): agents/zoo/sac.yml
# (a starting point, not tuned) on the env and evaluation of the default run (agents/ppo.yaml).
# Units: times in s, everything else dimensionless.

algo: sac
env_id: aalc_gym/JeffBRandom-v1   # speed 25-50 kn, sea states 2-4
env_kwargs:
  condition: [design, lcg_fwd_5pct, overweight]
  max_duration_seconds: 30.0
  history_steps: 10
total_timesteps: 300_000
n_envs: 8
vec_env: batched
torch_threads: 1                  # faster than 2 (benchmarks/algorithm_speed.py --only threads)

# SAC (stable-baselines3 names)
learning_rate: 3.0e-4
lr_schedule: constant
buffer_size: 300_000
learning_starts: 10_000
batch_size: 256
gamma: 0.99
tau: 0.02
train_freq: 1                     # vector steps (8 transitions) between updates
gradient_steps: 2
ent_coef: auto
n_critics: 2
net_arch: [64, 64]
activation: relu                  # SB3's default for SAC

# VecNormalize (observations only, as agents/zoo/sac.yml)
norm_obs: true
norm_reward: false
clip_obs: 10.0

# Evaluation and checkpoints during training
eval_freq_steps: 25_000
n_eval_episodes: 8
checkpoint_freq_steps: 50_000
