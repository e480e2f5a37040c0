"""stack_infos builds what Gymnasium's VectorEnv._add_info builds env by env, dtypes included."""

import numpy as np
import pytest
from gymnasium.vector import VectorEnv

from drrac_gym.vector.infos import stack_infos
from tests.vector.test_batched import same


def gymnasium_infos(infos):
    env = VectorEnv()
    env.num_envs = len(infos)
    out = {}
    for i, info in enumerate(infos):
        if info:
            out = env._add_info(out, info, i)
    return out


def info(k):
    return {"d": 0.5 * k, "n": k, "ok": k % 2 == 0, "f32": np.float32(k), "ee": np.arange(3.0) + k,
            "q": np.full(2, k, dtype=np.float32), "obj": ("x", k),
            "w": {"a": k, "b": float(k)}, "final_obs": np.ones(2) * k}


@pytest.mark.parametrize("infos", [
    [info(0), info(1), info(2)],                                   # every key everywhere
    [info(0), None, info(2)],                                      # a sub-env with nothing
    [{"d": 1.0}, info(1), {"d": 2, "w": {"a": 3}}],               # keys missing; int in a float
    [{"n": 1}, {"n": 2.7}, {"ee": np.zeros(3, dtype=np.float32)}],  # float in an int; late key
    [{"x": np.zeros(2)}, {"x": np.ones(2)}],                       # arrays, all present
])
def test_stack_infos_is_gymnasiums_add_info(infos):
    same(stack_infos(infos), gymnasium_infos(infos))
