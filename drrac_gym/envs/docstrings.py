"""The parts of the envs' docstrings written once: the keyword-argument rows (composed into each
env's ``## Arguments`` table with its own defaults by :func:`arguments_table`) and the v0
version history; :func:`document` fills them into an env class's docstring."""

from __future__ import annotations

import inspect
import re
from collections.abc import Mapping, Sequence

from gymnasium.envs.registration import load_env_creator

from drrac_gym.envs import ENV_SPECS
from drrac_gym.metrics import (
    ORIENTATION_TOLERANCE,
    SETTLE_SPEED,
    SETTLE_TIME,
    SETTLE_TOLERANCE,
    SUCCESS_TOLERANCE,
)

__all__ = ["COMMON_ARGUMENTS", "POSE_V1_ARGUMENTS", "SUCCESS", "V0_HISTORY", "V1_ARGUMENTS",
           "V1_SUCCESS", "arguments_table", "document", "env_page"]

#: (name, default, description) of the keyword arguments every arm env takes; ``{kp}``-style
#: fields are the env's defaults.
COMMON_ARGUMENTS: tuple[tuple[str, str, str], ...] = (
    ("controller", '`"drrac"`', ('`"drrac"` (eq. 24), `"darac"` (eq. 12), `"rac"` (undamped), '
     '`"wampler_leifer"` (eq. 14, C = mean(kd)·I)')),
    ("damping", "`LinWuDamping()`", "ρ schedule of σ_min (eq. 28), or a float for constant ρ"),
    ("kp", "`{kp:g}`", "task-space stiffness K_P (1/s²), scalar or per task row"),
    ("kd", "`{kd:g}`", "task-space damping K_D (1/s), scalar or per task row"),
    ("max_speed", "`{max_speed}`", ("Khatib speed limit V_max (m/s, eqs. 37–38) on the position "
                                     'rows; None for none (`"default"`: the version\'s default)')),
    ("control_period", "`{control_period:g}`", "Δt of the control law (s)"),
    ("physics_timestep", "`{physics_timestep:g}`", "MuJoCo timestep (s); must divide `control_period`"),
    ("ticks_per_step", "`{ticks_per_step}`", "control ticks per env step (the policy rate)"),
    ("torque_hold", '`"physics"`', ('`"physics"`: τ recomputed every physics step (ideal computed '
     'torque); `"control"`: τ held over Δt')),
    ("torque_mode", "`{torque_mode}`", ('under the motors\' limits: `"clip"` (each joint, as MuJoCo '
     'clamps), `"scale"` (τ = h + s·M q̈*, the largest s <= 1 that fits) or `"qp"` (the law\'s '
     'cost over the torque box, solved exactly); see the docs page Actuator limits. Without '
     'limits (v0) the three are the same')),
    ("action_mode", '`"absolute"`', '`"absolute"`, `"goal_offset"`, `"projected_offset"` or `"delta"` (see Action Space)'),
    ("action_scale", "mode default", ('m per unit position action for `"goal_offset"` (0.3), '
     '`"projected_offset"` (0.01) and `"delta"` (0.05)')),
    ("unreachable_fraction", "`0.5`", "share of sampled goals out of reach"),
    ("degenerate_speed_penalty", "`0.01`", "weight of the degenerate joint speed term"),
    ("target_jump_penalty", "`0.05`", "weight of the target jump term"),
    ("failure_penalty", "`10`", "reward of a step that ends in numerical failure (subtracted)"),
    ("terminate_on_failure", "`True`", ("a numerical failure terminates the episode (False: "
     "truncates it)")),
    ("obs_mode", '`"flat"`', ('`"flat"`: the Box observation; `"dict"`: the goal-env Dict (see '
     "Observation Space), with `compute_reward`")),
    ("render_mode", "`None`", '`"rgb_array"`, `"human"` or None'),
    ("width`, `height", "`480`", "frame size (pixels)"),
    ("camera", "{camera}", "a camera of the model by name or id, or -1 (MuJoCo's free camera)"),
)


def arguments_table(defaults: Mapping[str, object],
                    extra: Sequence[tuple[str, str, str]] = ()) -> str:
    """The ``## Arguments`` section: ``extra`` rows (env-specific) first, then the common rows
    with ``defaults`` (kp, kd, control_period, physics_timestep, ticks_per_step, camera)."""
    lines = ["## Arguments", "| Parameter | Default | Description |",
             "|-----------|---------|-------------|"]
    for name, default, text in (*extra, *COMMON_ARGUMENTS):
        lines.append(f"| `{name}` | {default.format(**defaults)} | {text} |")
    return "\n".join(lines)


#: The ``## Success`` section of every arm env (Gymnasium-Robotics' ``info["is_success"]``, which
#: SB3's ``Monitor`` and HER callbacks log).
SUCCESS = f"""## Success
``info["is_success"]`` (every step, and at reset) is True when ``distance − optimal_distance`` is
below {SETTLE_TOLERANCE * 1e3:g} mm (the class attribute ``success_tolerance``, the band of the
``settling_time`` metric) and the step had no numerical failure: the end-effector is as close to
the goal as the reachable set allows, up to that tolerance. Its value on an episode's last step is
the episode's success. Position only: a pose env's orientation error does not enter it (it is
``info["orientation_error"]``)."""


