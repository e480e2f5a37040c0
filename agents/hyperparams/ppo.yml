# PPO hyperparameters in rl-zoo3's format (keyed by env id); `drrac-gym train --algo ppo`.
# Not tuned as far as the SAC ones (no PPO policy is shipped); VecNormalize on observations.
drrac_gym/TwoLink-v0: &ppo
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  n_envs: 4
  normalize: "dict(norm_obs=True, norm_reward=False)"
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  learning_rate: lin_3e-4
  gamma: 0.98
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(log_std_init=-1.0, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[128, 128], vf=[128, 128]))"

drrac_gym/Puma560Position-v0: &ppo_puma560position
  <<: *ppo

drrac_gym/Puma560Pose-v0: &ppo_puma560pose
  <<: *ppo
  n_timesteps: !!float 1e6

# The MJCF arm (default model: the redundant planar 3-link arm) starts from the two-link settings.
drrac_gym/MJCFArm-v0:
  <<: *ppo

# The v1 envs: 16 envs stepped together in the batched vector env (`--n-envs 16`, the sweep's
# default), 64 steps each per rollout: 1,024 samples per update, the v0 rollout's 512 × 4 halved so
# that a 1e5-step run makes ~100 updates rather than 12 (n_steps=512 with 16 envs); the network
# starts near zero (ortho_init, 0.01 gain on the action head), so in action_mode="goal_offset" the
# untrained policy commands about the goal.
drrac_gym/TwoLink-v1: &ppo_v1
  <<: *ppo
  n_envs: 16
  n_steps: 64
  batch_size: 256
  policy_kwargs: "dict(log_std_init=-1.0, ortho_init=True, activation_fn=nn.ReLU, net_arch=dict(pi=[128, 128], vf=[128, 128]))"
drrac_gym/Puma560Position-v1:
  <<: *ppo_v1
drrac_gym/Puma560Pose-v1:
  <<: *ppo_puma560pose
# The Panda (untuned) starts from the PUMA's settings of the same task.
drrac_gym/PandaPosition-v1:
  <<: *ppo_v1
drrac_gym/PandaPose-v1:
  <<: *ppo_puma560pose
