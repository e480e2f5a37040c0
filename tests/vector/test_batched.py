"""The batched vector env: the same results as the single env and as Gymnasium's SyncVectorEnv,
bit for bit, for every registered env; threads; failures; bad input."""

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import drrac_gym
from drrac_gym.control.kernel import REASON, RUN
from drrac_gym.metrics import METRIC_NAMES
from drrac_gym.vector import ArmVectorEnv
from drrac_gym.wrappers import EpisodeMetrics

ENV_IDS = list(drrac_gym.ENV_SPECS)


def make_vec(env_id, num_envs=3, **kwargs):
    return gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point",
                        **kwargs)


def same(a, b, where=""):
    """Bitwise equality of nested dicts / arrays (object arrays element by element)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), (where, sorted(set(a) ^ set(b)))
        for k in a:
            same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert type(a) is type(b) and len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{where}[{k}]")
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and (a.dtype, a.shape) == (b.dtype, b.shape), where
        if a.dtype == object:
            for x, y in zip(a, b):
                same(x, y, where)
        else:
            assert a.tobytes() == b.tobytes(), where
    else:
        assert type(a) is type(b) and a == b, (where, a, b)


#: Added to infos by rl-zoo3's replacement of Gymnasium's TimeLimit, once rl_zoo3 is imported in
#: the test session (tests/agents): not part of the env's info.
ZOO_KEYS = ("TimeLimit.truncated", "_TimeLimit.truncated")


def without_zoo_keys(value):
    """``value`` (a step or reset result) with :data:`ZOO_KEYS` removed from its infos."""
    if isinstance(value, dict):
        return {k: without_zoo_keys(v) for k, v in value.items() if k not in ZOO_KEYS}
    if isinstance(value, tuple):
        return tuple(without_zoo_keys(v) for v in value)
    return value


def actions(space, steps, seed=1):
    rng = np.random.default_rng(seed)
    return [rng.uniform(-1.0, 1.0, space.shape) for _ in range(steps)]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_every_env_has_a_batched_vector_env(env_id):
    venv = make_vec(env_id, num_envs=2)
    assert isinstance(venv, ArmVectorEnv) and venv.num_envs == 2
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    single = gym.make(env_id)
    assert venv.single_observation_space == single.observation_space
    assert venv.single_action_space == single.action_space
    assert venv.max_episode_steps == single.spec.max_episode_steps
    venv.close()
    single.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_sub_env_i_is_the_single_env_bit_for_bit(env_id):
    """Same seed (seed + i) and actions: the observations and rewards of sub-env i are those of
    the single env, through the time limit and the next-step autoreset."""
    steps = gym.spec(env_id).max_episode_steps + 5
    venv = make_vec(env_id, controller="darac")
    obs, _ = venv.reset(seed=10)
    acts = actions(venv.action_space, steps)
    batched = [venv.step(a)[:2] for a in acts]
    for i in range(venv.num_envs):
        env = gym.make(env_id, controller="darac")
        o, _ = env.reset(seed=10 + i)
        same(obs[i], o)
        done = False
        for (b_obs, b_reward), a in zip(batched, acts):
            if done:
                (o, _), r, done = env.reset(), 0.0, False
            else:
                o, r, terminated, truncated, _ = env.step(a[i])
                done = terminated or truncated
            same(b_obs[i], o)
            assert b_reward[i] == r
        env.close()
    venv.close()


def without_ticks(value):
    """A step result with the infos' ``ticks`` (and their masks) removed."""
    if isinstance(value, dict):
        return {k: without_ticks(v) for k, v in value.items() if k not in ("ticks", "_ticks")}
    if isinstance(value, tuple):
        return tuple(without_ticks(v) for v in value)
    return value


@pytest.mark.parametrize("record_ticks", [True, False])
@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
@pytest.mark.parametrize("env_id", ["drrac_gym/TwoLink-v1", "drrac_gym/Puma560Pose-v0"])
def test_same_as_sync_vector_env_with_episode_metrics(env_id, mode, record_ticks):
    """Everything, infos included (ticks recorded or not, episode metrics in-process), equals
    SyncVectorEnv over EpisodeMetrics-wrapped single envs."""
    venv = make_vec(env_id, record_ticks=record_ticks, autoreset_mode=mode)
    sync = gym.make_vec(env_id, num_envs=3, vectorization_mode="sync", wrappers=[EpisodeMetrics],
                        vector_kwargs={"autoreset_mode": mode})
    same(venv.reset(seed=3), without_zoo_keys(sync.reset(seed=3)))
    ended = 0
    for t, a in enumerate(actions(venv.action_space, gym.spec(env_id).max_episode_steps + 10)):
        out, ref = venv.step(a), without_zoo_keys(sync.step(a))
        if not record_ticks:
            ref = without_ticks(ref)
        same(out, ref, f"step {t}")
        infos = out[4].get("final_info", {}) if mode == AutoresetMode.SAME_STEP else out[4]
        ended += int(np.count_nonzero(infos.get("_episode_metrics", [])))
    assert ended == 3  # each sub-env ended one episode, with its metrics
    venv.close()
    sync.close()


