"""Parameter hygiene (after python-control's tests): every constructor keyword argument is
documented in its class docstring's Arguments table and every documented one exists; a misspelled
one is rejected with a TypeError that names it and suggests the right one."""

import dataclasses
import inspect
import re

import gymnasium as gym
import pytest
from gymnasium.envs.registration import load_env_creator

from drrac_gym import ENV_SPECS
from drrac_gym.baselines import BASELINES
from drrac_gym.validation import keyword_arguments


def env_class(env_id):
    return load_env_creator(ENV_SPECS[env_id][0])


def documented_arguments(cls):
    """Backticked names in the first column of the docstring's ``## Arguments`` table."""
    section = cls.__doc__.split("## Arguments", 1)[1].split("\n\n", 1)[0]
    names = []
    for line in section.splitlines():
        cells = line.strip().split("|")
        if len(cells) > 2:
            names += re.findall(r"`(\w+)`", cells[1])
    return names


def assert_arguments_table_matches_the_constructor(cls):
    documented = documented_arguments(cls)
    assert len(documented) == len(set(documented)), "documented twice"
    assert set(documented) == set(keyword_arguments(cls))


@pytest.mark.parametrize("env_id", ENV_SPECS)
def test_arguments_table_matches_the_constructor(env_id):
    assert_arguments_table_matches_the_constructor(env_class(env_id))


@pytest.mark.lab
def test_eval_config_documents_its_fields_which_are_its_keyword_arguments():
    from drrac_gym.evaluation import EvalConfig

    assert_arguments_table_matches_the_constructor(EvalConfig)
    assert keyword_arguments(EvalConfig) == [f.name for f in dataclasses.fields(EvalConfig)]


@pytest.mark.parametrize("name", list(BASELINES))
def test_baseline_parameters_are_named_in_the_docstring(name):
    cls = BASELINES[name]
    for param in set(inspect.signature(cls.__init__).parameters) - {"self", "env"}:
        assert f"``{param}``" in cls.__doc__, param


@pytest.mark.parametrize("env_id", ENV_SPECS)
@pytest.mark.parametrize("wrong, right", [("controler", "controller"), ("max_sped", "max_speed"),
                                          ("torquehold", "torque_hold"), ("Kp", "kp")])
def test_a_misspelled_kwarg_is_named_with_a_suggestion(env_id, wrong, right):
    with pytest.raises(TypeError, match=rf"'{wrong}' \(did you mean '{right}'\?\)"):
        gym.make(env_id, **{wrong: 1})


@pytest.mark.parametrize("env_id", ENV_SPECS)
def test_every_unknown_kwarg_is_named_with_the_allowed_ones(env_id):
    with pytest.raises(TypeError) as err:
        gym.make(env_id, zzz=1, qqq=2)
    message = str(err.value)
    assert "'zzz'" in message and "'qqq'" in message and "did you mean" not in message
    assert all(name in message for name in keyword_arguments(env_class(env_id)))


def test_pose_env_arguments_reach_the_base_class():
    """The pose env passes the base's kwargs on through **kwargs: they are its arguments too."""
    names = keyword_arguments(env_class("drrac_gym/Puma560Pose-v0"))
    assert {"orientation_error", "rotation_scale", "controller", "max_speed"} <= set(names)
