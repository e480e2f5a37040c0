"""Load the PUMA 560 MuJoCo model with the exact consensus inertial parameters.

``drrac_gym/envs/assets/puma560.xml`` (written by
:mod:`drrac_gym.robots.puma560.generate`) cannot carry two of the Corke &
Armstrong-Hélouvry (1994) consensus values, because MuJoCo's compiler rejects them:

* link 1 has zero mass (Armstrong found no value; it does not enter the joint dynamics). Its
  inertia tensor (0, 0.35, 0) in frame {1} is not a valid rigid-body inertia either; only
  Iyy = 0.35 kg·m² matters, because y1 is the joint-1 axis and link 1 only ever spins about
  it. The XML uses mass 1 kg at the origin of frame {1} (a point that never moves) and
  inertia (0.2, 0.35, 0.2): exactly the same joint dynamics.
* link 3's inertia about its centre of mass, (0.066, 0.086, 0.0125), violates the triangle
  inequality (0.066 + 0.0125 < 0.086). The XML uses Izz = 0.0201.

:func:`load_puma560_model` compiles the XML and then writes every link's table values
(``body_mass``, ``body_ipos``, ``body_iquat``, ``body_inertia``) into the compiled
``MjModel``, and recomputes the model's derived constants (``mj_setConst``). MuJoCo's runtime
(CRB, RNE) takes these values as they are, so ``M(q)`` and the bias forces are those of the
parameter table exactly. The inertial frames keep the position and orientation the compiler gave
them (so ``body_sameframe`` stays valid). Always load the PUMA through this function.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from drrac_gym.robots.base import ASSETS
from drrac_gym.robots.puma560 import params as P

#: Path of the shipped MJCF file.
PUMA560_XML_PATH = ASSETS / "puma560.xml"


def apply_consensus_inertia(model: mujoco.MjModel) -> mujoco.MjModel:
    """Write the exact table masses and inertias into a compiled PUMA model (in place)."""
    for i, name in enumerate(P.BODY_NAMES):
        b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if b < 0:
            raise ValueError(f"model has no body {name!r}")
        if not np.allclose(model.body_ipos[b], P.LINK_COM[i], atol=1e-12):
            raise ValueError(f"body {name!r}: inertial position differs from the table")
        if not np.allclose(model.body_iquat[b], [1.0, 0.0, 0.0, 0.0], atol=1e-12):
            raise ValueError(f"body {name!r}: inertial frame is not the DH link frame")
        model.body_mass[b] = P.LINK_MASS[i]
        model.body_ipos[b] = P.LINK_COM[i]
        model.body_iquat[b] = [1.0, 0.0, 0.0, 0.0]
        model.body_inertia[b] = P.LINK_INERTIA_DIAG[i]
    data = mujoco.MjData(model)
    mujoco.mj_setConst(model, data)
    return model


def load_puma560_model(xml_path: str | Path | None = None) -> mujoco.MjModel:
    """Compile ``puma560.xml`` and install the exact consensus inertial parameters."""
    path = Path(xml_path) if xml_path is not None else PUMA560_XML_PATH
    model = mujoco.MjModel.from_xml_path(str(path))
    return apply_consensus_inertia(model)


__all__ = ["PUMA560_XML_PATH", "apply_consensus_inertia", "load_puma560_model"]
