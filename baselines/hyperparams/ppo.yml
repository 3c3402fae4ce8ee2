# PPO hyperparameters keyed by env id (rl-baselines3-zoo layout). Read by baselines/train.py:
# n_envs, n_timesteps, policy, env_kwargs, eval/checkpoint settings are the script's; everything
# else goes to stable_baselines3.PPO(...). Strings "nn.Tanh"/"nn.ReLU" name activation functions.
tetherfly/FigureEight-v0:
  n_envs: 16
  n_timesteps: 300000
  policy: MlpPolicy
  env_kwargs:
    action_mode: guidance
    wind: random
  normalize: true          # VecNormalize on observations and rewards (stats saved with the model)
  eval_freq: 25000         # steps between EvalCallback evaluations (summed over sub-envs)
  n_eval_episodes: 4
  checkpoint_freq: 100000
  n_steps: 256
  batch_size: 256
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  use_sde: false
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -1.0
    activation_fn: nn.Tanh
tetherfly/TakeoffFigureEight-v0:
  n_envs: 16
  n_timesteps: 1000000
  policy: MlpPolicy
  env_kwargs:
    action_mode: guidance
    wind: random
  normalize: true
  eval_freq: 50000
  n_eval_episodes: 4
  checkpoint_freq: 200000
  n_steps: 256
  batch_size: 256
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -1.0
    activation_fn: nn.Tanh
