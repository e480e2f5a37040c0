"""The envs reproduce the recorded rollouts (``tests/envs/golden.py``): bit for bit on the same
machine and build, within :data:`~tests.envs.golden.RTOL` across BLAS kernels (and, for the chaotic
cases, by their invariants), as docs/reliability.md promises."""

from __future__ import annotations

import ctypes
import glob
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.envs import golden

RECORDED = np.load(golden.DATA)
CASES = golden.cases()
ROOT = Path(__file__).resolve().parents[2]


def _rollout(name: str, **changes) -> dict[str, np.ndarray]:
    env_id, kwargs, options = CASES[name]
    return golden.rollout(env_id, {**kwargs, **changes}, options, 100 + list(CASES).index(name),
                          name.endswith("blowup"))


@pytest.mark.parametrize("name", list(CASES))
def test_rollout_matches_recording(name):
    assert golden.mismatches(name, _rollout(name), RECORDED) == []


def test_recording_covers_failure_and_every_controller():
    flags = RECORDED["TwoLink-v0/rac/blowup:flags"]
    assert flags[-1, 0], "the undamped RAC case must end in a numerical failure (terminated)"
    assert {name.split("/")[1] for name in CASES} >= set(golden.CONTROLLERS)
    assert set(golden.CHAOTIC) <= set(CASES)


def test_a_deviation_beyond_the_tolerance_is_caught():
    name = "Puma560Pose-v0/drrac/physics"
    got = _rollout(name)
    key = "info/ticks/qpos"
    for factor, caught in ((10.0, True), (0.1, False)):
        moved = dict(got)
        moved[key] = got[key].copy()
        moved[key][3, 4, 1] += factor * golden.RTOL * (abs(got[key][3, 4, 1]) + golden.FLOOR)
        assert bool(golden.mismatches(name, moved, RECORDED)) is caught, factor


def test_a_quaternion_of_the_other_hemisphere_is_the_same_orientation():
    name = "Puma560Pose-v0/drrac/physics"
    got = _rollout(name)
    got["info/target"] = got["info/target"].copy()
    got["info/target"][2, 3:] *= -1.0
    assert golden.mismatches(name, got, RECORDED) == []
    got["info/target"][2, :3] *= -1.0
    assert golden.mismatches(name, got, RECORDED) != []


def test_chaotic_invariants_tell_drrac_at_rest_from_darac_fluctuating():
    """The DARAC boundary run compared by its invariants: DRRAC in its place (which comes to rest
    at the boundary) is caught, although it agrees within the tolerance over the horizon."""
    found = golden.mismatches("TwoLink-v0/darac/outside",
                              _rollout("TwoLink-v0/darac/outside", controller="drrac"), RECORDED)
    assert any(item.startswith("invariant fluctuating") for item in found), found


def test_rollouts_are_the_same_bits_in_another_process(tmp_path):
    """Same machine and build: a second process records every case to the last bit."""
    path = tmp_path / "again.npz"
    subprocess.run([sys.executable, "-W", "ignore", "-m", "tests.envs.golden", "record",
                    str(path)], cwd=ROOT, check=True, capture_output=True, timeout=600)
    again = np.load(path)
    here = golden.record_all()
    assert set(again.files) == set(here)
    for key, value in here.items():
        assert value.dtype == again[key].dtype and value.tobytes() == again[key].tobytes(), key


def _openblas_core() -> str | None:
    """The kernel family (``openblas_get_corename``) of NumPy's bundled OpenBLAS, or None."""
    libs = glob.glob(os.path.join(os.path.dirname(np.__file__), os.pardir, "numpy.libs",
                                  "*openblas*"))
    for path in libs:
        lib = ctypes.CDLL(path)
        for symbol in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename",
                       "openblas_get_corename64_", "openblas_get_corename"):
            fn = getattr(lib, symbol, None)
            if fn is not None:
                fn.restype = ctypes.c_char_p
                return fn().decode()
    return None


def _other_core(current: str) -> str | None:
    """An OpenBLAS core type that this CPU runs and that differs from ``current``."""
    flags = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else ""
    runnable = [core for core, flag in (("Haswell", " avx2"), ("SkylakeX", " avx512f"),
                                        ("Sandybridge", " avx")) if flag + " " in flags]
    return next((core for core in runnable if core != current), None)


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"),
                    reason="OpenBLAS core types named here are x86-64's")
def test_rollouts_agree_under_another_openblas_kernel():
    """A cross-CPU regression shows on the developers' own machine: the comparison again, in a
    process whose OpenBLAS runs other kernels than this one's."""
    current = _openblas_core()
    if current is None:
        pytest.skip("NumPy is not linked to a bundled OpenBLAS")
    other = _other_core(current)
    if other is None:
        pytest.skip(f"no other OpenBLAS core type runs on this CPU than {current}")
    env = {**os.environ, "OPENBLAS_CORETYPE": other}
    proc = subprocess.run([sys.executable, "-W", "ignore", "-m", "tests.envs.golden", "check"],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=600, check=False)
    assert proc.returncode == 0, f"under {other} (this process: {current}):\n{proc.stdout}"
