"""PUMA 560 parameter table: standard DH kinematics and consensus dynamics.

Source
------
The values are those of the ``Puma560`` standard-DH model (``roboticstoolbox.models.DH.Puma560``)
of Peter Corke's Robotics Toolbox for Python, which in turn are

* kinematic and inertial parameters: P. Corke and B. Armstrong-Hélouvry, "A search for consensus
  among model parameters reported for the PUMA 560 robot", Proc. IEEE ICRA, San Diego, 1994,
  pp. 1608-1613 (with D3 = 150.05 mm, closer to Lee, Armstrong-Khatib-Burdick 1986 and Tarn);
* joint limits: Wang & Chen, "A combined optimization method for solving the inverse kinematics
  problem", IEEE Trans. Robotics and Automation 7(4), 1991 -- the limits of the toolbox's
  classic table (also MATLAB RTB ``mdl_puma560``): q1 ±160°, q2 [-45°, 225°], q3 [-225°, 45°],
  q4 [-110°, 170°], q5 ±100°, q6 ±266°. (Recent toolbox releases comment these out in favour of
  wider, unreferenced limits; the referenced ones are kept here.)

Conventions (all SI: m, rad, kg, kg·m²)
------------------------------------------
* Standard DH, link i: ``A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``. Frame {0} is at the
  shoulder (intersection of joint axes 1 and 2), z up along joint 1. The toolbox puts the
  0.672 m pedestal into d1; here d1 = 0 and the pedestal is a separate base offset
  (:data:`BASE_HEIGHT`).
* ``LINK_COM[i]``: centre of mass of link i+1 in DH frame {i+1}; ``LINK_INERTIA[i]``: its inertia
  tensor about the centre of mass, axes parallel to DH frame {i+1} (the consensus table has no
  products of inertia).
* Motor inertia ``JM`` (at the motor) and gear ratio ``G``; reflected to the joint as armature
  ``ARMATURE = JM * G**2``. Friction (the toolbox's B, Tc) is deliberately not modelled.
* Two consensus values are not physical rigid bodies and are rejected by MuJoCo's compiler:
  link 1 has zero mass (only its inertia about the joint-1 axis, 0.35 kg·m² = its Iyy in frame
  {1}, enters the dynamics) and link 3's inertia violates the triangle inequality
  (0.066 + 0.0125 < 0.086). See :mod:`drrac_gym.robots.puma560.model`.
"""

from __future__ import annotations

import numpy as np

_DEG = np.pi / 180.0

#: Height of DH frame {0} (the shoulder) above the mounting surface (m).
BASE_HEIGHT = 0.672

# Kinematics (standard DH; d1 = 0, the pedestal is BASE_HEIGHT).
A2 = 0.4318
A3 = 0.0203
D3 = 0.15005
D4 = 0.4318

#: DH table, one row per link: (d, a, alpha); theta is the joint variable (zero offsets).
DH_D = np.array([0.0, 0.0, D3, D4, 0.0, 0.0])
DH_A = np.array([0.0, A2, A3, 0.0, 0.0, 0.0])
DH_ALPHA = np.array([np.pi / 2, 0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, 0.0])

# Dynamics (Corke & Armstrong-Hélouvry 1994 consensus).
LINK_MASS = np.array([0.0, 17.4, 4.8, 0.82, 0.34, 0.09])
LINK_COM = np.array(
    [
        [0.0, 0.0, 0.0],
        [-0.3638, 0.006, 0.2275],
        [-0.0203, -0.0141, 0.070],
        [0.0, 0.019, 0.0],
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 0.032],
    ]
)
#: Principal moments (Ixx, Iyy, Izz) about the COM in the DH link frame.
LINK_INERTIA_DIAG = np.array(
    [
        [0.0, 0.35, 0.0],
        [0.13, 0.524, 0.539],
        [0.066, 0.086, 0.0125],
        [1.8e-3, 1.3e-3, 1.8e-3],
        [0.3e-3, 0.4e-3, 0.3e-3],
        [0.15e-3, 0.15e-3, 0.04e-3],
    ]
)
#: Full 3x3 inertia tensors about the COM (diagonal: the table has no products of inertia).
LINK_INERTIA = np.array([np.diag(d) for d in LINK_INERTIA_DIAG])

#: Motor rotor inertia (kg·m², at the motor) and gear ratio (signed, as in the toolbox).
JM = np.array([200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6])
G = np.array([-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686])
#: Reflected motor inertia at the joint, Jm·G² (kg·m²): MuJoCo joint ``armature``.
ARMATURE = JM * G**2

#: Peak joint torques (N·m), the actuator limits of the v1 envs (MJCF ``ctrlrange`` of motors
#: a1..a6): B. Armstrong, O. Khatib, J. Burdick, "The explicit dynamic model and inertial
#: parameters of the PUMA 560 arm", Proc. IEEE ICRA 1986, pp. 510-518, Table 7 "Maximum
#: Torque" (the figures the time-optimal trajectory literature uses for the PUMA 560).
TORQUE_LIMITS = np.array([97.6, 186.4, 89.4, 24.2, 20.1, 21.3])

#: Joint limits (rad), rows (min, max), Wang & Chen 1991.
QLIM = (
    np.array(
        [
            [-160.0, 160.0],
            [-45.0, 225.0],
            [-225.0, 45.0],
            [-110.0, 170.0],
            [-100.0, 100.0],
            [-266.0, 266.0],
        ]
    )
    * _DEG
)

#: Named configurations, as in the toolbox.
QZ = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])  # zero angles, L shape
QR = np.array([0.0, np.pi / 2, -np.pi / 2, 0.0, 0.0, 0.0])  # ready: arm straight up
QS = np.array([0.0, 0.0, -np.pi / 2, 0.0, 0.0, 0.0])  # stretched out along x
#: Nominal table-top pose. Its q3 = π lies outside QLIM[2]; the equivalent −π lies inside.
QN = np.array([0.0, np.pi / 4, np.pi, 0.0, np.pi / 4, 0.0])

#: Standard gravity used by the MJCF model (m/s²).
GRAVITY = 9.81

JOINT_NAMES = ("j1", "j2", "j3", "j4", "j5", "j6")
ACTUATOR_NAMES = ("a1", "a2", "a3", "a4", "a5", "a6")
BODY_NAMES = ("link1", "link2", "link3", "link4", "link5", "link6")

__all__ = [
    "A2",
    "A3",
    "ACTUATOR_NAMES",
    "ARMATURE",
    "BASE_HEIGHT",
    "BODY_NAMES",
    "D3",
    "D4",
    "DH_A",
    "DH_ALPHA",
    "DH_D",
    "GRAVITY",
    "JM",
    "JOINT_NAMES",
    "LINK_COM",
    "LINK_INERTIA",
    "LINK_INERTIA_DIAG",
    "LINK_MASS",
    "QLIM",
    "QN",
    "QR",
    "QS",
    "QZ",
    "TORQUE_LIMITS",
    "G",
]
