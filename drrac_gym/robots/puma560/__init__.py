"""The PUMA 560: its parameters, model, kinematics, reachable sets and the robot of its envs.

One module per job, each importable on its own:

* :mod:`~drrac_gym.robots.puma560.params`: the parameter table (standard DH, Corke &
  Armstrong-Hélouvry 1994 consensus dynamics, Wang & Chen 1991 joint limits, peak torques).
* :mod:`~drrac_gym.robots.puma560.kinematics`: frames (DH frame {0}, the paper's Craig frame),
  forward kinematics and Jacobians in pure NumPy.
* :mod:`~drrac_gym.robots.puma560.ik`: closed-form IK on a branch, angle wrapping into the limits.
* :mod:`~drrac_gym.robots.puma560.workspace`: the wrist centre's kinematic reachable set.
* :mod:`~drrac_gym.robots.puma560.limits`: the reachable set within the joint limits and the
  branch-aware paths of the v1 goals.
* :mod:`~drrac_gym.robots.puma560.model`: the compiled MuJoCo model with the exact inertias.
* :mod:`~drrac_gym.robots.puma560.generate`: the generator of ``envs/assets/puma560.xml``
  (``python -m drrac_gym.robots.puma560.generate``).
* :mod:`~drrac_gym.robots.puma560.robot`: :class:`Puma560Robot`, the
  :class:`~drrac_gym.robots.base.Robot` of the envs (:data:`PUMA560`, :data:`PUMA560_V1`).

The public names of these modules (but the generator's) are importable from this package.
"""

from drrac_gym.robots.puma560.ik import (
    Puma560Kinematics,
    ik_pose,
    ik_wrist_centre,
    within_limits,
    wrap_to_limits,
)
from drrac_gym.robots.puma560.kinematics import (
    L2,
    L3,
    PHI3,
    base_to_paper,
    dh_transform,
    fk,
    flange_jacobian,
    link_transforms,
    paper_to_base,
    wrist_centre,
    wrist_centre_jacobian,
)
from drrac_gym.robots.puma560.limits import (
    BRANCHES,
    Puma560LimitedWorkspace,
    branch_of,
    nearest_turn,
    on_branch_path,
    on_branch_pose_path,
)
from drrac_gym.robots.puma560.model import (
    PUMA560_XML_PATH,
    apply_consensus_inertia,
    load_puma560_model,
)
from drrac_gym.robots.puma560.params import A2, A3, D3, D4, QLIM, QN, QR, QS, QZ
from drrac_gym.robots.puma560.robot import (
    DEFAULT_BRANCH,
    PUMA560,
    PUMA560_V1,
    Puma560Robot,
    parse_branch,
)
from drrac_gym.robots.puma560.workspace import Puma560WristWorkspace

__all__ = [
    "A2",
    "A3",
    "BRANCHES",
    "D3",
    "D4",
    "DEFAULT_BRANCH",
    "L2",
    "L3",
    "PHI3",
    "PUMA560",
    "PUMA560_V1",
    "PUMA560_XML_PATH",
    "QLIM",
    "QN",
    "QR",
    "QS",
    "QZ",
    "Puma560Kinematics",
    "Puma560LimitedWorkspace",
    "Puma560Robot",
    "Puma560WristWorkspace",
    "apply_consensus_inertia",
    "base_to_paper",
    "branch_of",
    "dh_transform",
    "fk",
    "flange_jacobian",
    "ik_pose",
    "ik_wrist_centre",
    "link_transforms",
    "load_puma560_model",
    "nearest_turn",
    "on_branch_path",
    "on_branch_pose_path",
    "paper_to_base",
    "parse_branch",
    "within_limits",
    "wrap_to_limits",
    "wrist_centre",
    "wrist_centre_jacobian",
]
