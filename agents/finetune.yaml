# PPO that continues a policy learned by imitation of the probe LQR (read by agents.config.TrainConfig):
#   python -m agents.imitation --out runs/imitation
#   python train.py --config agents/finetune.yaml --init-from runs/imitation --out runs/imitation_ppo
# The default run's settings (agents/ppo.yaml: env, network, vector env, batch) except the rows marked.
# Units: times in s, everything else dimensionless.

algo: ppo
env_id: aalc_gym/JeffBRandom-v1
env_kwargs:
  condition: [design, lcg_fwd_5pct, overweight]
  max_duration_seconds: 30.0
  history_steps: 10
total_timesteps: 1_200_000        # (ppo.yaml: 2.4M)
n_envs: 16
vec_env: batched
torch_threads: 1

learning_rate: 1.0e-4             # (3e-4): a small step from a policy that is already good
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
log_std_init: -2.3                # (-1.0): exploration std 0.1 of the action range around the imitated policy
critic_warmup_steps: 200_000      # (0): the fresh critic learns alone first

norm_obs: true
norm_reward: true
clip_obs: 10.0

eval_freq_steps: 100_000
n_eval_episodes: 8
checkpoint_freq_steps: 250_000
