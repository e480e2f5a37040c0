"""``drrac_gym/MJCFArm-v0``: any MJCF arm of hinge joints with one motor each, under DRRAC."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from gymnasium.utils import EzPickle

from drrac_gym import validation as check
from drrac_gym.control import PoseSpace, PositionSpace
from drrac_gym.envs.arm_env import ArmEnv
from drrac_gym.envs.docstrings import document
from drrac_gym.errors import InvalidArgumentError
from drrac_gym.robots.base import ASSETS
from drrac_gym.robots.mjcf import MJCFRobot, is_planar
from drrac_gym.tasks import PoseTask, PositionTask

TASKS = ("position", "pose")
#: The default model: a redundant planar 3-link arm (``envs/assets/three_link.xml``).
DEFAULT_XML = str(ASSETS / "three_link.xml")


class MJCFArmEnv(ArmEnv, EzPickle):
    """A user's MuJoCo arm whose site ``ee_site`` is driven to a Cartesian target by a
    resolved-acceleration controller (DRRAC by default).

    The model (``xml_file``, Gymnasium v5's convention; default the redundant planar 3-link arm
    ``assets/three_link.xml``, links 0.4, 0.3, 0.2 m) must have only hinge joints, each with one
    motor: ``<motor joint=... gear="1"/>`` without ``ctrlrange``, in joint order (the controller
    writes the joint torque into ``ctrl``). Coordinates are in the world frame. The reachable set
    is sampled by forward kinematics within the joint limits
    (:mod:`drrac_gym.robots.sampled_workspace`: 20 000 configurations, union of balls of the
    resolution h ≈ twice the median sample spacing), which ``optimal_distance``, the goals, the
    scripted baselines and the metrics use. Robot details: :class:`~drrac_gym.robots.mjcf.MJCFRobot`.

    ## Action Space
    ``task="position"``: ``Box(-1, 1, (p,), float32)``, p = len(``task_axes``) (default ``"xy"``
    for an arm whose site moves in a horizontal plane, else ``"xyz"``); ``"absolute"``
    maps it onto the target box (the sampled workspace's bounding box, half-extents grown by
    30 %, at least 0.1 m), ``"goal_offset"``, ``"projected_offset"`` and ``"delta"`` as the other envs (0.3 m,
    0.01 m, 0.05 m per unit). ``task="pose"``: (6,) — position, then a rotation vector as in
    ``Puma560Pose-v0``.

    ## Observation Space
    ``Box(-inf, inf, (3n + 3p + 1,), float32)`` (pose: + 11): cos q, sin q, q̇, site position,
    goal, goal − site, [pose: site and goal quaternions, e_o], σ_min of the task Jacobian.
    ``obs_mode="dict"`` as the other envs.

    ## Rewards
    As ``TwoLink-v0``: −(distance − optimal_distance) − degenerate speed, target jump and
    failure penalties; each term in ``info``.

    ## Starting State
    q uniform within the joint limits shrunk by 10 % of each range ([−π, π] if unlimited) with
    σ_min ≥ 5 % of the arm's reach; goals unreachable with probability ``unreachable_fraction``.
    ``ee0`` is solved by damped least-squares IK from ``branch`` (a joint vector; default the
    model's ``qpos0``).

    ## Episode End
    Truncation after 100 steps; termination on a numerical failure (as the other envs).

    {arguments}

    {version_history}
    """

    def __init__(self, *, xml_file: str = DEFAULT_XML, ee_site: str = "ee",
                 task: str = "position", task_axes: str | None = None,
                 joints: Sequence[str] | None = None, orientation_error: str = "theta",
                 rotation_scale: float | None = None, action_mode: str = "absolute",
                 action_scale: float | None = None, **kwargs: Any) -> None:
        EzPickle.__init__(self, xml_file=xml_file, ee_site=ee_site, task=task, task_axes=task_axes,
                          joints=joints, orientation_error=orientation_error,
                          rotation_scale=rotation_scale, action_mode=action_mode,
                          action_scale=action_scale, **kwargs)
        check.choice("task", task, TASKS)
        if task_axes is None:
            task_axes = "xy" if task == "position" and is_planar(xml_file, ee_site) else "xyz"
        space = PoseSpace(orientation_error) if task == "pose" else PositionSpace(task_axes)
        robot = MJCFRobot(xml_file=xml_file, ee_site=ee_site, axes=space.rows[:space.position_dim])
        box = robot.target_box(space.position_dim)
        arm_task = (PoseTask(space, box, action_mode, action_scale, rotation_scale)
                    if task == "pose" else PositionTask(space, box, action_mode, action_scale))
        super().__init__(robot, arm_task, ee_site, self._driven(robot, joints), **kwargs)

    @staticmethod
    def _driven(robot: MJCFRobot, joints: Sequence[str] | None) -> list[int] | None:
        if joints is None:
            return None
        model = robot.load_model()
        names = [model.joint(i).name for i in range(model.njnt)]
        if not isinstance(joints, (list, tuple)) or not all(j in names for j in joints):
            raise InvalidArgumentError(f"joints must be a list of joint names of the model {names}; "
                                       f"got {joints!r}")
        return [names.index(j) for j in joints]


document(
    MJCFArmEnv,
    {**MJCFRobot.__dataclass_fields__["defaults"].default._asdict(), "camera": "`-1` (free)"},
    (("xml_file", "`assets/three_link.xml`", "path of the arm's MJCF file"),
     ("ee_site", '`"ee"`', "the controlled site"),
     ("task", '`"position"`', '`"position"` or `"pose"`'),
     ("task_axes", "`None`", ('position axes of a position task: `"xy"`, `"xyz"`, ...; None: '
                             '`"xy"` for a planar arm (site in a horizontal plane), else `"xyz"`')),
     ("joints", "`None`", "names of the driven joints (default all; the others are held by a PD)"),
     ("orientation_error", '`"theta"`', "f(θ) of a pose task (e_o = θu: the stated gains)"),
     ("rotation_scale", "mode default", "rad per unit orientation action (pose task)")),
    "## Version History\n- v0: initial version, in the v0 setting of the other envs (ideal "
    "computed torque, no actuator limits, no default speed limit).",
)
