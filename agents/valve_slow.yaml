# The slow vent valve's training configuration (read by agents.config.TrainConfig): the randomised vent-valve
# id (a drawn craft, noisy sensors) with the slow preset, every loading, 30-s episodes, 0.5 s of history.
#   python -m agents.imitation --config agents/valve_slow.yaml --teacher probe_mpc --out runs/im_slow
#   python train.py --config agents/valve_slow.yaml --init-from runs/im_slow --out runs/im_slow_ppo
# The network, normalisation and PPO settings of agents/finetune.yaml. Units: times in s, else dimensionless.

algo: ppo
env_id: aalc_gym/JeffBValveRandom-v1
env_kwargs:
  valve: slow
  condition: [design, lcg_fwd_5pct, overweight]
  max_duration_seconds: 30.0
  history_steps: 10
total_timesteps: 1_200_000
n_envs: 16
vec_env: batched
torch_threads: 1

learning_rate: 1.0e-4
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
net_arch: [64, 64]
log_std_init: -2.3
critic_warmup_steps: 200_000

norm_obs: true
norm_reward: true
clip_obs: 10.0

eval_freq_steps: 100_000
n_eval_episodes: 8
checkpoint_freq_steps: 250_000
