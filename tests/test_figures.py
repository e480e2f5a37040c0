"""drrac_gym.figures draws without pyplot, so it leaves the user's matplotlib backend alone."""

import os
import subprocess
import sys


def test_importing_figures_keeps_the_users_backend():
    code = "import matplotlib, drrac_gym.figures; print(matplotlib.get_backend())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, "MPLBACKEND": "pdf"})
    assert out.stdout.strip() == "pdf"
