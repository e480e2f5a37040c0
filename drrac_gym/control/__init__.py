"""The control layer: damping schedules, resolved-acceleration laws, Cartesian command, and the
controller units that run them on MuJoCo arms.

The laws, damping schedules and command (``laws``, ``controller``, ``damping``, ``command``,
``rotations``) are pure NumPy, map arrays to arrays and are tested against the equations of the
DRRAC paper (see ``paper/MATH.md``); ``spec`` is the controller's typed spec and its C mirror.
The units ``arm_batch`` / ``arm_controller`` (N arms / one arm), ``task_space``, the
``tick_loop`` and the compiled step ``kernel`` add MuJoCo's Jacobians, mass matrix and integrator.
Nothing here imports Gymnasium; ``import drrac_gym.control`` needs only NumPy and MuJoCo.
"""

from .arm_batch import BatchArmController, BatchOutput, available_cores
from .arm_controller import (
    TORQUE_HOLDS,
    ArmController,
    ControlOutput,
    check_joint_motors,
    torque_limits,
)
from .command import (
    ORIENTATION_FORMS,
    lyapunov_function,
    orientation_energy,
    orientation_error,
    task_acceleration,
)
from .controller import BatchLawResult, ResolvedAccelerationController
from .damping import (
    SINGULAR_BAND,
    ConstantDamping,
    DampingSchedule,
    LinWuDamping,
    NakamuraDamping,
    as_damping,
)
from .laws import (
    LAW_NAMES,
    LawResult,
    damped_pinv,
    darac_acceleration,
    drrac_acceleration,
    rac_acceleration,
    singular_values,
    svd,
    wampler_leifer_acceleration,
)
from .rotations import (
    mat_to_quat,
    quat_conjugate,
    quat_multiply,
    quat_to_mat,
    quat_to_rotvec,
    quaternion_angle,
    rotvec_to_quat,
)
from .spec import ControllerSpec
from .task_space import AXES, PoseSpace, PositionSpace, TaskSpace
from .tick_loop import FAILURE_JOINT_SPEED, TickLoop, TickRecords

__all__ = [
    "AXES",
    "FAILURE_JOINT_SPEED",
    "LAW_NAMES",
    "ORIENTATION_FORMS",
    "SINGULAR_BAND",
    "TORQUE_HOLDS",
    "ArmController",
    "BatchArmController",
    "BatchLawResult",
    "BatchOutput",
    "ConstantDamping",
    "ControlOutput",
    "ControllerSpec",
    "DampingSchedule",
    "LawResult",
    "LinWuDamping",
    "NakamuraDamping",
    "PoseSpace",
    "PositionSpace",
    "ResolvedAccelerationController",
    "TaskSpace",
    "TickLoop",
    "TickRecords",
    "as_damping",
    "available_cores",
    "check_joint_motors",
    "damped_pinv",
    "darac_acceleration",
    "drrac_acceleration",
    "lyapunov_function",
    "mat_to_quat",
    "orientation_energy",
    "orientation_error",
    "quat_conjugate",
    "quat_multiply",
    "quat_to_mat",
    "quat_to_rotvec",
    "quaternion_angle",
    "rac_acceleration",
    "rotvec_to_quat",
    "singular_values",
    "svd",
    "task_acceleration",
    "torque_limits",
    "wampler_leifer_acceleration",
]
