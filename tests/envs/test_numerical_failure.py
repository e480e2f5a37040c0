"""Numerical failure and MuJoCo's own warnings: reported in info, the episode terminated with a
finite observation, and nothing printed or written to MUJOCO_LOG.TXT."""

import gymnasium as gym
import numpy as np
import pytest

from drrac_gym.envs.arm_env import MUJOCO_WARNINGS
from drrac_gym.robots.puma560 import paper_to_base

START = paper_to_base([-0.1, 0.2, 0.8])
# Undamped RAC driven at a singular boundary: it blows up within a few steps.
BLOW_UPS = {
    "drrac_gym/TwoLink-v0": ([0.0, 0.5], [0.0, 1.2]),
    "drrac_gym/Puma560Position-v0": (START, paper_to_base([-0.05, 0.05, 0.8])),
}


@pytest.fixture
def silent(tmp_path, monkeypatch, capfd):
    """Run in an empty directory; on exit, check MuJoCo printed and logged nothing."""
    monkeypatch.chdir(tmp_path)
    yield
    out, err = capfd.readouterr()
    assert "WARNING" not in out + err
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


@pytest.mark.parametrize("env_id", BLOW_UPS)
@pytest.mark.parametrize("torque_hold", ["physics", "control"])
def test_rac_blow_up_is_caught_before_mujoco_sees_it(make_env, silent, env_id, torque_hold):
    env = make_env(env_id, controller="rac", torque_hold=torque_hold, max_episode_steps=None)
    ee0, goal = BLOW_UPS[env_id]
    env.reset(seed=0, options={"ee0": ee0, "goal": goal})
    action = env.unwrapped.action_from_target(goal)
    for _ in range(40):
        obs, reward, terminated, truncated, info = env.step(action)
        if terminated:
            break
    assert terminated and info["numerical_failure"] and not truncated
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    assert all(np.all(np.isfinite(v)) for v in info["ticks"].values())
    assert np.all(np.linalg.norm(info["ticks"]["qvel"], axis=1) < 1e3)
    assert set(info["mujoco_warnings"]) == set(MUJOCO_WARNINGS)
    assert not any(info["mujoco_warnings"].values())


def test_mujoco_instability_warnings_are_counted_and_every_one_ends_the_step(make_env, silent):
    """A joint angle beyond MuJoCo's 1e10 bound makes it warn "bad qpos" at every physics step.
    Without autoreset (MuJoCo's default would silently move the arm to qpos0 and, from the
    second time on, leave the counter unchanged) every step is a numerical failure that restores
    the state."""
    env = make_env(max_episode_steps=None).unwrapped
    q0 = np.array([1e11, 0.5])
    obs0, info = env.reset(seed=0, options={"q0": q0})
    assert not any(info["mujoco_warnings"].values())
    counts = []
    for _ in range(3):
        obs, _, terminated, _, info = env.step(np.array([0.3, 0.3]))
        assert terminated and info["numerical_failure"]
        np.testing.assert_array_equal(env.data.qpos, q0)
        np.testing.assert_array_equal(obs, obs0)
        counts.append(info["mujoco_warnings"]["badqpos"])
    assert 0 < counts[0] < counts[1] < counts[2]
    assert not any(env.reset(seed=0)[1]["mujoco_warnings"].values())


def _blow_up_env(env_id, **kwargs):
    env = gym.make(env_id, controller="rac", max_episode_steps=None, **kwargs)
    ee0, goal = BLOW_UPS[env_id]
    return env, {"ee0": ee0, "goal": goal}, env.unwrapped.action_from_target(goal)


@pytest.mark.parametrize("env_id", BLOW_UPS)
def test_failed_step_pads_its_ticks_to_full_length(silent, env_id):
    env, options, action = _blow_up_env(env_id)
    env.reset(seed=0, options=options)
    info = {"numerical_failure": False}
    while not info["numerical_failure"]:
        *_, info = env.step(action)
    env.close()
    ticks, length = info["ticks"], env.unwrapped.ticks_per_step
    assert {value.shape[0] for value in ticks.values()} == {length}
    valid = ticks["valid"]
    k = int(np.count_nonzero(valid))
    assert k < length and valid[:k].all()
    assert not ticks["time"][k:].any() and ticks["time"][:k].all()


@pytest.mark.parametrize("env_id", BLOW_UPS)
def test_vector_env_stacks_the_infos_of_a_failed_step(silent, env_id):
    """Gymnasium's vector envs stack each info array into one (num_envs, ...) array."""
    env, options, action = _blow_up_env(env_id)
    hold = env.unwrapped.action_from_target(options["ee0"])
    env.close()
    envs = gym.vector.SyncVectorEnv([lambda: _blow_up_env(env_id)[0]] * 2)
    envs.reset(seed=0, options=options)
    failed = np.zeros(2, dtype=bool)
    for _ in range(40):
        *_, infos = envs.step(np.stack([action, hold]))
        failed |= infos["numerical_failure"]
        if failed[0]:
            break
    envs.close()
    assert failed[0] and not failed[1]
    assert infos["ticks"]["valid"].shape == (2, env.unwrapped.ticks_per_step)


@pytest.mark.parametrize("env_id", BLOW_UPS)
@pytest.mark.parametrize("penalty", [0.0, 10.0, 3.5])
def test_failure_penalty_is_charged_on_the_failed_step_only(silent, env_id, penalty):
    """The blow-up ends the episode; ``reward_failure`` makes sure it costs the policy."""
    env, options, action = _blow_up_env(env_id, failure_penalty=penalty)
    env.reset(seed=0, options=options)
    charged = []
    terminated = False
    while not terminated:
        _, reward, terminated, _, info = env.step(action)
        charged.append(info["reward_failure"])
    env.close()
    assert info["numerical_failure"]
    assert charged[:-1] == [0.0] * (len(charged) - 1) and charged[-1] == -penalty
    other = sum(v for k, v in info.items() if k.startswith("reward_") and k != "reward_failure")
    assert reward == pytest.approx(other - penalty)


@pytest.mark.parametrize("env_id", BLOW_UPS)
@pytest.mark.parametrize("terminate", [True, False])
def test_failure_terminates_or_truncates_as_asked(silent, env_id, terminate):
    env, options, action = _blow_up_env(env_id, terminate_on_failure=terminate)
    env.reset(seed=0, options=options)
    ends = []
    for _ in range(40):
        _, _, terminated, truncated, info = env.step(action)
        ends.append((terminated, truncated))
        if terminated or truncated:
            break
    env.close()
    assert info["numerical_failure"] and ends[-1] == (terminate, not terminate)
    assert not any(any(end) for end in ends[:-1])