def test_ticks_are_opt_in_and_metrics_come_at_the_episode_end():
    venv = make_vec("drrac_gym/TwoLink-v1", num_envs=2)
    venv.reset(seed=0)
    for t, a in enumerate(actions(venv.action_space, 60)):
        *_, truncated, infos = venv.step(a)
        assert "ticks" not in infos
        assert ("episode_metrics" in infos) == (t == 59) == bool(truncated.all())
    assert set(METRIC_NAMES) <= set(infos["episode_metrics"])
    venv.close()
    quiet = make_vec("drrac_gym/TwoLink-v1", num_envs=2, metrics=False)
    quiet.reset(seed=0)
    for a in actions(quiet.action_space, 60):
        infos = quiet.step(a)[4]
    assert "episode_metrics" not in infos
    quiet.close()


@pytest.mark.skipif(RUN is None, reason=f"no compiled step: {REASON}")
@pytest.mark.parametrize("env_id", ["drrac_gym/TwoLink-v0", "drrac_gym/Puma560Pose-v1"])
def test_one_thread_and_two_give_the_same_bits(env_id):
    runs = []
    for threads in (1, 2):
        venv = make_vec(env_id, num_envs=5, num_threads=threads, record_ticks=True)
        assert venv.num_threads == threads
        out = [venv.reset(seed=1)]
        out += [venv.step(a) for a in actions(venv.action_space, 12)]
        runs.append(out)
        venv.close()
    same(*runs)


def _rollout(env_id, num_threads, steps=8):
    venv = make_vec(env_id, num_envs=5, num_threads=num_threads)
    out = [venv.reset(seed=1)]
    out += [venv.step(a) for a in actions(venv.action_space, steps)]
    venv.close()
    return out


@pytest.mark.skipif(RUN is None, reason=f"no compiled step: {REASON}")
def test_envs_stepped_at_once_from_two_python_threads_give_their_own_bits():
    """The kernel's thread pool serves one call at a time; a call that finds it busy runs on
    threads of its own: each env still gets the bits it gets alone."""
    import threading

    alone = {env_id: _rollout(env_id, 2) for env_id in ENV_IDS[:2]}
    together = {}
    threads = [threading.Thread(target=lambda e=env_id: together.update({e: _rollout(e, 2, 40)}))
               for env_id in alone]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for env_id, out in alone.items():
        same(out, together[env_id][: len(out)])


def _forked_rollout(env_id, queue):
    queue.put(pickle.dumps(_rollout(env_id, 2)))


@pytest.mark.skipif(RUN is None, reason=f"no compiled step: {REASON}")
def test_a_forked_child_steps_with_two_threads_after_its_parent_did():
    """The parent's pool workers do not exist in a forked child (SubprocVecEnv's default start
    method): the child starts its own pool, and gets the parent's bits."""
    import multiprocessing

    env_id = "drrac_gym/TwoLink-v0"
    parent = _rollout(env_id, 2)
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=_forked_rollout, args=(env_id, queue))
    child.start()
    try:
        out = pickle.loads(queue.get(timeout=60))
        child.join(timeout=60)
    finally:
        child.kill()
    assert child.exitcode == 0
    same(parent, out)


def test_a_failing_sub_env_is_rolled_back_and_reported_alone():
    """Undamped RAC blows up: sub-env 1 at once (driven at the boundary), the others at other
    steps. Every sub-env runs exactly as the single env does alone, failures included: a failing
    arm is rolled back and reported without touching the others."""
    blowup = {"ee0": [0.0, 0.5], "goal": [0.0, 1.2]}
    venv = make_vec("drrac_gym/TwoLink-v0", controller="rac")
    venv.reset(seed=0)
    venv.reset(seed=[None, 7, None], options={"reset_mask": np.array([False, True, False]),
                                             **blowup})
    acts = actions(venv.action_space, 20)
    steps = [venv.step(a) for a in acts]
    failed = np.array([s[4]["numerical_failure"] for s in steps])
    assert failed[:5, 1].any() and (failed.any(axis=1) & ~failed.all(axis=1)).any()
    for i, (seed, options) in enumerate([(0, None), (7, blowup), (2, None)]):
        env = gym.make("drrac_gym/TwoLink-v0", controller="rac")
        env.reset(seed=seed, options=options)
        for (obs, reward, terminated, *_), a in zip(steps, acts):
            o, r, te, *_ = env.step(a[i])
            same(obs[i], o)
            assert reward[i] == r and terminated[i] == te
            if te:
                break
        assert np.isfinite(obs[i]).all()
        env.close()
    venv.close()


