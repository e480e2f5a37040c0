"""Headless rgb_array frames with scene markers."""

import numpy as np
import pytest

GOAL_GREEN = np.array([26, 217, 51])


def green_pixels(frame):
    return int(np.sum(np.all(np.abs(frame.astype(int) - GOAL_GREEN) < 40, axis=-1)))


@pytest.mark.parametrize("size", [(480, 480), (320, 200), (1600, 1200)])
def test_frame_has_the_requested_shape_and_changes_when_the_arm_moves(make_env, size):
    width, height = size
    env = make_env(render_mode="rgb_array", width=width, height=height)
    env.reset(seed=0, options={"ee0": [0.6, 0.0], "goal": [0.0, 0.9]})
    first = env.render()
    assert first.shape == (height, width, 3) and first.dtype == np.uint8
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 10
    for _ in range(5):
        env.step(env.unwrapped.action_from_target([0.0, 0.9]))
    assert np.abs(env.render().astype(int) - first.astype(int)).sum() > 0


def test_goal_marker_is_drawn(make_env):
    env = make_env(render_mode="rgb_array")
    env.reset(seed=0, options={"ee0": [0.6, 0.0], "goal": [-0.8, -0.8]})
    assert green_pixels(env.render()) > 20


def test_no_renderer_without_render_mode_and_close_is_idempotent(make_env):
    env = make_env()
    env.reset(seed=0)
    assert env.unwrapped._renderer is None
    rendering = make_env(render_mode="rgb_array")
    rendering.reset(seed=0)
    rendering.render()
    rendering.close()
    rendering.close()
    assert rendering.render().shape == (480, 480, 3)
    rendering.close()


@pytest.mark.parametrize("env_id", ["drrac_gym/Puma560Position-v0", "drrac_gym/Puma560Pose-v0"])
def test_puma_frames_render_headless(make_env, env_id):
    env = make_env(env_id, render_mode="rgb_array", width=320, height=240)
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (240, 320, 3) and len(np.unique(first.reshape(-1, 3), axis=0)) > 10
    env.step(env.action_space.sample())
    assert np.abs(env.render().astype(int) - first.astype(int)).sum() > 0
