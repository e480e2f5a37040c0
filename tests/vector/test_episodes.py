"""The batched env's episode traces: the metrics EpisodeRecorder computes from the steps'
ticks, bit for bit, also where an episode outgrows the arrays' first room."""

import gymnasium as gym
import numpy as np
import pytest

from drrac_gym.control.tick_loop import TickRecords
from drrac_gym.vector.episodes import EpisodeTraces
from drrac_gym.wrappers import EpisodeRecorder


@pytest.mark.parametrize("env_id", ["drrac_gym/TwoLink-v1", "drrac_gym/Puma560Pose-v1"])
def test_traces_give_the_recorders_metrics_past_their_first_room(env_id):
    """With no time limit the arrays start with room for 64 steps and grow: after 150 steps
    (and a sub-env restarted at step 20) each sub-env's metrics equal those EpisodeRecorder
    computes from the same steps' info["ticks"]."""
    venv_class = type(gym.make_vec(env_id, num_envs=1, vectorization_mode="vector_entry_point"))
    venv = venv_class(2, record_ticks=True, metrics=False)
    venv.reset(seed=4)
    traces = EpisodeTraces(EpisodeRecorder(venv.envs[0]), 2, venv.envs[0].ticks_per_step, None)
    recorders = [EpisodeRecorder(env) for env in venv.envs]
    rng = np.random.default_rng(0)
    arms = np.arange(2)
    for t in range(150):
        if t == 20:
            traces.start(1)
            recorders[1].start()
        *_, infos = venv.step_per_env(rng.uniform(-1, 1, venv.action_space.shape))
        ticks = [info["ticks"] for info in infos]
        traces.add(arms, TickRecords(**{
            name: np.stack([t[name] for t in ticks]) if name in ticks[0] else None
            for name in TickRecords._fields}))
        for recorder, info in zip(recorders, infos):
            recorder.add(info["ticks"])
    for i, info in enumerate(infos):
        assert repr(traces.compute(i, info)) == repr(recorders[i].compute(info))  # NaN too
    venv.close()
