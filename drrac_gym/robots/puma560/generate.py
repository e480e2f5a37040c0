"""Generate ``puma560.xml``, the MJCF model of the PUMA 560, from the parameter table.

Run ``python -m drrac_gym.robots.puma560.generate`` to rewrite the shipped file; a test
checks that the shipped XML is exactly :func:`generate_xml`'s output.

Construction: MuJoCo body ``link<i>`` *is* DH frame {i}. Relative to its parent (frame {i-1})
it sits at ``Tz(d_i) Tx(a_i) Rx(alpha_i)`` (the zero-angle pose); its hinge ``j<i>`` turns it
about the DH axis z_{i-1}, which in frame {i} has direction ``(0, sin alpha_i, cos alpha_i)``
and passes through ``-(a_i, d_i sin alpha_i, d_i cos alpha_i)``. So ``xpos``/``xmat`` of the
bodies are the DH frames, qpos = 0 is the DH zero (the L shape) and the joint signs are the DH
ones. Frame {0} (body ``base``) is at world (0, 0, 0.672), on the visual pedestal.

Inertia: explicit ``<inertial>`` per link, in its DH frame, from
:mod:`drrac_gym.robots.puma560.params`; geoms are massless visuals, and contacts are off. Two
consensus values cannot be compiled (link 1 mass 0; link 3 inertia violates the triangle
inequality): the XML holds valid stand-ins and :func:`drrac_gym.robots.puma560.model.
load_puma560_model` writes the exact table into the compiled model.
"""

from __future__ import annotations

import numpy as np

from drrac_gym.robots.puma560 import params as P
from drrac_gym.robots.puma560.model import PUMA560_XML_PATH

#: Compilable stand-ins (mass, diag inertia) for links whose consensus values MuJoCo rejects.
#: Link 1: the mass sits at the origin of frame {1}, a fixed point (on the joint-1 axis at the
#: shoulder), and link 1 only ever spins about y1 = z0, so any mass there and any Ixx, Izz give
#: exactly the same joint dynamics; only Iyy = 0.35 matters. Link 3: Izz raised 0.0125 -> 0.0201.
STANDINS = {
    0: (1.0, (0.2, 0.35, 0.2)),
    2: (P.LINK_MASS[2], (0.066, 0.086, 0.0201)),
}

# Visual geometry per link, in its DH frame: (type, size, fromto, rgba-name).
_VISUALS: dict[int, list[tuple[str, str, tuple[float, ...], str]]] = {
    0: [
        ("cylinder", "0.09", (0.0, -0.26, 0.0, 0.0, 0.0, 0.0), "grey"),
        ("cylinder", "0.095", (0.0, 0.0, -0.1, 0.0, 0.0, 0.12), "grey"),
    ],
    1: [
        ("capsule", "0.07", (-P.A2, 0.0, 0.0, 0.0, 0.0, 0.0), "cream"),
        ("cylinder", "0.075", (-P.A2, 0.0, 0.0, -P.A2, 0.0, 0.12), "cream"),
        ("cylinder", "0.065", (0.0, 0.0, 0.0, 0.0, 0.0, P.D3), "cream"),
    ],
    2: [
        ("capsule", "0.05", (-P.A3, 0.0, 0.0, 0.0, 0.0, P.D4 - 0.07), "cream"),
        ("cylinder", "0.06", (-P.A3, P.D3 - 0.06, 0.0, -P.A3, P.D3 + 0.01, 0.0), "cream"),
    ],
    3: [
        ("cylinder", "0.042", (0.0, -0.07, 0.0, 0.0, -0.03, 0.0), "grey"),
        ("cylinder", "0.035", (0.0, 0.0, -0.04, 0.0, 0.0, 0.04), "grey"),
    ],
    4: [
        ("sphere", "0.03", (), "dark"),
        ("capsule", "0.022", (0.0, 0.0, 0.0, 0.0, 0.0, 0.04), "dark"),
    ],
    5: [
        ("cylinder", "0.032", (0.0, 0.0, 0.045, 0.0, 0.0, 0.058), "dark"),
        ("box", "0.012 0.004 0.003", (), "red"),
    ],
}

