"""The batched vector env under the determinism and fuzz suites' checks: the same bits twice in
one process and after a mid-episode reset; bad actions and seeds (hypothesis) raise errors
naming them and change nothing, after which the env rolls out exactly as a fresh one."""

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from drrac_gym import ENV_SPECS

ENV_IDS = list(ENV_SPECS)
N = 3
FUZZ = settings(max_examples=25, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])

_envs: dict[str, gym.vector.VectorEnv] = {}
_reference: dict[str, list] = {}


def make_vec(env_id, **kwargs):
    return gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point",
                        controller="darac", **kwargs)


def rollout(venv, seed=5, steps=3, actions_seed=1):
    """Observations, rewards and flags of a seeded random-action rollout, as bytes."""
    rng = np.random.default_rng(actions_seed)
    obs, _ = venv.reset(seed=seed)
    out = [obs.tobytes()]
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = venv.step(
            rng.uniform(-1, 1, venv.action_space.shape))
        out += [obs.tobytes(), reward.tobytes(), terminated.tobytes(), truncated.tobytes()]
    return out


@pytest.fixture
def usable():
    """``usable(env_id)``: one shared batched env per id; ``usable.check(env_id)`` asserts that
    it still rolls out exactly as a fresh one."""

    def get(env_id):
        if env_id not in _envs:
            _envs[env_id] = make_vec(env_id)
            fresh = make_vec(env_id)
            _reference[env_id] = rollout(fresh)
            fresh.close()
        return _envs[env_id]

    def check(env_id):
        assert rollout(get(env_id)) == _reference[env_id]

    get.check = check
    return get


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_twice_in_one_process_and_after_a_mid_episode_reset(env_id):
    venv = make_vec(env_id)
    first = rollout(venv)
    assert rollout(venv) == first
    venv.reset(seed=11)
    for a in np.random.default_rng(5).uniform(-1, 1, (3, *venv.action_space.shape)):
        venv.step(a)
    assert rollout(venv) == first
    venv.close()


def bad_batches(shape):
    """Actions of the batch's shape with a NaN or ±inf somewhere, of another shape, or not
    numbers."""
    size = int(np.prod(shape))
    non_finite = st.tuples(
        hnp.arrays(np.float64, shape, elements=st.floats(-1e300, 1e300)),
        st.sampled_from([np.nan, np.inf, -np.inf]), st.integers(0, size - 1),
    ).map(lambda t: np.where(np.arange(size).reshape(shape) == t[2], t[1], t[0]))
    other_shape = hnp.arrays(np.float64, hnp.array_shapes(min_dims=0, max_dims=3, max_side=7),
                             elements=st.floats(-2, 2)).filter(lambda a: a.shape != shape)
    not_numbers = st.one_of(
        st.just(np.full(shape, "a")), st.just(np.full(shape, None)), st.text(max_size=3),
        st.none(), st.just(np.full(shape, 1 + 2j)),
    )
    return st.one_of(non_finite, other_shape, not_numbers)


@FUZZ
@given(env_id=st.sampled_from(ENV_IDS), data=st.data())
def test_bad_actions_raise_value_error_naming_them_and_change_nothing(usable, env_id, data):
    venv = usable(env_id)
    venv.reset(seed=5)
    targets = [env.target.copy() for env in venv.envs]
    with pytest.raises(ValueError, match="action"):
        venv.step(data.draw(bad_batches(venv.action_space.shape)))
    assert all(np.array_equal(t, env.target) for t, env in zip(targets, venv.envs))
    usable.check(env_id)


@FUZZ
@given(env_id=st.sampled_from(ENV_IDS), data=st.data())
def test_finite_actions_of_any_size_and_dtype_step_finitely(usable, env_id, data):
    venv = usable(env_id)
    venv.reset(seed=5)
    shape = venv.action_space.shape
    actions = data.draw(st.one_of(
        hnp.arrays(np.float64, shape, elements=st.floats(-1e300, 1e300)),
        hnp.arrays(np.float32, shape, elements=st.floats(-2.0**126, 2.0**126, width=32)),
        hnp.arrays(np.int64, shape, elements=st.integers(-10, 10)),
    ))
    obs, reward, *_, infos = venv.step(actions)
    assert np.isfinite(obs).all() and np.isfinite(reward).all()
    np.testing.assert_array_equal(infos["action_clipped"],
                                  np.any(np.abs(actions.astype(float)) > 1.0, axis=1))
    usable.check(env_id)


@FUZZ
@given(env_id=st.sampled_from(ENV_IDS), seed=st.one_of(
    st.integers(-5, -1), st.floats(0, 10), st.text(max_size=2), st.booleans(),
    st.lists(st.integers(0, 9), min_size=1, max_size=5).filter(lambda s: len(s) != N),
    st.lists(st.one_of(st.integers(-3, -1), st.floats(0, 1), st.text(max_size=1)),
             min_size=N, max_size=N).map(lambda s: [0, *s[1:]]),
))
def test_bad_seeds_are_refused_before_any_sub_env_resets(usable, env_id, seed):
    venv = usable(env_id)
    venv.reset(seed=5)
    with pytest.raises((TypeError, ValueError), match="seed"):
        venv.reset(seed=seed)
    after = venv.step(np.zeros(venv.action_space.shape))[0]
    fresh = make_vec(env_id)
    fresh.reset(seed=5)
    assert after.tobytes() == fresh.step(np.zeros(venv.action_space.shape))[0].tobytes()
    fresh.close()
    usable.check(env_id)


@pytest.mark.parametrize("env_id", ENV_IDS[:2])
def test_numpy_integer_seeds_are_the_ints(env_id):
    venv = make_vec(env_id)
    a = venv.reset(seed=np.int64(3))[0]
    b = venv.reset(seed=[np.uint32(3), 4, np.int16(5)])[0]
    assert a.tobytes() == b.tobytes() == venv.reset(seed=3)[0].tobytes()
    venv.close()
