"""Scripted baselines: geometry, SB3-style predict, batching, and their effect near singularities.

Measured (40 steps = 2 s, ee0 (0, 0.5), (0.4, -0.3), (-0.6, 0.2); goals (0.5, 1.0) outside and
(0.02, 0.03) in the hole): under DARAC GoalPolicy has 19–32 fluctuations, ProjectedGoalPolicy 0;
under DRRAC both 0.
"""

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import drrac_gym  # noqa: F401
from drrac_gym.baselines import (
    DEFAULT_MARGIN,
    BASELINES,
    DetourPolicy,
    GoalPolicy,
    ProjectedGoalPolicy,
    make_baseline,
)
from drrac_gym.robots.workspace import Annulus, circle_detour
from drrac_gym.wrappers import EpisodeMetrics

ENV_ID = "drrac_gym/TwoLink-v0"


def run(controller, policy_cls, ee0, goal, steps=40, **kwargs):
    env = EpisodeMetrics(gym.make(ENV_ID, controller=controller, max_episode_steps=steps))
    policy = policy_cls(env, **kwargs)
    obs, info = env.reset(seed=0, options={"ee0": ee0, "goal": np.asarray(goal)})
    path = [info["ee"]]
    done = False
    while not done:
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        path.append(info["ticks"]["ee"])
        done = terminated or truncated
    env.close()
    return info["episode_metrics"], np.vstack(path)


# ---------------------------------------------------------------- geometry
def test_annulus_project_inside():
    ws = Annulus(0.1, 1.0)
    np.testing.assert_allclose(ws.project_inside([0.0, 1.2], 0.02), [0.0, 0.98])
    np.testing.assert_allclose(ws.project_inside([0.03, 0.04], 0.02), [0.072, 0.096])
    np.testing.assert_allclose(ws.project_inside([0.3, 0.4], 0.02), [0.3, 0.4])
    np.testing.assert_allclose(ws.project_inside([0.0, 0.0], 0.02), [0.12, 0.0])
    with pytest.raises(ValueError, match="margin"):
        ws.project_inside([0.5, 0.0], 0.5)


def test_circle_detour_tangent_geometry():
    R = 0.12
    assert circle_detour([0.5, 0.5], [0.5, -0.5], R) is None  # clear path
    w = circle_detour([0.0, 0.5], [0.1, -0.5], R)
    # The waypoint lies on the tangent line from the start: S→W keeps distance R from the origin.
    s = np.array([0.0, 0.5])
    d = w - s
    dist = abs(s[0] * d[1] - s[1] * d[0]) / np.linalg.norm(d)
    assert dist == pytest.approx(R, rel=1e-9)
    # Shorter side: the goal lies at +x, so the detour goes round the +x side.
    assert w[0] > 0
    # Re-planning from a point on S→W gives the same waypoint.
    np.testing.assert_allclose(circle_detour(s + 0.5 * d, [0.1, -0.5], R), w, atol=1e-12)
    # From the waypoint the path is tangent (distance R): clear with a smaller clearance.
    assert circle_detour(w, [0.1, -0.5], R, clearance=0.11) is None


def test_circle_detour_wide_arc_steps_at_most_60_degrees():
    w = circle_detour([0.0, 0.12], [0.0, -0.12], 0.12)
    assert np.hypot(*w) == pytest.approx(0.24)


def test_annulus_detour_waypoint_inside_and_none_when_clear():
    ws = Annulus(0.1, 1.0)
    assert ws.detour_waypoint([0.5, 0.5], [0.6, 0.4], 0.02) is None
    w = ws.detour_waypoint([0.0, 0.5], [0.0, -0.98], 0.02)
    assert 0.12 - 1e-12 <= np.hypot(*w) <= 0.98


# ---------------------------------------------------------------- predict
def test_predict_single_and_batched_and_matches_action_from_target():
    env = gym.make(ENV_ID)
    obs, _ = env.reset(seed=1, options={"goal": np.array([0.0, 1.2])})
    base = env.unwrapped
    for name, expected_target in (("goal", [0.0, 1.2]), ("projected", [0.0, 1 - DEFAULT_MARGIN])):
        policy = make_baseline(name, env)
        action, state = policy.predict(obs)
        assert state is None and action.shape == (2,) and action.dtype == np.float32
        np.testing.assert_allclose(action, base.action_from_target(expected_target), atol=1e-6)
        batch = np.stack([obs, obs, obs])
        actions, _ = policy.predict(batch, state="s", episode_start=np.ones(3, bool))
        assert actions.shape == (3, 2)
        np.testing.assert_array_equal(actions, np.stack([action] * 3))
    with pytest.raises(ValueError, match="shape"):
        GoalPolicy(env).predict(obs[:-1])
    env.close()


def test_goal_offset_mode():
    env = gym.make(ENV_ID, action_mode="goal_offset")
    obs, _ = env.reset(seed=1, options={"goal": np.array([0.0, 1.1])})
    action, _ = ProjectedGoalPolicy(env, margin=0.02).predict(obs)
    np.testing.assert_allclose(action, env.unwrapped.action_from_target([0.0, 0.98]), atol=1e-5)
    np.testing.assert_allclose(GoalPolicy(env).predict(obs)[0], [0.0, 0.0], atol=1e-6)
    env.close()


def test_vector_env_batched_rollout():
    venv = gym.vector.SyncVectorEnv([lambda: gym.make(ENV_ID, max_episode_steps=3)] * 2)
    obs, _ = venv.reset(seed=[0, 1])
    policy = DetourPolicy(venv.envs[0])
    for _ in range(3):
        actions, _ = policy.predict(obs)
        assert actions.shape == (2, 2)
        obs, *_ = venv.step(actions)
    venv.close()


