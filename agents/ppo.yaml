# PPO hyperparameters of the default `python train.py` run (read by agents.config.TrainConfig).
# Units: times in s, everything else dimensionless. The defaults are the ones the shipped policy was trained with.

algo: ppo
env_id: aalc_gym/JeffBRandom-v1   # speed 25-50 kn, sea states 2-4
env_kwargs:
  condition: [design, lcg_fwd_5pct, overweight]   # every Table 2 loading condition
  max_duration_seconds: 30.0      # training episode length, s (600 steps at dt = 0.05 s)
  history_steps: 10               # 0.5 s of bow wave elevation and acceleration history (0: +85% cost, 30: +47%)
# The fore/aft pair action (the env's default, n_compartments 2) and the env's default reward weights: the
# cost the comparison reports is the one trained on (motion_weight 2 gave +26% vs +14% cost at 1.2M steps).
total_timesteps: 2_400_000
n_envs: 16
vec_env: batched                  # one JeffBVectorEnv behind the SB3 adapter (dummy x8: ~3k steps/s)
torch_threads: 1                  # a 64x64 MLP is fastest on one thread

# PPO (stable-baselines3 names)
learning_rate: 3.0e-4
lr_schedule: linear               # constant, or linear decay to 0 over the run
n_steps: 128                      # per env and rollout: 16 x 128 = 2048 transitions
batch_size: 256                   # 32 envs, batch 512, 5 epochs: 14k steps/s but worse at equal wall time
n_epochs: 10
gamma: 0.99                       # horizon ~ 5 s; 0.95 caps the achievable cost (a discounted LQR is worse)
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
net_arch: [64, 64]
log_std_init: -1.0                # initial exploration std ~ 0.37 of the action range
activation: tanh                  # of the hidden layers: tanh or relu (relu learned slower: docs/lab-notes.md)
use_sde: false                    # gSDE exploration (sde_sample_freq -1: new noise each rollout); far worse here
sde_sample_freq: -1
critic_warmup_steps: 0            # transitions with the actor frozen at the start (for train.py --init-from)

# VecNormalize
norm_obs: true
norm_reward: true
clip_obs: 10.0

# Evaluation and checkpoints during training (held-out seeds, see agents.config)
eval_freq_steps: 100_000          # total transitions between evaluations
n_eval_episodes: 8
checkpoint_freq_steps: 250_000
