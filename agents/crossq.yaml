# CrossQ (sb3-contrib) hyperparameters for `python train.py --algo crossq` (read by agents.config.TrainConfig):
# sb3-contrib's defaults (no target network, batch renormalisation in actor and critic) with small networks, on
# the env and evaluation of the default run (agents/ppo.yaml). A starting point, not tuned.
# Units: times in s, everything else dimensionless.

algo: crossq
env_id: aalc_gym/JeffBRandom-v1   # speed 25-50 kn, sea states 2-4
env_kwargs:
  condition: [design, lcg_fwd_5pct, overweight]
  max_duration_seconds: 30.0
  history_steps: 10
total_timesteps: 300_000
n_envs: 8
vec_env: batched
torch_threads: 1

# CrossQ (sb3-contrib names; its defaults but the networks, the buffer and gamma)
learning_rate: 1.0e-3
lr_schedule: constant
buffer_size: 300_000              # (1M)
learning_starts: 100
batch_size: 256
gamma: 0.99
train_freq: 1                     # vector steps (8 transitions) between updates
gradient_steps: 1
policy_delay: 3                   # critic updates per actor update
ent_coef: auto
n_critics: 2
net_arch: [256, 256]              # the critics' (sb3-contrib: 1024, 1024)
pi_net_arch: [64, 64]             # the actor's (256, 256)
activation: relu                  # sb3-contrib's default

# VecNormalize (observations only, as for SAC)
norm_obs: true
norm_reward: false
clip_obs: 10.0

# Evaluation and checkpoints during training
eval_freq_steps: 25_000
n_eval_episodes: 8
checkpoint_freq_steps: 50_000
