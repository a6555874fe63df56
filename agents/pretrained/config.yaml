seed: 0
env_id: aalc_gym/JeffBRandom-v1
env_kwargs:
  condition:
  - design
  - lcg_fwd_5pct
  - overweight
  max_duration_seconds: 30.0
  history_steps: 10
total_timesteps: 2400000
n_envs: 16
vec_env: batched
torch_threads: 1
learning_rate: 0.0003
lr_schedule: linear
n_steps: 128
batch_size: 256
n_epochs: 10
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
net_arch:
- 64
- 64
pi_net_arch: null
log_std_init: -1.0
norm_obs: true
norm_reward: true
clip_obs: 10.0
eval_freq_steps: 100000
n_eval_episodes: 8
checkpoint_freq_steps: 250000
