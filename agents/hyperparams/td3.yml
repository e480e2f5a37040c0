# TD3 hyperparameters in rl-zoo3's format (keyed by env id); `drrac-gym train --algo td3`.
drrac_gym/TwoLink-v0: &td3
  n_timesteps: !!float 1e5
  policy: MlpPolicy
  learning_rate: !!float 1e-3
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.98
  tau: 0.005
  train_freq: 8
  gradient_steps: 8
  noise_type: normal
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[128, 128])"

drrac_gym/Puma560Position-v0: &td3_puma560position
  <<: *td3
  n_timesteps: !!float 8e4

drrac_gym/Puma560Pose-v0: &td3_puma560pose
  <<: *td3
  n_timesteps: !!float 2e5
  policy_kwargs: "dict(net_arch=[256, 256])"

# The MJCF arm (default model: the redundant planar 3-link arm) starts from the two-link settings.
drrac_gym/MJCFArm-v0:
  <<: *td3

# The v1 envs start from their v0 settings.
drrac_gym/TwoLink-v1:
  <<: *td3
drrac_gym/Puma560Position-v1:
  <<: *td3_puma560position
drrac_gym/Puma560Pose-v1:
  <<: *td3_puma560pose
# The Panda (untuned) starts from the PUMA's settings of the same task.
drrac_gym/PandaPosition-v1:
  <<: *td3_puma560position
drrac_gym/PandaPose-v1:
  <<: *td3_puma560pose
