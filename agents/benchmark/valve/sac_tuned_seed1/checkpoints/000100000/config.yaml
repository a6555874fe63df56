seed: 1
algo: sac
env_id: aalc_gym/JeffBValveRandom-v1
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
library: sb3
