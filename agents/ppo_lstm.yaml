# RecurrentPPO (sb3-contrib, rl-zoo3's ppo_lstm) hyperparameters for `python train.py --algo ppo_lstm` (read by
# agents.config.TrainConfig): agents/zoo/ppo_lstm.yml, the PPO settings with an LSTM that can carry the wave
# history a memoryless policy lacks, on the env and evaluation of the default run. A starting point, not tuned.
# Units: times in s, everything else dimensionless.

algo: ppo_lstm
env_id: aalc_gym/JeffBRandom-v1   # speed 25-50 kn, sea states 2-4
env_kwargs:
  condition: [design, lcg_fwd_5pct, overweight]
  max_duration_seconds: 30.0
  history_steps: 10
total_timesteps: 1_200_000
n_envs: 8
vec_env: batched
torch_threads: 1

# RecurrentPPO (sb3-contrib names)
learning_rate: 3.0e-4
lr_schedule: linear
n_steps: 256                      # per env and rollout: 8 x 256 = 2048 transitions
batch_size: 256
n_epochs: 10
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
net_arch: [64, 64]
log_std_init: -1.0
activation: tanh
use_sde: false
sde_sample_freq: -1
lstm_hidden_size: 64
n_lstm_layers: 1

# VecNormalize
norm_obs: true
norm_reward: true
clip_obs: 10.0

# Evaluation and checkpoints during training
eval_freq_steps: 100_000
n_eval_episodes: 8
checkpoint_freq_steps: 50_000     # a 5-minute run does about 0.24M steps
