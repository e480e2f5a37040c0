"""The Panda's MuJoCo model, and MuJoCo's kinematics of its end-effector one configuration at a
time (what the IK, the branch test and the reachable set's refinement call thousands of times a
reset: a tenth of the cost of the analytic :mod:`~drrac_gym.robots.panda.kinematics`, which the
tests check it against)."""

from __future__ import annotations

import mujoco
import numpy as np

from drrac_gym.robots.base import ASSETS
from drrac_gym.robots.panda.params import FLANGE_D

__all__ = ["PANDA_XML_PATH", "SiteKinematics", "load_panda_model"]

#: Path of the shipped MJCF file.
PANDA_XML_PATH = ASSETS / "panda.xml"


def load_panda_model(ee_offset: float = 0.0) -> mujoco.MjModel:
    """The compiled ``panda.xml`` with site ``ee`` moved ``ee_offset`` (m) past the flange along
    its z axis."""
    model = mujoco.MjModel.from_xml_path(str(PANDA_XML_PATH))
    model.site_pos[model.site("ee").id] = (0.0, 0.0, FLANGE_D + ee_offset)
    return model


class SiteKinematics:
    """Pose and geometric Jacobian of site ``ee`` (frame 0) at a configuration q (7,) [rad], on a
    scratch ``MjData`` of its own."""

    def __init__(self, ee_offset: float = 0.0) -> None:
        self.model = load_panda_model(ee_offset)
        self.data = mujoco.MjData(self.model)
        self.site = self.model.site("ee").id

    def pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position (3,) [m] and rotation matrix (3, 3)."""
        self.data.qpos[:] = q
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.site_xpos[self.site].copy(), self.data.site_xmat[self.site].reshape(3, 3).copy()

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """[J_v (m/rad); J_ω] (6, 7)."""
        self.data.qpos[:] = q
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        jac = np.zeros((6, 7))
        mujoco.mj_jacSite(self.model, self.data, jac[:3], jac[3:], self.site)
        return jac
