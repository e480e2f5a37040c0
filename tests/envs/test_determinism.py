"""Same seed → bitwise-identical observations, rewards and infos: twice in one process, after a
mid-episode ``reset(seed=...)``, across a pickle round trip, in SB3's ``SubprocVecEnv`` and
Gymnasium's ``AsyncVectorEnv`` against a plain loop; and ``reset`` leaves nothing behind of the
previous episode. (``drrac-gym evaluate`` with 1 vs 2 spawn workers: tests/test_evaluation.py.)"""

import pickle
import types
from collections import deque

import gymnasium as gym
import mujoco
import numpy as np
import pytest

from drrac_gym import ENV_SPECS

STEPS = 6
SEED = 11


def actions(env, steps=STEPS, seed=0):
    return np.random.default_rng(seed).uniform(-1, 1, (steps, *env.action_space.shape))


def trajectory(env, seed, acts, options=None):
    """[(obs, reward, terminated, truncated, info), ...] from ``reset(seed=seed)``."""
    obs, info = env.reset(seed=seed, options=options)
    out = [(obs, 0.0, False, False, info)]
    out += [env.step(a) for a in acts]
    return out


def same(a, b, where="") -> None:
    """Bitwise equality of nested dicts / sequences / arrays / scalars (same types too)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for k in a:
            same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert type(a) is type(b) and len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{where}[{k}]")
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape, where
        assert a.tobytes() == b.tobytes(), where
    else:
        assert type(a) is type(b) and a == b, where


@pytest.fixture(params=list(ENV_SPECS))
def env_id(request):
    return request.param


def test_twice_in_one_process_and_after_a_mid_episode_reset(make_env, env_id):
    env = make_env(env_id, controller="darac")
    acts = actions(env)
    first = trajectory(env, SEED, acts)
    same(first, trajectory(env, SEED, acts))
    env.reset(seed=SEED + 1)
    for a in actions(env, seed=5)[:3]:
        env.step(a)
    same(first, trajectory(env, SEED, acts))
    fresh = make_env(env_id, controller="darac")
    same(first, trajectory(fresh, SEED, acts))


def test_pickle_round_trip_mid_episode(make_env, env_id):
    env = make_env(env_id, action_mode="delta")
    acts = actions(env)
    expected = trajectory(env, SEED, acts)
    env.step(acts[0])
    clone = pickle.loads(pickle.dumps(env))
    same(expected, trajectory(clone, SEED, acts))
    clone.close()


@pytest.mark.lab
def test_sb3_subproc_vec_env_matches_a_plain_loop(make_env):
    vec_env = pytest.importorskip("stable_baselines3.common.vec_env",
                                  reason="needs the 'train' extra (stable-baselines3)")
    env_id, n = "drrac_gym/Puma560Pose-v0", 2
    acts = np.stack([actions(make_env(env_id), seed=k) for k in range(n)], axis=1)
    plain = [trajectory(make_env(env_id), SEED + k, acts[:, k]) for k in range(n)]
    assert not any(step[3] for run in plain for step in run)  # no autoreset inside the window
    vec = vec_env.SubprocVecEnv([lambda: gym.make(env_id)] * n, start_method="fork")
    try:
        vec.seed(SEED)  # sub-env k is reset with seed SEED + k
        obs = vec.reset()
        for k in range(n):
            same(plain[k][0][0], obs[k])
            same(plain[k][0][4], vec.reset_infos[k])
        for t, a in enumerate(acts, start=1):
            obs, rewards, dones, infos = vec.step(a)
            for k in range(n):
                o, r, _, _, info = plain[k][t]
                same(o, obs[k])
                assert r == rewards[k] and not dones[k]
                same(info, {key: v for key, v in infos[k].items() if key != "TimeLimit.truncated"})
    finally:
        vec.close()


def test_gymnasium_async_vector_env_matches_a_plain_loop(make_env):
    env_id = "drrac_gym/TwoLink-v0"
    n = 2
    acts = np.stack([actions(make_env(env_id), seed=k) for k in range(n)], axis=1)
    plain = [trajectory(make_env(env_id), SEED + k, acts[:, k]) for k in range(n)]
    vec = gym.vector.AsyncVectorEnv([lambda: gym.make(env_id)] * n, context="fork")
    try:
        got = [vec.reset(seed=SEED)]
        got += [vec.step(a) for a in acts]
    finally:
        vec.close()
    for t, step in enumerate(got):
        obs, info = step[0], step[-1]
        for k in range(n):
            same(plain[k][t][0], obs[k], f"obs {t}")
            if t:
                for j in range(1, 4):
                    assert plain[k][t][j] == step[j][k]
            _same_vector_info(plain[k][t][4], info, k, f"info {t}")


def _same_vector_info(single, batched, k, where):
    """``single`` (one sub-env's info) against entry k of a Gymnasium vector env's merged info."""
    for key, value in single.items():
        assert batched[f"_{key}"][k], f"{where}.{key}"
        if isinstance(value, dict):
            _same_vector_info(value, batched[key], k, f"{where}.{key}")
        else:
            got = batched[key][k]
            np.testing.assert_array_equal(got, value, err_msg=f"{where}.{key}")
            assert np.asarray(got).tobytes() == np.asarray(value).tobytes(), f"{where}.{key}"


# ----------------------------------------------------------------------------- state on reset
#: Not episode state: the step-start state that every step overwrites before reading it, the
#: memory addresses of the env's own model and data (the compiled physics loop's arguments), and
#: the MJCF robot's kinematics scratch model and data (overwritten by every FK it computes) and
#: its sampled workspace's search tree (an index of the samples, which are compared).
SCRATCH = {"_saved", "addresses", "_torque", "_scratch", "_tree"}


def snapshot(env):
    """Everything an env remembers, as comparable values (MuJoCo data as its full state; the
    package's own parts — robot, task, controller, tick loop — attribute by attribute)."""
    base = env.unwrapped
    return _attributes(base, base.model)


def _attributes(obj, model):
    out = {}
    for name, value in vars(obj).items():
        if name in SCRATCH or isinstance(value, (types.FunctionType, types.MethodType)):
            continue  # (functions bound at construction are code, not state)
        out[name] = _value(value, model)
    return out


def _value(value, model):
    if isinstance(value, list) and value and isinstance(value[0], (mujoco.MjData, mujoco.MjModel)):
        value = [_value(v, model) for v in value]
    elif isinstance(value, mujoco.MjData):
        spec = int(mujoco.mjtState.mjSTATE_INTEGRATION)
        state = np.empty(mujoco.mj_stateSize(model, spec))
        mujoco.mj_getState(model, value, state, spec)
        value = (state, value.warning.number.copy(), value.qacc.copy(), value.qfrc_bias.copy())
    elif isinstance(value, mujoco.MjModel):
        value = (value.opt.timestep, value.opt.disableflags)
    elif isinstance(value, np.random.Generator):
        value = value.bit_generator.state
    elif isinstance(value, deque):
        value = list(value)
    elif type(value).__module__.startswith("drrac_gym") and hasattr(value, "__dict__"):
        value = _attributes(value, model)
    elif not isinstance(value, (np.ndarray, dict, list, tuple, str, int, float, bool, type(None))):
        value = repr(value)
    return value


@pytest.mark.parametrize("action_mode", ["absolute", "delta"])
def test_reset_forgets_the_previous_episode(make_env, env_id, action_mode):
    """After ``reset(seed=s)`` every attribute (controller, targets, trail, MuJoCo state and
    warning counters, RNG) equals that of a fresh env after the same reset."""
    kwargs = {"action_mode": action_mode, "render_mode": "rgb_array", "controller": "rac"}
    used, fresh = make_env(env_id, **kwargs), make_env(env_id, **kwargs)
    used.reset(seed=3)
    for a in actions(used, steps=8, seed=2):
        used.step(a * 3.0)  # clipped, out-of-reach targets: the undamped law may blow up
    used.reset(seed=SEED)
    fresh.reset(seed=SEED)
    same(snapshot(fresh), snapshot(used))
