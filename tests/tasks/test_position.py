"""Task spaces and the action ↔ target mapping of the position and pose tasks."""

import numpy as np
import pytest

from drrac_gym.control import PoseSpace, PositionSpace
from drrac_gym.control.rotations import quaternion_angle
from drrac_gym.tasks import ACTION_MODES, PoseTask, PositionTask

BOX = (np.array([-1.0, -2.0, 0.0]), np.array([1.0, 2.0, 1.0]))


@pytest.mark.parametrize(("axes", "rows"), [("xy", (0, 1)), ("xz", (0, 2)), ("xyz", (0, 1, 2)), ("z", (2,))])
def test_position_space_selects_its_axes(axes, rows):
    space = PositionSpace(axes)
    assert space.rows == rows and space.dim == len(rows)
    xpos, base = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]), np.array([0.5, 0.0, 1.0])
    state = space.state(xpos, np.tile([1.0, 0.0, 0.0, 0.0], (2, 1)), base)
    np.testing.assert_array_equal(state, (xpos - base)[:, list(rows)])


@pytest.mark.parametrize("axes", ["", "xw", "yx", "xx", 3])
def test_bad_axes_are_named(axes):
    with pytest.raises(ValueError, match="task_axes"):
        PositionSpace(axes)


@pytest.mark.parametrize("mode", ACTION_MODES)
def test_position_action_round_trips_the_target(mode):
    task = PositionTask(PositionSpace("xyz"), BOX, mode)
    rng = np.random.default_rng(1)
    goal, previous = np.array([0.2, 0.5, 0.5]), np.array([0.1, 0.4, 0.6])
    for _ in range(20):
        target = (goal if mode == "goal_offset" else previous) + rng.uniform(-0.04, 0.04, 3)
        action = task.action_from_target(target, goal, previous)
        assert np.all(np.abs(action) <= 1.0)
        np.testing.assert_allclose(task.target_from_action(action, goal, previous), target, atol=1e-12)


def test_targets_are_clipped_to_the_box():
    task = PositionTask(PositionSpace("xyz"), BOX, "delta", 0.5)
    new = task.target_from_action(np.ones(3), np.zeros(3), BOX[1] - 0.1)
    np.testing.assert_array_equal(new, BOX[1])


@pytest.mark.parametrize("mode", ACTION_MODES)
def test_pose_action_round_trips_the_orientation(mode):
    task = PoseTask(PoseSpace("theta"), BOX, mode)
    rng = np.random.default_rng(2)
    goal = np.r_[0.2, 0.5, 0.5, task.check_target("goal", np.r_[0, 0, 0, rng.normal(size=4)])[3:]]
    previous = np.r_[0.1, 0.4, 0.6, task.check_target("t", np.r_[0, 0, 0, rng.normal(size=4)])[3:]]
    ref = goal if mode == "goal_offset" else previous
    small = task.check_target("t", np.r_[ref[:3], ref[3:] + rng.normal(scale=0.02, size=4)])
    target = small if mode != "absolute" else task.check_target("t", np.r_[0.1, 0, 0.5, rng.normal(size=4)])
    back = task.target_from_action(task.action_from_target(target, goal, previous), goal, previous)
    np.testing.assert_allclose(back[:3], target[:3], atol=1e-12)
    assert quaternion_angle(back[3:], target[3:]) < 1e-9