#: Named cameras: (name, eye, look-at point), world frame (m). The shoulder is at z = 0.672 and
#: the wrist centre reaches 0.877 m from it; the paper's experiments run at z = 0.8 above it,
#: around the top of the d3 cylinder, which "upper" frames.
CAMERAS = (
    ("three_quarter", (1.75, -1.5, 1.95), (0.0, 0.0, 0.95)),
    ("top", (0.0, 0.0, 3.2), (0.0, 0.0, 0.0)),
    ("upper", (0.9, -0.75, 1.9), (0.0, 0.0, 1.36)),
)
#: MuJoCo's free camera (``camera=-1``, the interactive viewer): it looks at ``center`` from
#: 1.5 × ``extent`` (m) at this azimuth and elevation (degrees).
FREE_CAMERA = {"center": (0.0, 0.0, 0.95), "extent": 1.6, "azimuth": 140.0, "elevation": -25.0}

_RGBA = {
    "grey": "0.55 0.55 0.58 1",
    "cream": "0.86 0.84 0.76 1",
    "dark": "0.25 0.25 0.28 1",
    "red": "0.8 0.15 0.1 1",
}


def _f(x: float) -> str:
    """Shortest round-trip decimal; exact zeros for values that are zero up to rounding."""
    x = float(x)
    if abs(x) < 1e-15:
        x = 0.0
    s = repr(x)
    return "0" if s == "-0.0" or s == "0.0" else s


def _v(xs) -> str:
    return " ".join(_f(x) for x in xs)


