# PPO hyperparameters of the default `python train.py` run (read by agents.config.TrainConfig).
# Units: times in s, everything else dimensionless. The defaults are the ones the shipped policy was trained with.

env_id: aalc_gym/JeffBRandom-v1   # speed 25-50 kn, sea states 2-4
env_kwargs:
  condition: [design, lcg_fwd_5pct, overweight]   # every Table 2 loading condition
  max_duration_seconds: 30.0      # training episode length, s (600 steps at dt = 0.05 s)
  motion_weight: 2.0              # w_s (the env's default is 1): relative bow motion was the binding target
total_timesteps: 1_200_000
n_envs: 8
vec_env: dummy                    # dummy or subproc (measured: dummy x8 ~3.5k steps/s, subproc x2 ~0.7k)
torch_threads: 1                  # a 64x64 MLP is fastest on one thread

# PPO (stable-baselines3 names)
learning_rate: 3.0e-4
lr_schedule: linear               # constant, or linear decay to 0 over the run
n_steps: 256                      # per env and rollout: 8 x 256 = 2048 transitions
batch_size: 256
n_epochs: 10
gamma: 0.95                       # horizon ~ 1 s: the cost is immediate, the craft's period ~ 2 s
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
net_arch: [64, 64]
log_std_init: -1.0                # initial exploration std ~ 0.37 of the action range

# VecNormalize
norm_obs: true
norm_reward: true
clip_obs: 10.0

# Evaluation and checkpoints during training (held-out seeds, see agents.config)
eval_freq_steps: 100_000          # total transitions between evaluations
n_eval_episodes: 8
checkpoint_freq_steps: 250_000
