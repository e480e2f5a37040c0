"""``drrac_gym/MJCFArm-v0`` on a redundant planar 3-link arm built from an XML string."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

import drrac_gym  # noqa: F401  (registers the envs)
from drrac_gym.robots.base import ASSETS

#: Links 0.4, 0.3, 0.2 m in the horizontal plane, unlimited hinges, one gear-1 motor each: the
#: reachable set of the tip is the disc r <= 0.9 m (0.4 <= 0.3 + 0.2, so no hole); m = 2 < n = 3.
THREE_LINK = """
<mujoco model="three_link">
  <option timestep="0.0005" integrator="Euler"><flag contact="disable"/></option>
  <default><geom contype="0" conaffinity="0"/><joint type="hinge" axis="0 0 1"/></default>
  <worldbody>
    <body name="l1"><joint name="j1"/><geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.02" mass="1"/>
      <body name="l2" pos="0.4 0 0"><joint name="j2"/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="0.8"/>
        <body name="l3" pos="0.3 0 0"><joint name="j3"/><geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.02" mass="0.5"/>
          <site name="ee" pos="0.2 0 0"/></body></body></body>
  </worldbody>
  <actuator><motor joint="j1"/><motor joint="j2"/><motor joint="j3"/></actuator>
</mujoco>
"""
Q0 = np.array([0.3, 0.8, 0.6])


@pytest.fixture(scope="module")
def xml_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("arm") / "three_link.xml"
    path.write_text(THREE_LINK)
    return str(path)


def make(xml_file, **kwargs):
    return gym.make("drrac_gym/MJCFArm-v0", xml_file=xml_file, **kwargs)


def checked_env(xml_file, task):
    """The 3-link arm's position task, or a pose task on the PUMA 560's MJCF (six joints)."""
    kwargs = ({"xml_file": str(ASSETS / "puma560.xml"), "ee_site": "flange", "task": "pose"}
              if task == "pose" else {"xml_file": xml_file, "task_axes": "xy"})
    return gym.make("drrac_gym/MJCFArm-v0", **kwargs)


@pytest.mark.parametrize("task", ["position", "pose"])
def test_passes_the_gymnasium_env_checker(xml_file, task):
    env = checked_env(xml_file, task)
    gym_check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.lab
@pytest.mark.parametrize("task", ["position", "pose"])
def test_passes_the_sb3_env_checker(xml_file, sb3_check_env, task):
    env = checked_env(xml_file, task)
    sb3_check_env(env.unwrapped, warn=True)
    env.close()


def test_planar_arm_gets_planar_axes_and_the_default_model_is_that_arm(xml_file):
    assert make(xml_file).unwrapped.position_dim == 2
    assert make(xml_file, task_axes="xyz").unwrapped.position_dim == 3
    default = gym.make("drrac_gym/MJCFArm-v0").unwrapped
    assert default.model.nv == 3 and default.position_dim == 2


def test_sampled_workspace_is_the_disc_of_reach(xml_file):
    ws = make(xml_file).unwrapped.workspace
    assert ws.resolution < 0.03
    assert ws.contains(np.array([0.3, 0.2])) and ws.contains(np.array([0.0, 0.05]))
    assert not ws.contains(np.array([0.0, 0.95]))
    # Outside, the distance is to the nearest sample: exact to the samples' spacing on the rim.
    assert ws.distance(np.array([0.0, 1.1])) == pytest.approx(0.2, abs=0.01)
    inside = ws.project_inside(np.array([0.0, 1.1]), 0.05)
    assert 0.8 < np.linalg.norm(inside) < 0.9 - 0.05 + ws.resolution


@pytest.mark.parametrize("controller", ["darac", "drrac"])
def test_drrac_removes_null_space_self_motion_that_darac_leaves(xml_file, controller):
    """Start at rest in the task but with 1 rad/s along the Jacobian's null space, the goal at the
    start: DARAC has nothing that acts on that motion (the tip stays still while the joints keep
    turning); DRRAC's rate damping (eq. 24) removes it (the null space has σ = 0, so it is removed
    within one sample)."""
    env = make(xml_file, controller=controller)
    base = env.unwrapped
    _, info = env.reset(seed=0, options={"q0": Q0, "goal": [0.0, 0.0]})
    null = np.linalg.svd(base.controller.measure()[1])[2][-1]
    ee = info["ee"]
    env.reset(seed=0, options={"q0": Q0, "qd0": null, "goal": ee})
    action = base.action_from_target(ee)
    for _ in range(20):  # 1 s
        _, _, terminated, _, info = env.step(action)
        assert not terminated
    speed = np.linalg.norm(info["ticks"]["qvel"][-1])
    travel = np.abs(info["ticks"]["qpos"][-1] - Q0).max()
    assert np.linalg.norm(info["ee"] - ee) < 1e-5
    if controller == "darac":
        assert speed == pytest.approx(1.0, abs=1e-2) and travel > 0.5
    else:
        assert speed < 1e-5 and travel < 5e-3


@pytest.mark.parametrize("controller", ["darac", "drrac"])
def test_unreachable_target_gives_darac_fluctuation_not_drrac(xml_file, controller):
    """Goal 5 cm beyond reach: DRRAC stops at the boundary; DARAC keeps swinging about the
    singular stretched configuration, with a degenerate speed of tens of rad/s, until the swing
    grows into a numerical failure (within a second here)."""
    env = make(xml_file, controller=controller)
    env.reset(seed=1, options={"ee0": [0.5, 0.3], "goal": [0.0, 0.95], "branch": [0.3, 0.5, 0.2]})
    action = env.unwrapped.action_from_target([0.0, 0.95])
    sigma, speeds, failed = [], [], False
    for _ in range(60):
        _, _, failed, _, info = env.step(action)
        ticks = info["ticks"]
        sigma.append(ticks["sigma_min"][ticks["valid"]])
        speeds.append(ticks["degenerate_speed"][ticks["valid"]])
        if failed:
            break
    sigma, speeds = np.concatenate(sigma), np.concatenate(speeds)
    near = np.argmax(sigma < 0.1)  # the first tick near the stretched singularity
    assert sigma[near] < 0.1
    if controller == "darac":
        assert np.sqrt(np.mean(speeds[near:] ** 2)) > 10.0
    else:
        assert not failed and info["distance"] == pytest.approx(0.05, abs=1e-6)
        assert speeds[-100:].max() < 1e-3


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"xml_file": 3}, "xml_file"),
        ({"xml_file": "/nonexistent.xml"}, "xml_file"),
        ({"ee_site": "tip"}, "ee_site"),
        ({"task_axes": "xq"}, "task_axes"),
        ({"task": "orientation"}, "task"),
        ({"joints": ["j1", "j9"]}, "joints"),
    ],
)
def test_bad_arguments_are_named(xml_file, kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make("drrac_gym/MJCFArm-v0", **{"xml_file": xml_file, **kwargs})


def test_held_joints_stay_at_their_start(xml_file):
    env = make(xml_file, joints=["j1", "j2"])
    env.reset(seed=0, options={"q0": Q0, "goal": [0.2, 0.6]})
    action = env.unwrapped.action_from_target([0.2, 0.6])
    for _ in range(20):
        _, _, _, _, info = env.step(action)
    assert info["distance"] < 1e-3
    assert info["ticks"]["qpos"][-1, 2] == pytest.approx(Q0[2], abs=1e-6)
