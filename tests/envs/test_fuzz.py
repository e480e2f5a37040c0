"""Fuzzing (hypothesis) of every public input of the envs: actions, reset seeds and options,
constructor kwargs, ``action_from_target``.

A bad input raises ``TypeError``/``ValueError`` naming the parameter; an accepted one gives a
finite observation and reward. Each test reuses one env per id across its examples, and after
every example that env must give the same rollout as a fresh one.
"""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.registration import load_env_creator
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from drrac_gym import ENV_SPECS
from drrac_gym.envs.arm_env import RESET_OPTIONS
from drrac_gym.validation import keyword_arguments

FUZZ = settings(max_examples=25, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
ROLLOUT_STEPS = 2

_envs: dict[str, gym.Env] = {}
_reference: dict[str, list] = {}


@pytest.fixture
def usable(rollout, assert_same):
    """``usable(env_id)``: the shared env of ``env_id``; ``usable.check(env_id)`` asserts it
    still rolls out exactly as a fresh env does."""

    def get(env_id):
        if env_id not in _envs:
            _envs[env_id] = gym.make(env_id)
            fresh = gym.make(env_id)
            _reference[env_id] = rollout(fresh, seed=5, steps=ROLLOUT_STEPS)
            fresh.close()
        return _envs[env_id]

    def check(env_id):
        assert_same(_reference[env_id], rollout(get(env_id), seed=5, steps=ROLLOUT_STEPS))

    get.check = check
    return get


def assert_finite_step(env, action):
    obs, reward, _, _, info = env.step(action)
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    assert all(np.all(np.isfinite(v)) for v in info["ticks"].values())
    return info


# ----------------------------------------------------------------------------- strategies
FINITE = st.floats(-1e300, 1e300)
NON_FINITE = st.sampled_from([np.nan, np.inf, -np.inf])
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)


def with_non_finite(size):
    """A list of ``size`` numbers, at least one of them NaN or ±inf."""
    return st.tuples(st.lists(FINITE, min_size=size, max_size=size), NON_FINITE,
                     st.integers(0, size - 1)).map(lambda t: [*t[0][:t[2]], t[1], *t[0][t[2] + 1:]])


def wrong_shape(size):
    return hnp.arrays(np.float64, hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=8),
                      elements=ANY_FLOAT).filter(lambda a: a.shape != (size,))


def wrong_kind(size):
    """The right length, but not real numbers; or not a sequence at all."""
    return st.one_of(
        st.lists(st.text(max_size=3), min_size=size, max_size=size),
        st.lists(st.booleans(), min_size=size, max_size=size),
        st.lists(st.complex_numbers(max_magnitude=2, allow_nan=False), min_size=size, max_size=size),
        st.lists(st.none(), min_size=size, max_size=size),
        st.lists(st.integers(min_value=2**1100, max_value=2**1200), min_size=size, max_size=size),
        st.lists(st.lists(st.floats(0, 1), max_size=2), min_size=size, max_size=size),
        st.text(max_size=4), st.none(), st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
    )


def bad_vectors(size):
    return st.one_of(with_non_finite(size), wrong_shape(size), wrong_kind(size))


def numbers(size, low=-1e300, high=1e300):
    """``size`` finite numbers as a float64/float32/int array or a list."""
    return st.one_of(
        hnp.arrays(np.float64, size, elements=st.floats(low, high)),
        hnp.arrays(np.float32, size, elements=st.floats(float(np.float32(max(low, -3e38))),
                                                        float(np.float32(min(high, 3e38))), width=32)),
        hnp.arrays(np.int64, size, elements=st.integers(-10, 10)),
        st.lists(st.floats(low, high), min_size=size, max_size=size),
    )


ENV_IDS = list(ENV_SPECS)
KWARG_VALUES = st.one_of(
    ANY_FLOAT, st.integers(-10**6, 10**6), st.booleans(), st.none(), st.text(max_size=6),
    st.sampled_from(["drrac", "rac", "physics", "control", "delta", "goal_offset", "flat", "dict",
                     "rgb_array", "sin", "theta", "top"]),
    st.lists(st.floats(-1e3, 1e3), max_size=7), st.floats(1e-6, 1e3), st.integers(1, 40),
)


# ----------------------------------------------------------------------------- actions
@FUZZ
@given(env_id=st.sampled_from(ENV_IDS), data=st.data())
def test_bad_actions_raise_value_error_naming_the_action(usable, env_id, data):
    env = usable(env_id)
    env.reset(seed=5)
    action = data.draw(bad_vectors(env.action_space.shape[0]))
    with pytest.raises(ValueError, match="action"):
        env.step(action)
    usable.check(env_id)


@FUZZ
@given(env_id=st.sampled_from(ENV_IDS), data=st.data())
def test_finite_actions_of_any_size_and_dtype_step_finitely(usable, env_id, data):
    env = usable(env_id)
    env.reset(seed=5)
    action = data.draw(numbers(env.action_space.shape[0]))
    info = assert_finite_step(env, action)
    assert info["action_clipped"] == bool(np.any(np.abs(np.asarray(action, dtype=float)) > 1.0))
    usable.check(env_id)


