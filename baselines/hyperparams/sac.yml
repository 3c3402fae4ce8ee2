# Stable-Baselines3 SAC on tetherfly, in rl-baselines3-zoo's format (see ppo.yml for the keys
# and the native batch). Not tuned: two seeds of 150 000 steps (11-13 minutes each) flew 18 % of
# the paper suite, mostly circling into the twist limit (baselines/models/README.md).
tetherfly/FigureEight-v1:
  n_envs: 4
  n_timesteps: !!float 2e5
  policy: MlpPolicy
  vec_env_wrapper: tetherfly.zoo.native_vec_env
  env_kwargs:
    action_mode: guidance
    wind: random
  normalize: true
  learning_rate: !!float 3e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: "dict(net_arch=[256, 256])"
tetherfly/TakeoffFigureEight-v1:
  n_envs: 4
  n_timesteps: !!float 5e5
  policy: MlpPolicy
  vec_env_wrapper: tetherfly.zoo.native_vec_env
  env_kwargs:
    action_mode: guidance
    wind: random
  normalize: true
  learning_rate: !!float 3e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: "dict(net_arch=[256, 256])"
