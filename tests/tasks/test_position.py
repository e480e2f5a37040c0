"""Task spaces and the action ↔ target mapping of the position and pose tasks."""

import numpy as np
import pytest

from drrac_gym.control import PoseSpace, PositionSpace
from drrac_gym.control.rotations import quaternion_angle
from drrac_gym.tasks import ACTION_MODES, PoseTask, PositionTask
from drrac_gym.tasks.position import PROJECTED_MARGIN, REFERENCE_MODES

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
    reference, previous = np.array([0.2, 0.5, 0.5]), np.array([0.1, 0.4, 0.6])
    for _ in range(20):
        offset = rng.uniform(-0.9, 0.9, 3) * min(task.action_scale, 0.04)
        target = (reference if mode in REFERENCE_MODES else previous) + offset
        action = task.action_from_target(target, reference, previous)
        assert np.all(np.abs(action) <= 1.0)
        np.testing.assert_allclose(task.target_from_action(action, reference, previous), target,
                                   atol=1e-12)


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
    ref = goal if mode in REFERENCE_MODES else previous
    small = task.check_target("t", np.r_[ref[:3], ref[3:] + rng.normal(scale=0.02, size=4)])
    target = small if mode != "absolute" else task.check_target("t", np.r_[0.1, 0, 0.5, rng.normal(size=4)])
    back = task.target_from_action(task.action_from_target(target, goal, previous), goal, previous)
    np.testing.assert_allclose(back[:3], target[:3], atol=1e-12)
    assert quaternion_angle(back[3:], target[3:]) < 1e-9


class _Disc:
    """A reachable set: the disc of radius 1 about the origin (``project_inside`` as the
    workspaces' own: the nearest point kept ``margin`` inside)."""

    def project_inside(self, point, margin):
        r = np.linalg.norm(point)
        return point if r <= 1.0 - margin else point * (1.0 - margin) / r


@pytest.mark.parametrize("goal", [[0.3, 0.4, 0.0], [3.0, 4.0, 0.0]])
def test_projected_offset_reference_is_the_projected_goal(goal):
    goal = np.array(goal)
    task = PositionTask(PositionSpace("xyz"), BOX, "projected_offset")
    reference = task.reference(goal, _Disc())
    inside = goal if np.linalg.norm(goal) < 1 else goal / 5.0 * (1.0 - PROJECTED_MARGIN)
    np.testing.assert_allclose(reference, inside, atol=1e-15)
    np.testing.assert_allclose(task.target_from_action(np.zeros(3), reference, goal), reference)
    assert task.action_scale == 0.01
    assert PositionTask(PositionSpace("xyz"), BOX, "goal_offset").reference(goal, _Disc()) is goal
