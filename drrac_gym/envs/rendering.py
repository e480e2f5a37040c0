"""Rendering with MuJoCo's own renderer, plus scene markers (goal, target, workspace boundary,
end-effector trail).

No OpenGL context exists until the first frame is asked for. Headless machines need
``MUJOCO_GL=egl`` or ``MUJOCO_GL=osmesa`` (Debian: ``libosmesa6``) set before MuJoCo is imported,
which ``import drrac_gym`` does by itself (:mod:`drrac_gym.gl`); without a usable backend the
first frame raises :class:`~drrac_gym.errors.RenderingUnavailableError` saying what to set.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

import mujoco
import numpy as np

from drrac_gym.gl import require_offscreen_backend

GOAL_RGBA = (0.1, 0.85, 0.2, 0.6)  # see-through: a pose goal sits on the wrist
TARGET_RGBA = (0.95, 0.85, 0.1, 1.0)
BOUNDARY_RGBA = (0.3, 0.3, 0.9, 0.6)
TRAIL_RGBA = (0.9, 0.3, 0.1, 0.6)
#: Width of the drawn lines (trail, two-link circles), pixels.
LINE_WIDTH = 2.0
#: Fainter than the two-link circles: the PUMA's cylinder is a solid that hides the arm's base.
CYLINDER_RGBA = (0.3, 0.3, 0.9, 0.15)


@dataclass(frozen=True)
class Marker:
    """A decoration drawn into the scene each frame (world frame, m)."""

    type: mujoco.mjtGeom
    size: tuple[float, float, float]
    pos: np.ndarray
    rgba: tuple[float, float, float, float]
    mat: np.ndarray | None = None
    to: np.ndarray | None = None  # for connectors (a line from pos to to)


def sphere(pos: np.ndarray, radius: float, rgba: tuple[float, ...]) -> Marker:
    return Marker(mujoco.mjtGeom.mjGEOM_SPHERE, (radius, radius, radius), np.asarray(pos), rgba)


def polyline(points: np.ndarray, width: float, rgba: tuple[float, ...]) -> list[Marker]:
    """Lines ``width`` pixels wide joining consecutive ``points`` (k, 3). (Lines, not capsules:
    a software renderer draws a capsule marker about 5 times slower.)"""
    return [
        Marker(mujoco.mjtGeom.mjGEOM_LINE, (width, 0, 0), a, rgba, to=b)
        for a, b in pairwise(points)
    ]


def circle(center: np.ndarray, radius: float, width: float, rgba: tuple[float, ...],
           segments: int = 72) -> list[Marker]:
    """Horizontal circle of ``radius`` about ``center`` (3,), lines ``width`` pixels wide."""
    angles = np.linspace(0.0, 2.0 * np.pi, segments + 1)
    points = center + radius * np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], 1)
    return polyline(points, width, rgba)


def _add(scene: mujoco.MjvScene, marker: Marker) -> None:
    if scene.ngeom >= scene.maxgeom:
        return
    geom = scene.geoms[scene.ngeom]
    mat = np.eye(3).ravel() if marker.mat is None else np.asarray(marker.mat, float).ravel()
    mujoco.mjv_initGeom(geom, marker.type, np.asarray(marker.size, float), marker.pos, mat,
                        np.asarray(marker.rgba, np.float32))
    if marker.to is not None:
        mujoco.mjv_connector(geom, marker.type, marker.size[0], marker.pos, marker.to)
    scene.ngeom += 1


class ArmRenderer:
    """``rgb_array`` frames through ``mujoco.Renderer``; ``human`` through MuJoCo's passive viewer.

    ``camera`` is a camera name or id of the model, or -1 for MuJoCo's free camera (set up by the
    XML's ``<statistic>`` and ``<global azimuth elevation>``). The XMLs declare a 1280 × 960
    offscreen buffer; a larger frame grows the model's buffer before the GL context is made, so
    any ``width`` × ``height`` works (the GL driver's own limit aside).
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, mode: str, width: int,
                 height: int, camera: str | int) -> None:
        self.model, self.data, self.mode, self.camera = model, data, mode, camera
        self._renderer = None
        self._viewer = None
        if mode == "rgb_array":
            require_offscreen_backend()
            model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
            model.vis.global_.offheight = max(model.vis.global_.offheight, height)
            self._renderer = mujoco.Renderer(model, height=height, width=width, max_geom=4000)
        else:
            from mujoco import viewer  # deferred: it needs GLFW and a display (human mode)

            self._viewer = viewer.launch_passive(model, data)
            if camera != -1:  # start on the env's camera; the viewer's Esc frees it
                with self._viewer.lock():
                    self._viewer.cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
                    self._viewer.cam.fixedcamid = (
                        camera if isinstance(camera, int) else model.camera(camera).id
                    )

    def render(self, markers: list[Marker]) -> np.ndarray | None:
        if self._renderer is not None:
            self._renderer.update_scene(self.data, camera=self.camera)
            for marker in markers:
                _add(self._renderer.scene, marker)
            return self._renderer.render()
        with self._viewer.lock():
            self._viewer.user_scn.ngeom = 0
            for marker in markers:
                _add(self._viewer.user_scn, marker)
        self._viewer.sync()
        return None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
