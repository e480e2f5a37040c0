# SAC hyperparameters in rl-zoo3's format (keyed by env id); used by `drrac-gym train --algo sac`
# and by `python -m rl_zoo3.train --algo sac --env ID --gym-packages drrac_gym --conf-file ...`.
# Small networks, half a gradient step per env step, VecNormalize on observations and rewards (the
# joint speeds reach 10^2 rad/s and the failure penalties are rare outliers). The shipped (v1)
# policies used these with action_mode="goal_offset", action_scale=0.5, learning_starts=0 and
# drrac-gym train's warm start from the detour baseline (--demo detour --bc-per-rollout 4), 20 min
# each on the 2-core CPU (see agents/pretrained/*.json and docs/training.md for the commands).
# Without the warm start, SAC from scratch did not beat the goal baseline on v0 within 10 min.
drrac_gym/TwoLink-v0: &sac
  n_timesteps: !!float 6e4
  policy: MlpPolicy
  normalize: "dict(norm_obs=True, norm_reward=True)"
  learning_rate: !!float 3e-4
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.95
  tau: 0.02
  train_freq: 8
  gradient_steps: 4
  ent_coef: auto_0.1
  policy_kwargs: "dict(net_arch=[64, 64])"

drrac_gym/Puma560Position-v0: &sac_puma560position
  <<: *sac
  n_timesteps: !!float 5e4

drrac_gym/Puma560Pose-v0: &sac_puma560pose
  <<: *sac
  n_timesteps: !!float 2e5
  policy_kwargs: "dict(net_arch=[256, 256])"

# The MJCF arm (default model: the redundant planar 3-link arm) starts from the two-link settings.
drrac_gym/MJCFArm-v0:
  <<: *sac

# The v1 envs start from their v0 settings.
drrac_gym/TwoLink-v1:
  <<: *sac
drrac_gym/Puma560Position-v1:
  <<: *sac_puma560position
drrac_gym/Puma560Pose-v1:
  <<: *sac_puma560pose
# The Panda (untuned) starts from the PUMA's settings of the same task.
drrac_gym/PandaPosition-v1:
  <<: *sac_puma560position
drrac_gym/PandaPose-v1:
  <<: *sac_puma560pose
