"""EpisodeMetrics: metrics on the ending step, under TimeLimit and in vector envs."""

import gymnasium as gym
import numpy as np
import pytest

import drrac_gym  # noqa: F401  (registers the envs)
from drrac_gym.metrics import METRIC_NAMES, concatenate_ticks, episode_metrics
from drrac_gym.wrappers import EpisodeMetrics

ENV_ID = "drrac_gym/TwoLink-v0"


def make(steps=5, **kwargs):
    return EpisodeMetrics(gym.make(ENV_ID, max_episode_steps=steps, **kwargs))


def test_metrics_only_on_the_last_step_and_match_the_trace():
    env = make(steps=5)
    _, info = env.reset(seed=3)
    ticks, infos = [], []
    for _ in range(5):
        _, _, terminated, truncated, info = env.step(np.array([0.3, 0.6], dtype=np.float32))
        ticks.append(info["ticks"])
        infos.append(info)
    assert truncated and not terminated
    assert all("episode_metrics" not in i for i in infos[:-1])
    m = infos[-1]["episode_metrics"]
    assert set(m) == set(METRIC_NAMES)
    expected = episode_metrics(
        concatenate_ticks(ticks), info["goal"][:2], info["optimal_distance"],
        control_period=env.unwrapped.control_period, final_ee=info["ee"],
    )
    assert m == expected
    assert m["final_distance"] == pytest.approx(info["distance"])
    env.close()


def test_reset_clears_the_accumulated_ticks():
    env = make(steps=3)
    for seed in (0, 0):
        env.reset(seed=seed)
        for _ in range(3):
            *_, info = env.step(np.zeros(2, dtype=np.float32))
        assert env.trace["time"].shape == (3 * env.unwrapped.ticks_per_step,)
        first = info["episode_metrics"]
    env.reset(seed=0)
    for _ in range(3):
        *_, info = env.step(np.zeros(2, dtype=np.float32))
    assert info["episode_metrics"] == first
    env.close()


def test_sync_vector_env_final_info():
    n = 2
    venv = gym.vector.SyncVectorEnv([lambda: make(steps=4) for _ in range(n)])
    venv.reset(seed=[10, 11])
    seen = []
    for t in range(4):
        _, _, _, truncated, infos = venv.step(np.zeros((n, 2), dtype=np.float32))
        if t < 3:
            assert "episode_metrics" not in infos
    assert truncated.all()
    em = infos["episode_metrics"]
    for name in ("fluctuation_count", "final_distance", "self_motion"):
        assert em["_" + name].all()
        seen.append(np.asarray(em[name]))
    # Each sub-env's metrics equal a single-env run with the same seed.
    for i, seed in enumerate((10, 11)):
        env = make(steps=4)
        env.reset(seed=seed)
        for _ in range(4):
            *_, info = env.step(np.zeros(2, dtype=np.float32))
        assert em["final_distance"][i] == info["episode_metrics"]["final_distance"]
        env.close()
    venv.close()


def test_joint_range_used_when_model_has_limits():
    from drrac_gym.wrappers import _joint_range

    env = make()
    model = env.unwrapped.model
    jr = _joint_range(model)
    if not np.asarray(model.jnt_limited, dtype=bool).any():
        assert jr is None
    else:
        assert jr.shape == (model.nv, 2)
    env.close()


@pytest.mark.parametrize("kwargs, error, match", [
    ({"sigma_singlar": 0.1}, TypeError, "sigma_singlar"),
    ({"fluctuation_delta": 0.0}, ValueError, "fluctuation_delta"),
    ({"still_speed": float("nan")}, ValueError, "still_speed"),
])
def test_bad_thresholds_fail_at_construction_not_at_the_episode_end(kwargs, error, match):
    env = gym.make("drrac_gym/TwoLink-v0")
    with pytest.raises(error, match=match):
        EpisodeMetrics(env, **kwargs)
    env.close()
