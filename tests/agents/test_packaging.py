"""The wheel ships ``agents/`` as ``drrac_gym.agents`` (so ``drrac-gym train`` works installed);
pyproject.toml therefore lists the packages explicitly, and must not miss one."""

import sys
from pathlib import Path

from setuptools import find_packages

if sys.version_info >= (3, 11):
    import tomllib
else:  # the dev extra installs tomli there
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]


def test_pyproject_lists_every_package_and_maps_agents():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    found = set(find_packages(str(ROOT), include=["drrac_gym*"]))
    agents = {"drrac_gym.agents", "drrac_gym.agents.hyperparams", "drrac_gym.agents.pretrained"}
    assert found | agents == set(config["packages"])
    assert config["package-dir"] == {"drrac_gym.agents": "agents"}
    data = config["package-data"]
    assert "hyperparams/*.yml" in data["drrac_gym.agents"]
    assert {"*.zip", "*.json", "*.pkl"} <= set(data["drrac_gym.agents.pretrained"])
