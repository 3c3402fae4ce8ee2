# Ray RLlib PPO (new API stack) hyperparameters keyed by env id. Read by baselines/train_rllib.py:
# env_config holds task options (those of gym.make; --env-config/--env-option add to them),
# model_config goes to ray.rllib's DefaultModelConfig, training to PPOConfig.training(...).
# The values mirror ppo.yml (SB3) where the two libraries have the same knob; RLlib has no
# observation normalisation here (tetherfly.rllib.load_policy feeds raw observations).
tetherfly/FigureEight-v1:
  env_config:
    action_mode: guidance
    wind: random
  model_config:
    fcnet_hiddens: [64, 64]
    fcnet_activation: tanh
  training:
    train_batch_size_per_learner: 4096
    minibatch_size: 256
    num_epochs: 5
    gamma: 0.99
    lambda_: 0.95
    lr: 3.0e-4
    clip_param: 0.2
    entropy_coeff: 0.0
    use_kl_loss: false     # SB3's PPO has none
    vf_clip_param: 1000.0  # returns are O(10-100) (the reference: ~43 per episode); 10 would clip
tetherfly/TakeoffFigureEight-v1:
  env_config:
    action_mode: guidance
    wind: random
  model_config:
    fcnet_hiddens: [64, 64]
    fcnet_activation: tanh
  training:
    train_batch_size_per_learner: 4096
    minibatch_size: 256
    num_epochs: 5
    gamma: 0.99
    lambda_: 0.95
    lr: 3.0e-4
    clip_param: 0.2
    entropy_coeff: 0.0
    use_kl_loss: false
    vf_clip_param: 1000.0
