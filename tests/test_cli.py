"""The drrac-gym command: what it imports for the commands that do not train (the training code's
own module is imported with the parser, as DESIGN's one-way imports want; it imports the 'train'
extra, Stable-Baselines3 and torch, only when it runs)."""

import json
import os
import subprocess
import sys

import pytest

TRAINING_MODULES = ("stable_baselines3", "torch")

CHECK = """
import json, sys
from drrac_gym import cli
code = cli.main(sys.argv[1:])
print(json.dumps({"code": code, "modules": sorted(m for m in MODULES if m in sys.modules),
                  "gl_chosen_first": "mujoco.egl" in sys.modules or "mujoco.osmesa" in sys.modules}))
"""


def run_command(*argv):
    """``cli.main(argv)`` in a fresh interpreter without MUJOCO_GL or a display: its exit code,
    the training modules it imported, and whether MuJoCo got a headless backend on import."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run([sys.executable, "-c", CHECK.replace("MODULES", repr(TRAINING_MODULES)), *argv],
                          capture_output=True, text=True, env=env, timeout=300, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("argv", [
    ("list",),
    ("evaluate", "--policy", "goal", "detour", "--episodes", "1", "--max-episode-steps", "2",
     "--no-progress"),
])
def test_commands_that_do_not_train_import_no_training_code(tmp_path, argv):
    extra = ("--out", str(tmp_path)) if argv[0] == "evaluate" else ()
    result = run_command(*argv, *extra)
    assert result["code"] == 0
    assert result["modules"] == []
    assert result["gl_chosen_first"]  # the headless default is set before MuJoCo is imported


def test_train_help_is_the_full_parser(capsys):
    from drrac_gym.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["train", "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "--algo" in out and "--demo" in out and "--final-eval-episodes" in out
