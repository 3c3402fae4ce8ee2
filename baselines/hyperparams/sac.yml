# SAC hyperparameters keyed by env id (rl-baselines3-zoo layout); see ppo.yml for the keys read
# by baselines/train.py. Not tuned: no SAC model has been trained with these yet.
tetherfly/FigureEight-v0:
  n_envs: 4
  n_timesteps: 200000
  policy: MlpPolicy
  env_kwargs:
    action_mode: guidance
    wind: random
  normalize: true
  eval_freq: 25000
  n_eval_episodes: 4
  checkpoint_freq: 50000
  learning_rate: 3.0e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs:
    net_arch: [256, 256]
tetherfly/TakeoffFigureEight-v0:
  n_envs: 4
  n_timesteps: 500000
  policy: MlpPolicy
  env_kwargs:
    action_mode: guidance
    wind: random
  normalize: true
  eval_freq: 50000
  n_eval_episodes: 4
  checkpoint_freq: 100000
  learning_rate: 3.0e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs:
    net_arch: [256, 256]
