"""Headless rgb_array frames with scene markers, on every env and camera."""

import gymnasium as gym
import numpy as np
import pytest

ENVS = ["drrac_gym/TwoLink-v0", "drrac_gym/Puma560Position-v0", "drrac_gym/Puma560Pose-v0"]
#: Two goals (position part, base frame) in view of every camera of the env.
GOALS = {2: ([-0.6, 0.1], [0.5, 0.7]), 3: ([0.3, -0.3, 0.4], [-0.35, 0.3, 0.3])}


def cameras(env_id):
    env = gym.make(env_id)
    model = env.unwrapped.model
    names = [model.camera(i).name for i in range(model.ncam)]
    env.close()
    return [*names, -1]


# The pose env shares the position env's model and cameras: its default camera is enough.
CASES = [(env_id, camera) for env_id in ENVS[:2] for camera in cameras(env_id)]
CASES.append((ENVS[2], "three_quarter"))


def goal_option(env, position):
    """A reset ``goal`` at ``position``; the pose env's goal adds the identity orientation."""
    size = env.unwrapped.goal.size
    return np.r_[position, [1.0, 0.0, 0.0, 0.0][: size - len(position)]]


def colour_mask(frame, colour):
    """Pixels where the marker colour dominates: green goal or yellow target."""
    r, g, b = (frame[..., k].astype(int) for k in range(3))
    if colour == "green":
        return (g > 120) & (g > r + 70) & (g > b + 70)
    return (r > 150) & (g > 130) & (b < 0.45 * g)


def centroid(mask):
    rows, cols = np.nonzero(mask)
    return np.array([rows.mean(), cols.mean()])


@pytest.mark.parametrize("env_id, camera", CASES)
def test_frame_shape_markers_and_motion(make_env, offscreen_gl, env_id, camera):
    env = make_env(env_id, render_mode="rgb_array", width=320, height=240, camera=camera)
    first_goal, second_goal = GOALS[env.unwrapped.position_dim]
    env.reset(seed=0, options={"goal": goal_option(env, first_goal)})
    first = env.render()
    assert first.shape == (240, 320, 3) and first.dtype == np.uint8
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 10
    green = colour_mask(first, "green")
    assert green.sum() > 10

    target = goal_option(env, second_goal)
    for _ in range(3):
        env.step(env.unwrapped.action_from_target(target))
    moved = env.render()
    assert np.abs(moved.astype(int) - first.astype(int)).sum() > 0
    assert colour_mask(moved, "yellow").sum() > 5  # the commanded target

    env.reset(seed=0, options={"goal": goal_option(env, second_goal)})
    elsewhere = colour_mask(env.render(), "green")
    assert elsewhere.sum() > 10
    assert np.linalg.norm(centroid(elsewhere) - centroid(green)) > 10  # the marker follows the goal


@pytest.mark.parametrize("env_id, size", [("drrac_gym/TwoLink-v0", (1600, 1200)),
                                          ("drrac_gym/Puma560Position-v0", (1280, 720))])
def test_non_default_frame_sizes(make_env, offscreen_gl, env_id, size):
    width, height = size  # 1280 × 720 fits the XML's 1280 × 960 buffer; 1600 × 1200 grows it
    env = make_env(env_id, render_mode="rgb_array", width=width, height=height)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (height, width, 3)
    assert colour_mask(frame, "green").sum() > 100


@pytest.mark.parametrize("camera", ["side", 3, -2, 1.0, True])
def test_unknown_camera_is_rejected_naming_the_cameras(camera):
    with pytest.raises(ValueError, match=r"camera must be one of 'three_quarter', 'top'"):
        gym.make("drrac_gym/Puma560Position-v0", camera=camera)


@pytest.mark.parametrize("env_id", ENVS)
def test_no_renderer_without_render_mode_and_close_is_idempotent(make_env, offscreen_gl, env_id):
    env = make_env(env_id)
    env.reset(seed=0)
    assert env.unwrapped._renderer is None
    rendering = make_env(env_id, render_mode="rgb_array", width=64, height=48)
    rendering.reset(seed=0)
    rendering.render()
    rendering.close()
    rendering.close()
    assert rendering.render().shape == (48, 64, 3)  # a new renderer after close
    rendering.close()