def _camera_xml(name: str, eye: tuple[float, ...], target: tuple[float, ...]) -> str:
    """A fixed camera at ``eye`` looking at ``target``, image x axis horizontal (world frame)."""
    eye_v = np.asarray(eye, float)
    forward = np.asarray(target, float) - eye_v
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, (0.0, 0.0, 1.0))
    if np.linalg.norm(right) < 1e-9:  # looking straight down: image x along world x
        right = np.array([1.0, 0.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    axes = _v(np.round(np.r_[right, up], 6))
    return f'    <camera name="{name}" pos="{_v(eye)}" xyaxes="{axes}" fovy="45"/>'


def _link_xml(i: int, indent: str) -> list[str]:
    d, a, alpha = P.DH_D[i], P.DH_A[i], P.DH_ALPHA[i]
    sa = float(np.round(np.sin(alpha), 15))
    ca = float(np.round(np.cos(alpha), 15))
    pos = (a, 0.0, d)
    quat = (np.cos(alpha / 2), np.sin(alpha / 2), 0.0, 0.0)
    axis = (0.0, sa, ca)
    jpos = (-a, -d * sa, -d * ca)
    name = P.BODY_NAMES[i]
    lines = [f'{indent}<body name="{name}" pos="{_v(pos)}" quat="{_v(quat)}">']
    ind = indent + "  "
    lines.append(
        f'{ind}<joint name="{P.JOINT_NAMES[i]}" type="hinge" pos="{_v(jpos)}" axis="{_v(axis)}"'
        f' limited="true" range="{_v(P.QLIM[i])}" armature="{_f(P.ARMATURE[i])}"'
        f' damping="0" frictionloss="0"/>'
    )
    mass, diag = float(P.LINK_MASS[i]), tuple(P.LINK_INERTIA_DIAG[i])
    if i in STANDINS:
        mass, diag = STANDINS[i]
        lines.append(
            f"{ind}<!-- stand-in: the consensus value is mass {_f(P.LINK_MASS[i])}, "
            f"diaginertia {_v(P.LINK_INERTIA_DIAG[i])}; load_puma560_model() writes it -->"
        )
    lines.append(
        f'{ind}<inertial pos="{_v(P.LINK_COM[i])}" mass="{_f(mass)}" diaginertia="{_v(diag)}"/>'
    )
    for gtype, size, fromto, colour in _VISUALS[i]:
        attrs = f'type="{gtype}" size="{size}"'
        if fromto:
            attrs += f' fromto="{_v(fromto)}"'
        elif gtype == "box":
            attrs += ' pos="0.045 0 0.058"'
        lines.append(f'{ind}<geom class="visual" {attrs} rgba="{_RGBA[colour]}"/>')
    if i == 4:
        lines.append(
            f'{ind}<site name="wrist_centre" pos="0 0 0" size="0.012" rgba="0.1 0.6 0.9 1"/>'
        )
    if i == 5:
        lines.append(f'{ind}<site name="flange" pos="0 0 0" size="0.008" rgba="0.9 0.6 0.1 1"/>')
    if i + 1 < 6:
        lines.extend(_link_xml(i + 1, ind))
    lines.append(f"{indent}</body>")
    return lines


def generate_xml() -> str:
    """Return the MJCF text of the PUMA 560 model."""
    h = P.BASE_HEIGHT
    out = [
        '<mujoco model="puma560">',
        "  <!-- Generated by drrac_gym/robots/puma560/generate.py; do not edit by hand.",
        "       Unimation PUMA 560, standard DH and the Corke & Armstrong-Helouvry (1994)",
        "       consensus parameters (as roboticstoolbox-python's DH Puma560); joint limits",
        "       Wang & Chen (1991). Body link<i> is DH frame {i}; frame {0} (body base) is the",
        f"       shoulder, at world (0, 0, {_f(h)}) on the visual pedestal, axes parallel to world.",
        "       Joints j1..j6 follow the DH zero and signs (qpos = 0 is the L shape);",
        "       armature = Jm G^2 (motor inertia reflected through the gear ratio); no",
        "       friction, no damping; motors a1..a6 apply joint torques in N m, limited to the",
        "       peak torques of Armstrong, Khatib & Burdick (1986, Table 7) by ctrlrange (the v0",
        "       envs disable the clamp, mjDSBL_CLAMPCTRL: the paper's ideal computed torque).",
        "       Inertia: explicit <inertial> in the DH link frames; geoms are massless visuals",
        "       and contacts are disabled. Two consensus values do not compile (link 1 has",
        "       zero mass; link 3's inertia 0.066, 0.086, 0.0125 violates the triangle",
        "       inequality): they carry valid stand-ins here, and",
        "       drrac_gym.robots.puma560.load_puma560_model() writes the exact values",
        "       into the compiled model. Load the model with that function. -->",
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="false"/>',
        f'  <option timestep="0.001" integrator="Euler" gravity="0 0 {_f(-P.GRAVITY)}">',
        '    <flag contact="disable"/>',
        "  </option>",
        (
            f'  <statistic center="{_v(FREE_CAMERA["center"])}"'
            f' extent="{_f(FREE_CAMERA["extent"])}"/>'
        ),
        "  <visual>",
        (
            f'    <global offwidth="1280" offheight="960" azimuth="{_f(FREE_CAMERA["azimuth"])}"'
            f' elevation="{_f(FREE_CAMERA["elevation"])}"/>'
        ),
        '    <headlight ambient="0.3 0.3 0.3" diffuse="0.55 0.55 0.55"/>',
        '    <quality shadowsize="1024"/>',  # MuJoCo's 4096 doubles a software render's time
        "  </visual>",
        "  <asset>",
        (
            '    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.8 0.85 0.9"'
            ' rgb2="0.4 0.43 0.47" width="32" height="512"/>'
        ),
        (
            '    <texture name="grid" type="2d" builtin="checker" rgb1="0.42 0.44 0.47"'
            ' rgb2="0.37 0.39 0.42" width="256" height="256"/>'
        ),
        '    <material name="floor" texture="grid" texrepeat="8 8"/>',
        "  </asset>",
        "  <default>",
        '    <default class="visual">',
        '      <geom contype="0" conaffinity="0" group="1" mass="0" density="0"/>',
        "    </default>",
        "  </default>",
        "  <worldbody>",
        '    <light name="top" pos="0 0 3" dir="0 0 -1" directional="true"/>',
        '    <geom name="floor" class="visual" type="plane" size="2 2 0.05" material="floor"/>',
        (
            f'    <geom name="pedestal" class="visual" type="cylinder" size="0.11"'
            f' fromto="0 0 0 0 0 {_f(h - 0.26)}" rgba="0.4 0.4 0.43 1"/>'
        ),
        *(_camera_xml(*camera) for camera in CAMERAS),
        f'    <body name="base" pos="0 0 {_f(h)}">',
        '      <site name="base_frame" pos="0 0 0" size="0.01" rgba="0.2 0.8 0.2 1"/>',
    ]
    out.extend(_link_xml(0, "      "))
    out.extend(
        [
            "    </body>",
            "  </worldbody>",
            "  <actuator>",
        ]
    )
    for jn, an, limit in zip(P.JOINT_NAMES, P.ACTUATOR_NAMES, P.TORQUE_LIMITS):
        out.append(f'    <motor name="{an}" joint="{jn}" gear="1" ctrllimited="true"'
                   f' ctrlrange="{_f(-limit)} {_f(limit)}"/>')
    out.extend(["  </actuator>", "</mujoco>"])
    return "\n".join(out) + "\n"


def main() -> None:
    PUMA560_XML_PATH.write_text(generate_xml())
    print(f"wrote {PUMA560_XML_PATH}")


if __name__ == "__main__":
    main()