# ----------------------------------------------------------------------------- reset
@FUZZ
@given(env_id=st.sampled_from(ENV_IDS), seed=st.one_of(st.integers(-5, -1), st.floats(0, 10), st.text(max_size=2), st.booleans(),
                      st.just([1, 2]), st.integers(0, 2**64 - 1).map(np.uint64)))
def test_bad_and_numpy_seeds(usable, env_id, seed):
    env = usable(env_id)
    if isinstance(seed, np.integer):
        np.testing.assert_array_equal(env.reset(seed=seed)[0], env.reset(seed=int(seed))[0])
    else:
        with pytest.raises((TypeError, ValueError), match="seed"):
            env.reset(seed=seed)
    usable.check(env_id)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_a_rejected_first_reset_leaves_the_made_env_usable(env_id, make_env, rollout, assert_same):
    """The first call that reaches ``gymnasium.make``'s env checker wrapper is a rejected reset
    (Gymnasium 1.4.0's checker then fails the first step: setup.py excludes that release)."""
    env = make_env(env_id)
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)
    assert_same(rollout(make_env(env_id), seed=5, steps=ROLLOUT_STEPS),
                rollout(env, seed=5, steps=ROLLOUT_STEPS))


def option_values(env):
    sizes = st.sampled_from(sorted({env.n_joints, env.position_dim, env.task.target_size}))
    return st.one_of(
        sizes.flatmap(lambda n: hnp.arrays(np.float64, n, elements=st.one_of(
            st.floats(-2, 2), NON_FINITE, st.floats(-1e300, 1e300))
        )),
        sizes.flatmap(bad_vectors),
        st.sampled_from([1, -1, 0, 2, True, "right,up", ("left", "down", "noflip"), "sideways"]),
    )


@FUZZ
@given(env_id=st.sampled_from(ENV_IDS), data=st.data())
def test_reset_options_are_applied_or_rejected_naming_the_option(usable, env_id, data):
    env = usable(env_id)
    keys = st.sampled_from([*RESET_OPTIONS, "target", "Q0", 3])
    options = data.draw(st.dictionaries(keys, option_values(env.unwrapped), max_size=3))
    env.reset(seed=5)
    try:
        obs, info = env.reset(seed=9, options=options)
    except ValueError as err:
        assert any(str(key) in str(err) for key in options), (options, err)
    else:
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(info["ee"]))
        assert_finite_step(env, env.action_space.sample())
    usable.check(env_id)


# ----------------------------------------------------------------------------- action_from_target
@FUZZ
@given(env_id=st.sampled_from(ENV_IDS), data=st.data())
def test_action_from_target_commands_the_target_or_names_it(usable, env_id, data):
    env = usable(env_id)
    env.reset(seed=5)
    base = env.unwrapped
    size, p = base.task.target_size, base.position_dim
    target = data.draw(st.one_of(numbers(size, -1.5, 1.5), bad_vectors(size)))
    try:
        action = base.action_from_target(target)
    except ValueError as err:
        assert "target" in str(err)
    else:
        assert action.dtype == np.float32 and action.shape == env.action_space.shape
        assert np.all(np.abs(action) <= 1.0)
        commanded = base.task.target_from_action(action.astype(float), base.goal, base.target)
        np.testing.assert_allclose(commanded[:p], np.asarray(target, dtype=float)[:p], atol=1e-6)
        if size > p:  # the same orientation (q and −q)
            quat = np.asarray(target, dtype=float)[p:]
            assert abs(commanded[p:] @ quat) / np.linalg.norm(quat) == pytest.approx(1.0, abs=1e-6)
    usable.check(env_id)


# ----------------------------------------------------------------------------- constructor
@FUZZ
@given(env_id=st.sampled_from(ENV_IDS), data=st.data())
def test_constructor_kwargs_are_accepted_or_rejected_naming_them(env_id, data):
    """The env class itself: ``gym.make`` inspects ``render_mode`` before the env sees it (and
    fails on a non-string with Gymnasium's own AttributeError)."""
    cls = load_env_creator(ENV_SPECS[env_id][0])
    kwargs = data.draw(st.dictionaries(st.sampled_from(keyword_arguments(cls)), KWARG_VALUES,
                                       min_size=1, max_size=2))
    try:
        env = base = cls(**kwargs)
    except (TypeError, ValueError) as err:
        assert any(name in str(err) for name in kwargs), (kwargs, err)
        return
    obs, _ = env.reset(seed=0)
    if base.obs_mode == "flat":
        assert np.all(np.isfinite(obs))
    if base.ticks_per_step * base.substeps <= 2000:
        obs, reward, *_ = env.step(env.action_space.sample())
        assert np.isfinite(reward)
        parts = obs.values() if isinstance(obs, dict) else [obs]
        assert all(np.all(np.isfinite(part)) for part in parts)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_an_unknown_kwarg_is_a_type_error(env_id):
    with pytest.raises(TypeError, match="'bogus'"):
        gym.make(env_id, bogus=1)
