"""The Franka Emika Panda's published parameters: kinematics, limits, identified inertias.

Kinematics: Franka's modified (Craig) Denavit–Hartenberg table (Franka Control Interface
documentation, "Robot and interface specifications", Denavit–Hartenberg parameters), one row
(a_{i-1}, d_i, α_{i-1}) per joint i, θ_i = q_i:

    T_{i-1,i} = Rx(α_{i-1}) · Tx(a_{i-1}) · Rz(q_i) · Tz(d_i)                      (m, rad)

and the flange 0.107 m along z_7 (no rotation). Frame 0 is the base.

Limits (same documentation, "Limits for Panda"): joint ranges, joint velocity limits and the
joint torque limits 87 N m (joints 1–4) and 12 N m (joints 5–7).

Inertias: C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca, "Dynamic
identification of the Franka Emika Panda robot with retrieval of feasible parameters using
penalty-based optimization", IEEE Robotics and Automation Letters 4(4), 4147–4154, 2019;
supplementary material, Tables VIII and IX, as published in the authors' repository
(github.com/marcocognetti/FrankaEmikaPandaDynModel, ``matlab/ConvertDynPars2VREP/DynPars2VREP.m``):
per link its mass (kg), centre of mass in the DH link frame i (m), and inertia tensor about the
centre of mass with axes parallel to frame i (kg m², Ixx, Ixy, Ixz, Iyy, Iyz, Izz). The paper
also identifies joint friction (a sigmoid model per joint); it is left out here (the model is
frictionless, as the PUMA's), and no motor armature is added (the identified link inertias are
what the joints see).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "DH", "FLANGE_D", "INERTIA", "LINK_COM", "LINK_INERTIA", "LINK_MASS", "QLIM", "QREADY",
    "TORQUE_LIMIT", "VELOCITY_LIMIT",
]

#: Modified DH rows (a_{i-1} [m], d_i [m], α_{i-1} [rad]) of joints 1–7.
DH = np.array([
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -np.pi / 2),
    (0.0, 0.316, np.pi / 2),
    (0.0825, 0.0, np.pi / 2),
    (-0.0825, 0.384, -np.pi / 2),
    (0.0, 0.0, np.pi / 2),
    (0.088, 0.0, np.pi / 2),
])
#: The flange frame F: Tz(0.107) from frame 7 [m].
FLANGE_D = 0.107

#: Joint ranges (7, 2) [rad] (q_min, q_max).
QLIM = np.array([
    (-2.8973, 2.8973),
    (-1.7628, 1.7628),
    (-2.8973, 2.8973),
    (-3.0718, -0.0698),
    (-2.8973, 2.8973),
    (-0.0175, 3.7525),
    (-2.8973, 2.8973),
])
#: Joint velocity limits (7,) [rad/s].
VELOCITY_LIMIT = np.array([2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100])
#: Joint torque limits (7,) [N m].
TORQUE_LIMIT = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
#: Franka's "ready" configuration (libfranka's examples) [rad]: inside every range, off
#: singularities; the default start of the numerical IK.
QREADY = np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])

#: Gaz et al. (2019), Tables VIII–IX: link masses (7,) [kg] ...
LINK_MASS = np.array([4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 7.35522e-01])
#: ... centres of mass (7, 3) in the DH link frames [m] ...
LINK_COM = np.array([
    (3.875e-03, 2.081e-03, 0.0),
    (-3.141e-03, -2.872e-02, 3.495e-03),
    (2.7518e-02, 3.9252e-02, -6.6502e-02),
    (-5.317e-02, 1.04419e-01, 2.7454e-02),
    (-1.1953e-02, 4.1065e-02, -3.8437e-02),
    (6.0149e-02, -1.4117e-02, -1.0517e-02),
    (1.0517e-02, -4.252e-03, 6.1597e-02),
])
#: ... and inertia tensors about the centre of mass, axes of the link frame, (7, 6) as
#: (Ixx, Ixy, Ixz, Iyy, Iyz, Izz) [kg m²].
INERTIA = np.array([
    (7.0337e-01, -1.3900e-04, 6.7720e-03, 7.0661e-01, 1.9169e-02, 9.1170e-03),
    (7.9620e-03, -3.9250e-03, 1.0254e-02, 2.8110e-02, 7.0400e-04, 2.5995e-02),
    (3.7242e-02, -4.7610e-03, -1.1396e-02, 3.6155e-02, -1.2805e-02, 1.0830e-02),
    (2.5853e-02, 7.7960e-03, -1.3320e-03, 1.9552e-02, 8.6410e-03, 2.8323e-02),
    (3.5549e-02, -2.1170e-03, -4.0370e-03, 2.9474e-02, 2.2900e-04, 8.6270e-03),
    (1.9640e-03, 1.0900e-04, -1.1580e-03, 4.3540e-03, 3.4100e-04, 5.4330e-03),
    (1.2516e-02, -4.2800e-04, -1.1960e-03, 1.0027e-02, -7.4100e-04, 4.8150e-03),
])


def inertia_matrix(row: np.ndarray) -> np.ndarray:
    """The symmetric 3 × 3 tensor of an :data:`INERTIA` row (Ixx, Ixy, Ixz, Iyy, Iyz, Izz)."""
    xx, xy, xz, yy, yz, zz = row
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


#: The tensors (7, 3, 3) [kg m²].
LINK_INERTIA = np.array([inertia_matrix(r) for r in INERTIA])
