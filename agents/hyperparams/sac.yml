# SAC hyperparameters in rl-zoo3's format (keyed by env id); used by `drrac-gym train --algo sac`
# and by `python -m rl_zoo3.train --algo sac --env ID --gym-packages drrac_gym --conf-file ...`.
# Small networks: the shipped policies are trained on 2 shared CPU cores in <= 30 min each.
drrac_gym/TwoLink-v0:
  n_timesteps: !!float 1e5
  policy: MlpPolicy
  learning_rate: !!float 7.3e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 8
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[128, 128])"

drrac_gym/Puma560Position-v0:
  n_timesteps: !!float 8e4
  policy: MlpPolicy
  learning_rate: !!float 7.3e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 8
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[128, 128])"

drrac_gym/Puma560Pose-v0:
  n_timesteps: !!float 2e5
  policy: MlpPolicy
  learning_rate: !!float 7.3e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.98
  tau: 0.02
  train_freq: 8
  gradient_steps: 8
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[256, 256])"