def test_bad_arguments():
    env = gym.make(ENV_ID)
    with pytest.raises(ValueError, match="margin"):
        ProjectedGoalPolicy(env, margin=-0.1)
    with pytest.raises(ValueError, match="allowed: goal, projected, detour"):
        make_baseline("nope", env)
    env.close()
    env = gym.make(ENV_ID, action_mode="delta")
    with pytest.raises(ValueError, match="action_mode"):
        GoalPolicy(env)
    env.close()
    assert list(BASELINES) == ["goal", "projected", "detour"]


# ---------------------------------------------------------------- behaviour
STARTS = [(0.0, 0.5), (0.4, -0.3), (-0.6, 0.2)]
UNREACHABLE = [(0.5, 1.0), (0.02, 0.03)]


@pytest.mark.parametrize("goal", UNREACHABLE)
@pytest.mark.parametrize("ee0", STARTS)
def test_darac_projected_goal_removes_the_fluctuation(ee0, goal):
    goal_m, _ = run("darac", GoalPolicy, ee0, goal)
    proj_m, _ = run("darac", ProjectedGoalPolicy, ee0, goal)
    assert goal_m["fluctuation_count"] >= 10  # measured 19–32
    assert proj_m["fluctuation_count"] <= 1  # measured 0
    assert proj_m["excess_distance"] == pytest.approx(DEFAULT_MARGIN, abs=2e-3)


@pytest.mark.parametrize("goal", UNREACHABLE)
@pytest.mark.parametrize("ee0", STARTS)
def test_drrac_goal_policy_has_no_fluctuation(ee0, goal):
    m, _ = run("drrac", GoalPolicy, ee0, goal)
    assert m["fluctuation_count"] == 0
    assert not m["numerical_failure"]


@pytest.mark.parametrize("controller", ["darac", "drrac"])
def test_detour_goes_round_the_hole(controller):
    # Straight from (0, 0.5) to the projected goal (0, -0.98) runs through the hole.
    proj_m, _ = run(controller, ProjectedGoalPolicy, (0.0, 0.5), (0.0, -1.1))
    det_m, path = run(controller, DetourPolicy, (0.0, 0.5), (0.0, -1.1))
    assert proj_m["numerical_failure"] or proj_m["excess_distance"] > 0.5
    assert not det_m["numerical_failure"]
    assert det_m["excess_distance"] == pytest.approx(DEFAULT_MARGIN, abs=2e-3)
    assert np.hypot(path[:, 0], path[:, 1]).min() > 0.1


@pytest.fixture(scope="module")
def env():
    env = gym.make(ENV_ID)
    yield env
    env.close()


@settings(max_examples=30, deadline=None)
@given(name=st.sampled_from(list(BASELINES)), data=st.data())
def test_predict_fuzz_bad_observations_are_named_good_ones_give_box_actions(env, name, data):
    policy = make_baseline(name, env)
    size = policy.obs_dim
    good = hnp.arrays(np.float64, st.sampled_from([(size,), (3, size)]), elements=st.floats(-2, 2))
    bad = st.one_of(
        hnp.arrays(np.float64, size, elements=st.sampled_from([np.nan, np.inf, 0.5])).filter(
            lambda a: not np.all(np.isfinite(a))),
        hnp.arrays(np.float64, hnp.array_shapes(max_dims=3, max_side=5)).filter(
            lambda a: a.shape[-1:] != (size,) or a.ndim > 2),
        st.lists(st.text(max_size=2), min_size=size, max_size=size),
    )
    obs = data.draw(st.one_of(good, bad))
    try:
        action, _ = policy.predict(obs)
    except ValueError as err:
        assert "observation" in str(err)
        assert not (isinstance(obs, np.ndarray) and obs.shape in ((size,), (3, size))
                    and np.all(np.isfinite(obs)))
    else:
        assert action.dtype == np.float32 and np.all(np.abs(action) <= 1.0)
        assert action.shape == (np.asarray(obs).shape[:-1] + policy.action_space.shape)


@pytest.mark.parametrize("margin, error", [("0.02", TypeError), (None, TypeError),
                                           (True, TypeError), (np.nan, ValueError)])
def test_bad_margin_is_named(env, margin, error):
    with pytest.raises(error, match="margin"):
        ProjectedGoalPolicy(env, margin=margin)


@pytest.mark.parametrize("controller", ["darac", "drrac"])
@pytest.mark.parametrize("env_id", ["drrac_gym/TwoLink-v1", "drrac_gym/Puma560Pose-v1"])
def test_projected_offset_zero_action_is_the_projected_baseline(env_id, controller):
    """In ``action_mode="projected_offset"`` the baseline's action is 0 and the episode is the
    one it plays in the default mode, step for step."""
    rewards = {}
    for mode in ("absolute", "projected_offset"):
        env = gym.make(env_id, controller=controller, action_mode=mode, max_episode_steps=15)
        policy = ProjectedGoalPolicy(env)
        obs, _ = env.reset(seed=3)
        rewards[mode] = []
        for _ in range(15):
            action, _ = policy.predict(obs, deterministic=True)
            if mode == "projected_offset":
                np.testing.assert_allclose(action, 0.0, atol=1e-9)
            obs, reward, *_ = env.step(action)
            rewards[mode].append(reward)
        env.close()
    np.testing.assert_allclose(rewards["projected_offset"], rewards["absolute"], rtol=1e-6)
