"""Task spaces of the controller: which end-effector quantity is controlled, and its error.

A task space picks rows of the site's 6-row geometric Jacobian ``[J_p; J_r]`` (MuJoCo's
``mj_jacSite``: translational rows in the world frame, rotational rows as world-frame angular
velocity) and defines the task state x and the error e of eq. (6):

- :class:`PositionSpace`: the site position on selected axes (``"xy"`` for a planar arm,
  ``"xyz"``), x in m relative to the robot base, e = x_target − x.
- :class:`PoseSpace`: the site position (3) and orientation, x = [position (3); unit quaternion
  [w, x, y, z] with w >= 0], e = [r_d − r; e_o] with e_o = f(θ) u (:func:`orientation_error`, one
  of the four forms of section 2); the task Jacobian is 6 × n.

Both are frozen and hold no state; they run once per control tick, so they work on preallocated
arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drrac_gym import validation as check
from drrac_gym.errors import InvalidArgumentError

from .command import ORIENTATION_FORMS, orientation_error

__all__ = ["AXES", "PoseSpace", "PositionSpace", "TaskSpace"]

#: Axis names of a position task, in the base frame.
AXES = "xyz"


def _axes(value: object) -> tuple[int, ...]:
    if not isinstance(value, str) or not value or any(a not in AXES for a in value) or len(
        set(value)
    ) != len(value):
        raise InvalidArgumentError(
            f"task_axes must be distinct letters of 'xyz' in order, e.g. 'xy' or 'xyz'; got {value!r}"
        )
    axes = tuple(AXES.index(a) for a in value)
    if list(axes) != sorted(axes):
        raise InvalidArgumentError(f"task_axes must be in x, y, z order; got {value!r}")
    return axes


@dataclass(frozen=True)
class PositionSpace:
    """Position of the site on ``axes`` (m, base frame): m = p = len(axes) rows."""

    axes: str = "xyz"
    rows: tuple[int, ...] = field(init=False)
    _index: slice | list[int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        rows = _axes(self.axes)
        object.__setattr__(self, "rows", rows)
        contiguous = rows == tuple(range(rows[0], rows[0] + len(rows)))
        object.__setattr__(self, "_index", slice(rows[0], rows[-1] + 1) if contiguous else list(rows))

    @property
    def position_dim(self) -> int:
        """p: the position components of x."""
        return len(self.rows)

    @property
    def dim(self) -> int:
        """m: rows of the task Jacobian."""
        return len(self.rows)

    @property
    def state_dim(self) -> int:
        """Size of x (and of a target)."""
        return len(self.rows)

    @property
    def needs_rotation(self) -> bool:
        return False

    def state(self, xpos: np.ndarray, xquat: np.ndarray, base: np.ndarray) -> np.ndarray:
        """x (N, p) [m, base frame] of N arms from their sites' world positions ``xpos`` (N, 3)
        and the base origin ``base`` (3,); ``xquat`` is unused."""
        index = self._index
        return xpos[:, index] - base[index]

    def error(self, x: np.ndarray, target: np.ndarray) -> np.ndarray:
        """e = target − x (p,) or (N, p) [m]."""
        return target - x


@dataclass(frozen=True)
class PoseSpace:
    """Position (3) and orientation of the site: m = 6 rows, x of 7 numbers.

    ``form`` is f(θ) of the orientation error, one of :data:`ORIENTATION_FORMS`. Near θ = 0,
    ``"theta"`` and ``"sin"`` give e_o ≈ θu, so the orientation rows run at the stated K_P;
    ``"sin_half"`` and ``"tan_half"`` give e_o ≈ θu/2, which halves the effective stiffness
    (K_P/2: with K_P 64, K_D 16 the orientation loop has damping ratio √2 ≈ 1.41, not 1).
    """

    form: str = "sin_half"
    rows: tuple[int, ...] = (0, 1, 2, 3, 4, 5)

    def __post_init__(self) -> None:
        check.choice("orientation_error", self.form, ORIENTATION_FORMS)

    position_dim = 3
    dim = 6
    state_dim = 7
    needs_rotation = True

    def state(self, xpos: np.ndarray, xquat: np.ndarray, base: np.ndarray) -> np.ndarray:
        """x (N, 7) = [position − base (3); quaternion (4), w >= 0] of N arms from their sites'
        world positions (N, 3) and orientations (N, 4) (``mju_mat2Quat`` of the site rotation;
        the base frame's axes are the world's)."""
        x = np.empty((xpos.shape[0], 7))
        np.subtract(xpos, base, out=x[:, :3])
        quat = x[:, 3:]
        quat[:] = xquat
        np.negative(quat, out=quat, where=quat[:, :1] < 0.0)
        return x

    def error(self, x: np.ndarray, target: np.ndarray) -> np.ndarray:
        """e = [target position − position (3); e_o (3)], (6,) or (N, 6)."""
        return np.concatenate(
            [target[..., :3] - x[..., :3], orientation_error(target[..., 3:], x[..., 3:], self.form)],
            axis=-1,
        )


TaskSpace = PositionSpace | PoseSpace