#: The ``## Success`` section of the v1 envs: settled success, the sparse reward, the cost.
V1_SUCCESS = f"""## Success, sparse reward and cost
``info["is_success"]`` (every step, and at reset, where it is False) is *settled success*: over
the last ``settle_time`` ({SETTLE_TIME:g} s) of control ticks, across steps, the end-effector has
stayed within ``success_tolerance`` ({SUCCESS_TOLERANCE * 1e3:g} mm) of the optimal point (the
goal if reachable, else its nearest reachable point, ``env.unwrapped.optimal_point``) with joint
speed ‖q̇‖ below ``settle_speed`` ({SETTLE_SPEED:g} rad/s), and the step had no numerical
failure. A pose env also needs the orientation error below ``orientation_tolerance``
({ORIENTATION_TOLERANCE:g} rad). A fluctuating arm is never a success: it is not at rest. Its
value on an episode's last step is the episode's success (the ``success`` metric, whose
``success_time`` is when it first held).

``reward_type="sparse"``: the reward is −1 on every step that does not end settled and 0 on
one that does (Gymnasium-Robotics' Fetch convention), instead of the dense sum of Rewards. The
infos carry the settle window (``settle_ee``, ``settle_joint_speed``, ``settle_ticks``, and
``settle_quat`` for a pose env), so that with ``obs_mode="dict"``
``env.unwrapped.compute_reward(achieved_goal, desired_goal, info)`` gives the sparse reward of
any goal, one or a batch (SB3's ``HerReplayBuffer`` with ``copy_info_dict=True``), the
relabelled goal's optimal point its nearest reachable point.

``info["cost"]`` (rad): the step's degenerate joint travel, Σ over its ticks of Σ over the
singular directions (σ_i < 0.02) of |v_iᵀq̇| Δt, >= 0 (Safety-Gymnasium's cost signal for
constrained RL); over an episode it sums to the ``degenerate_joint_travel`` metric."""

#: The rows of the v1 envs' settled success and reward type.
V1_ARGUMENTS: tuple[tuple[str, str, str], ...] = (
    ("reward_type", '`"dense"`', '`"dense"` (see Rewards) or `"sparse"` (−1 until settled, 0 then)'),
    ("success_tolerance", f"`{SUCCESS_TOLERANCE:g}`",
     "settled success: distance (m) to the optimal point"),
    ("settle_speed", f"`{SETTLE_SPEED:g}`", "settled success: joint speed ‖q̇‖ bound (rad/s)"),
    ("settle_time", f"`{SETTLE_TIME:g}`", "settled success: how long it must hold (s)"),
)
#: The pose envs' extra row of settled success.
POSE_V1_ARGUMENTS: tuple[tuple[str, str, str], ...] = (
    ("orientation_tolerance", f"`{ORIENTATION_TOLERANCE:g}`",
     "settled success: orientation error bound (rad)"),
)

#: The ``## Version History`` of the paper's envs.
V0_HISTORY = """## Version History
- v0: the paper's setting (ideal computed torque, no actuator limits, no default speed limit).
  Since ffaf37b (before the first release) a numerical failure terminates the episode
  (``terminated=True``) with ``failure_penalty``; before, it truncated it. That change was made
  without a version bump; ``terminate_on_failure=False`` restores it."""


def document(cls: type, defaults: Mapping[str, object], extra: Sequence[tuple[str, str, str]] = (),
             history: str = V0_HISTORY) -> None:
    """Fill ``{arguments}`` (the :data:`SUCCESS` section, or :data:`V1_SUCCESS` and the
    :data:`V1_ARGUMENTS` rows for a v1 env, then the arguments table) and ``{version_history}``
    in ``cls.__doc__`` (indented 4)."""
    def indent(text: str) -> str:  # every line after the first, blank lines left blank
        return "\n".join(line if k == 0 or not line else f"    {line}"
                         for k, line in enumerate(text.split("\n")))

    if getattr(cls, "version", 0) >= 1:
        sections = f"{V1_SUCCESS}\n\n{arguments_table(defaults, (*extra, *V1_ARGUMENTS))}"
    else:
        sections = f"{SUCCESS}\n\n{arguments_table(defaults, extra)}"
    cls.__doc__ = cls.__doc__.replace("{arguments}", indent(sections)).replace(
        "{version_history}", indent(history))


def env_page(env_id: str) -> str:
    """The docs-site page (Markdown) of the registered env ``env_id``, from its docstring: what
    ``help(gym.make(env_id).unwrapped)`` shows, with reST markup turned into Markdown
    (``` ``x`` ``` into `` `x` ``, a cross-reference to another env into a link to its page)."""
    entry_point, max_steps = ENV_SPECS[env_id]
    cls = load_env_creator(entry_point)
    pages = {load_env_creator(ep).__name__: f"{other.split('/')[1]}.md"
             for other, (ep, _) in ENV_SPECS.items()}

    def reference(match: re.Match[str]) -> str:
        name = match.group(1).lstrip("~")
        short = name.rsplit(".", 1)[-1]
        return f"[`{short}`]({pages[short]})" if short in pages else f"`{short}`"

    doc = inspect.cleandoc(cls.__doc__)
    doc = re.sub(r":(?:class|meth|func|data|mod|attr):`([^`]+)`", reference, doc)
    doc = re.sub(r"``(.+?)``", r"`\1`", doc)
    summary, _, body = doc.partition("\n\n")
    return "\n".join([
        f"# {env_id}", "", " ".join(summary.split()), "",
        (f"`gym.make(\"{env_id}\", **kwargs)` builds `{cls.__module__}.{cls.__name__}` under a "
        f"`TimeLimit` of {max_steps} steps (`import drrac_gym` registers it). This page is the "
        "env's docstring, `help(gym.make(id).unwrapped)`."), "",
        "```python",
        "import gymnasium as gym",
        "import drrac_gym  # registers the envs",
        "",
        f"env = gym.make(\"{env_id}\")",
        "obs, info = env.reset(seed=0)",
        "obs, reward, terminated, truncated, info = env.step(env.action_space.sample())",
        "print(info[\"distance\"], info[\"is_success\"])",
        "env.close()",
        "```", "", body, "",
    ])