def test_a_failed_episodes_metrics_are_the_single_envs():
    """Undamped RAC under random actions fails numerically in some sub-envs: their episode
    metrics (from the valid ticks only) equal those of EpisodeMetrics over the single env."""
    venv = make_vec("drrac_gym/TwoLink-v0", controller="rac")
    sync = gym.make_vec("drrac_gym/TwoLink-v0", num_envs=3, vectorization_mode="sync",
                        wrappers=[EpisodeMetrics], controller="rac")
    same(venv.reset(seed=0), without_zoo_keys(sync.reset(seed=0)))
    failures = 0
    for t, a in enumerate(actions(venv.action_space, 30)):
        out = venv.step(a)
        same(out, without_ticks(without_zoo_keys(sync.step(a))), f"step {t}")
        failures += int(np.count_nonzero(out[4].get("numerical_failure", [])))
    assert failures > 0
    venv.close()
    sync.close()


def test_pickles_as_its_constructor_call():
    """Like the single envs (EzPickle), a pickle re-creates the env from its arguments."""
    venv = make_vec("drrac_gym/Puma560Position-v1", num_envs=2, controller="darac")
    venv.reset(seed=4)
    venv.step(venv.action_space.sample())
    clone = pickle.loads(pickle.dumps(venv))
    assert clone.num_envs == 2 and clone.envs[0].controller.law_name == "darac"
    acts = actions(venv.action_space, 5)
    same([venv.reset(seed=4), *(venv.step(a) for a in acts)],
         [clone.reset(seed=4), *(clone.step(a) for a in acts)])
    venv.close()
    clone.close()


@pytest.mark.parametrize(("kwargs", "error", "match"), [
    ({"num_threads": 0}, ValueError, "num_threads"),
    ({"record_ticks": "yes"}, TypeError, "record_ticks"),
    ({"autoreset_mode": "disabled"}, ValueError, "autoreset_mode"),
    ({"render_mode": "rgb_array"}, ValueError, "render_mode"),
    ({"controler": "drrac"}, TypeError, "controler"),
    ({"controller": "nope"}, ValueError, "controller"),
])
def test_bad_kwargs_are_named(kwargs, error, match):
    with pytest.raises(error, match=match):
        make_vec("drrac_gym/TwoLink-v1", **kwargs)


def test_bad_calls_are_refused_and_the_env_stays_usable():
    venv = make_vec("drrac_gym/TwoLink-v1", num_envs=2)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="actions must have shape"):
        venv.step(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="action"):
        venv.step(np.full((2, 2), np.nan))
    with pytest.raises(ValueError, match="seed"):
        venv.reset(seed=[1, 2, 3])
    with pytest.raises(ValueError, match="reset_mask"):
        venv.reset(options={"reset_mask": np.zeros(2, dtype=bool)})
    with pytest.raises(ValueError, match="unknown reset option"):
        venv.reset(options={"q1": [0.0, 0.0]})
    obs, *_ = venv.step(np.zeros((2, 2)))
    assert np.isfinite(obs).all()
    venv.close()


def test_a_non_finite_action_changes_no_sub_env_target():
    """The actions are checked for all sub-envs before any target moves, so a refused step leaves
    the batch where it was: the next step gives what a fresh batch gives."""
    refused, fresh = (make_vec("drrac_gym/Puma560Pose-v1", num_envs=3) for _ in range(2))
    for venv in (refused, fresh):
        venv.reset(seed=4)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (3, 6))
    bad = actions.copy()
    bad[2, 4] = np.inf
    before = [env.target.copy() for env in refused.envs]
    with pytest.raises(ValueError, match="action"):
        refused.step(bad)
    for env, target in zip(refused.envs, before):
        np.testing.assert_array_equal(env.target, target)
    for a, b in zip(refused.step(actions)[:2], fresh.step(actions)[:2]):
        np.testing.assert_array_equal(a, b)
    refused.close()
    fresh.close()
