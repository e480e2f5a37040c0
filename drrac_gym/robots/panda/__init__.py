"""The Franka Emika Panda: published parameters (:mod:`.params`), modified-DH kinematics
(:mod:`.kinematics`), the MuJoCo model and its site kinematics (:mod:`.model`), the
joint-limit-aware reachable set and goal branches (:mod:`.reach`) and the
:class:`~drrac_gym.robots.base.Robot` (:mod:`.robot`); the MJCF is ``envs/assets/panda.xml``."""

from drrac_gym.robots.panda.model import PANDA_XML_PATH
from drrac_gym.robots.panda.robot import PandaRobot

__all__ = ["PANDA_XML_PATH", "PandaRobot"]
