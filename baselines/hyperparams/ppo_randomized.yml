# The FigureEight entry of ppo.yml with domain randomisation (issue 15: "curriculum over the
# wind, domain randomisation"): a share of the training episodes fly a wind, an aircraft, a line
# and sensors drawn from ranges that span the paper's conditions to beyond the hard suite's
# (tetherfly.randomization.EpisodeDistribution: its defaults, the ranges of the benchmark's own
# definitions), the others the task's random paper wind. Everything else as ppo.yml's entry:
#
#   python baselines/train.py --algo ppo --env tetherfly/FigureEight-v1 \
#       --hyperparams baselines/hyperparams/ppo_randomized.yml --timesteps 1600000 --seed 0 \
#       --out runs/ppo-randomized-0
#
# (baselines/models/README.md, "Tried: domain randomisation").
tetherfly/FigureEight-v1:
  n_envs: 16
  n_timesteps: !!float 1.6e6
  policy: MlpPolicy
  vec_env_wrapper: tetherfly.zoo.native_vec_env
  env_kwargs:
    action_mode: guidance
    wind: random
  callback:
    - tetherfly.zoo.DomainRandomization:
        share: 0.6
  normalize: true
  n_steps: 256
  batch_size: 256
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  use_sde: false
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0, activation_fn=nn.Tanh)"
