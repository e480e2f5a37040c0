# Best of 6 Optuna trials (value -0.0001: the return gained over the untrained policy on 30 validation episodes, reset seeds 200000...); python -m drrac_gym.agents.tune --algo ppo --env drrac_gym/TwoLink-v1 --controller drrac --env-kwargs action_mode='projected_offset' --hyperparams zero_init=True --n-envs 16 --trials 6 --timesteps 20000 --eval-episodes 30 --out docs/learned/tuning/ppo_TwoLink-v1_drrac
drrac_gym/TwoLink-v1:
  n_timesteps: 20000
  learning_rate: 4.4178321482930415e-05
  gamma: 0.9
  n_epochs: 20
  n_steps: 128
  policy_kwargs: dict(log_std_init=-4.864, ortho_init=True, activation_fn=nn.ReLU,
    net_arch=dict(pi=[128, 128], vf=[128, 128]))
  zero_init: true
