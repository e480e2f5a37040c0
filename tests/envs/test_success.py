"""``info["is_success"]``: the final distance within ``success_tolerance`` of the optimal one."""

import gymnasium as gym
import numpy as np
import pytest

from drrac_gym.envs import ENV_SPECS
from drrac_gym.envs.arm_env import ArmEnv
from drrac_gym.metrics import SETTLE_TOLERANCE


def test_the_tolerance_is_the_settling_band_and_documented():
    assert ArmEnv.success_tolerance == SETTLE_TOLERANCE == 2e-3
    for env_id in ENV_SPECS:
        env = gym.make(env_id).unwrapped
        if env.version == 0:
            assert "## Success" in env.__doc__ and "below 2 mm" in env.__doc__
        else:  # v1: settled success (tests/envs/test_settled_success.py)
            assert "## Success, sparse reward and cost" in env.__doc__
            assert "within ``success_tolerance`` (5 mm)" in env.__doc__


@pytest.mark.parametrize("env_id", list(ENV_SPECS))
def test_every_reset_and_step_reports_it_as_a_bool(env_id):
    env = gym.make(env_id)
    _, info = env.reset(seed=0)
    assert type(info["is_success"]) is bool
    _, _, _, _, info = env.step(env.action_space.sample())
    assert type(info["is_success"]) is bool
    env.close()


def test_an_unreachable_goal_succeeds_at_the_nearest_reachable_point():
    env = gym.make("drrac_gym/TwoLink-v0")
    goal = [0.0, 1.2]  # 0.2 m beyond the reach of 1.0 m
    _, info = env.reset(seed=0, options={"ee0": [0.0, 0.5], "goal": goal})
    assert info["optimal_distance"] == pytest.approx(0.2) and not info["is_success"]
    action = env.unwrapped.action_from_target(goal)
    for _ in range(40):  # 2 s under DRRAC: it comes to rest at (0, 1)
        _, _, terminated, _, info = env.step(action)
        assert not terminated
    assert info["distance"] - info["optimal_distance"] < 2e-3
    assert info["is_success"]


def test_a_reached_goal_succeeds_unless_the_step_failed():
    env = gym.make("drrac_gym/TwoLink-v0")
    _, info = env.reset(seed=0, options={"ee0": [0.3, 0.4], "goal": [0.3, 0.4]})
    assert info["is_success"]
    _, _, _, _, info = env.step(env.unwrapped.action_from_target([0.3, 0.4 + 1.9e-3]))
    assert info["is_success"]  # the goal is where the arm is: 0 < 2 mm
    env.unwrapped.goal = np.array([0.3, 0.403])
    _, failed = env.unwrapped._observe(numerical_failure=True)
    _, fine = env.unwrapped._observe(numerical_failure=False)
    assert fine["distance"] > 2e-3 and not fine["is_success"]
    assert not failed["is_success"]
