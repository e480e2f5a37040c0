# Two commands on a fresh machine: `make demo` and `make test`. Both set up .venv themselves.
# `make test-fast` is the library tier of the tests, in a venv of its own (.venv-fast).
# `make wheel-check` builds the release files and tests the installed wheel (`make test` runs it).
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
# torch is pinned through constraints.txt: torch 2.13.0 is a CPU build on the project's machines;
# installing it before stable-baselines3 keeps pip from pulling a CUDA build.
PIP_INSTALL := $(PIP) install --quiet --disable-pip-version-check -c constraints.txt
# Headless rendering backend (egl, osmesa; glfw needs a display). MuJoCo sets PYOPENGL_PLATFORM
# to match for egl and osmesa: a different PYOPENGL_PLATFORM in the environment breaks it.
export MUJOCO_GL ?= osmesa
# The tests compare against the compiled step: a failed C build fails the install here.
export DRRAC_GYM_REQUIRE_KERNEL ?= 1

.PHONY: demo test test-fast wheel-check docs bench gif system-deps clean

# What an install of drrac-gym depends on (a change reinstalls).
INSTALL_INPUTS := pyproject.toml setup.py drrac_gym/control/_tick.c drrac_gym/control/_law.h drrac_gym/control/_pool.h drrac_gym/control/_torque.h constraints.txt

# A venv (.venv, .venv-fast) with an up-to-date pip.
%/bin/python:
	$(PYTHON) -m venv $*
	$@ -m pip install --quiet --disable-pip-version-check --upgrade pip

$(VENV)/.base: $(INSTALL_INPUTS) | $(PY)
	$(PIP_INSTALL) -e .
	touch $@

$(VENV)/.dev: $(INSTALL_INPUTS) | $(PY)
	$(PIP_INSTALL) torch==2.13.0
	$(PIP_INSTALL) -e '.[train,dev]'
	touch $@ $(VENV)/.base

# Headless rendering: MUJOCO_GL=osmesa needs Debian's libosmesa6, MUJOCO_GL=egl libegl1 and an
# EGL driver (libegl-mesa0: Mesa, software rendering without a GPU).
GL_PACKAGES_osmesa := libosmesa6
GL_LIBRARY_osmesa := libOSMesa
GL_PACKAGES_egl := libegl1 libegl-mesa0
GL_LIBRARY_egl := libEGL_mesa
system-deps:
	@if [ -n "$(GL_PACKAGES_$(MUJOCO_GL))" ] && ! ldconfig -p | grep -q "$(GL_LIBRARY_$(MUJOCO_GL))"; then \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq $(GL_PACKAGES_$(MUJOCO_GL)) >/dev/null; \
	  else echo "MUJOCO_GL=$(MUJOCO_GL) needs: sudo apt-get install $(GL_PACKAGES_$(MUJOCO_GL))"; fi; fi

demo: $(VENV)/.base
	$(VENV)/bin/drrac-gym reproduce --out out/reproduce
	$(VENV)/bin/drrac-gym evaluate --env drrac_gym/TwoLink-v0 --controller darac drrac \
	  --policy goal projected detour --episodes 100 --seed 0 --workers 2 --out out/evaluate
	@echo; echo "The paper's claims (out/reproduce/claims.txt):"; cat out/reproduce/claims.txt

test: $(VENV)/.dev system-deps
	$(PY) -m pytest
	$(MAKE) --no-print-directory wheel-check

# The library tier (tests not marked `lab`; docs/development.md): drrac-gym with its core
# requirements but LAB_ONLY_DEPS, and the dev extra's pytest and hypothesis; no torch, SB3, Ray,
# rliable or matplotlib. Version bounds come from the package's metadata (pyproject.toml).
FAST_VENV ?= .venv-fast
FAST_PY := $(FAST_VENV)/bin/python
FAST_PIP_INSTALL := $(FAST_PY) -m pip install --quiet --disable-pip-version-check -c constraints.txt
# Core requirements that only the lab imports (evaluation, sweep, reproduce, figures, benchmarks).
LAB_ONLY_DEPS := matplotlib tqdm tabulate
FAST_TOOLS := pytest hypothesis
NOT_IN_FAST := torch stable_baselines3 ray rliable matplotlib
define FAST_REQUIREMENTS
import importlib.metadata as md, re
for requirement in md.requires("drrac-gym"):
    spec, _, marker = requirement.partition(";")
    name = re.match(r"[A-Za-z0-9_.-]+", spec).group().lower()
    core = not marker.strip() and name not in "$(LAB_ONLY_DEPS)".split()
    if core or ("extra == \"dev\"" in marker and name in "$(FAST_TOOLS)".split()):
        print(spec.strip())
endef
export FAST_REQUIREMENTS
define FAST_CHECK
import importlib.util, sys
found = [m for m in "$(NOT_IN_FAST)".split() if importlib.util.find_spec(m)]
sys.exit(f"$(FAST_VENV) has {found}: the library tier must not need them" if found else None)
endef
export FAST_CHECK

$(FAST_VENV)/.ready: $(INSTALL_INPUTS) | $(FAST_PY)
	$(FAST_PIP_INSTALL) --no-deps -e .
	$(FAST_PY) -c "$$FAST_REQUIREMENTS" > $(FAST_VENV)/requirements.txt
	$(FAST_PIP_INSTALL) -r $(FAST_VENV)/requirements.txt
	@echo "(pip's complaint that drrac-gym requires $(LAB_ONLY_DEPS) is expected here: only the lab imports them)"
	$(FAST_PY) -c "$$FAST_CHECK"
	touch $@

test-fast: $(FAST_VENV)/.ready
	$(FAST_PY) -m pytest --library

# The release check (docs/development.md, "Releases"), the last step of `make test`:
# 1. the sdist and, built from it, the wheel into dist/ (DRRAC_GYM_REQUIRE_KERNEL, above: the C
#    step must build);
# 2. the wheel's manylinux tag where the toolchain allows it (auditwheel, with the venv's
#    patchelf); else auditwheel says why and the wheel keeps its linux tag. The C step links libc
#    alone (MuJoCo's functions are bound at run time): nothing may be grafted into the wheel;
# 3. both files' metadata (twine);
# 4. the wheel in a fresh venv in a temporary folder outside the checkout, with its core
#    requirements, pytest and hypothesis (no torch, SB3, Ray), and from the sdist the tests, the
#    README (whose example a test runs) and pyproject.toml (pytest's configuration), no package
#    sources. There INSTALLED_CHECK stops it if drrac_gym is imported from elsewhere than the
#    venv, or the wheel lacks the lab's data; then the library tier (less tests/test_layers.py,
#    which reads the checkout's sources; DRRAC_GYM_REQUIRE_KERNEL stops it if the wheel's
#    compiled step does not load) and `drrac-gym reproduce --quick` run against the wheel.
DIST ?= dist
define INSTALLED_CHECK
import os, sys, sysconfig
from pathlib import Path
import drrac_gym
from drrac_gym.control import kernel
site = sysconfig.get_path("platlib")
if not drrac_gym.__file__.startswith(site + os.sep):
    sys.exit(f"drrac_gym is imported from {drrac_gym.__file__}, not from the wheel in {site}")
agents = Path(drrac_gym.__file__).parent / "agents"
for data in ("hyperparams/*.yml", "pretrained/*.zip", "pretrained/*.json", "pretrained/*.pkl"):
    if not list(agents.glob(data)):
        sys.exit(f"the wheel has no drrac_gym/agents/{data}")
print(f"drrac-gym {drrac_gym.__version__} in {site}: {kernel.status()}")
endef
export INSTALLED_CHECK
LINUX_WHEEL = $(DIST)/*-linux_*.whl
WHEEL_VENV_INSTALL := venv/bin/python -m pip install --quiet --disable-pip-version-check \
  -c constraints.txt

wheel-check: $(VENV)/.dev
	rm -rf $(DIST)
	$(PY) -m build --outdir $(DIST) .
	$(PY) -m auditwheel show $(LINUX_WHEEL)
	if PATH="$(abspath $(VENV))/bin:$$PATH" \
	  $(PY) -m auditwheel repair --wheel-dir $(DIST) $(LINUX_WHEEL); then rm $(LINUX_WHEEL); \
	else echo "drrac-gym: no manylinux tag (auditwheel, above): the wheel keeps its linux tag"; fi
	@if $(PY) -m zipfile -l $(DIST)/*.whl | grep -q '\.libs/'; then \
	  echo "auditwheel grafted a shared library into the wheel: the C step must not link one"; exit 1; fi
	$(PY) -m twine check --strict $(DIST)/*
	set -eu; unset PYTHONPATH; tmp=$$(mktemp -d); trap 'rm -rf "$$tmp"' EXIT; \
	cp constraints.txt $(DIST)/*.whl "$$tmp/"; \
	tar -xzf $(DIST)/*.tar.gz -C "$$tmp" --strip-components=1 \
	  --wildcards '*/tests/*' '*/README.md' '*/pyproject.toml'; \
	cd "$$tmp"; \
	$(PYTHON) -m venv venv; \
	$(WHEEL_VENV_INSTALL) ./*.whl; \
	venv/bin/python -c "$$FAST_REQUIREMENTS" > requirements.txt; \
	$(WHEEL_VENV_INSTALL) -r requirements.txt; \
	venv/bin/python -c "$$INSTALLED_CHECK"; \
	venv/bin/python -m pytest -p no:cacheprovider --library -q --ignore=tests/test_layers.py tests; \
	venv/bin/drrac-gym reproduce --quick --out reproduce

# The docs site (mkdocs.yml; strict: a warning is an error) into site/.
docs: $(VENV)/.dev
	$(VENV)/bin/mkdocs build --strict

# The README's GIF: DARAC and DRRAC side by side on the two-link Figs. 3/4 run, at 1/4 speed.
gif: $(VENV)/.dev system-deps
	$(PY) -m drrac_gym.video two_link_outside docs/two_link_darac_vs_drrac.gif \
	  --duration 1.5 --size 320 --fps 25 --speed 0.25

bench: $(VENV)/.dev
	$(PY) benchmarks/bench.py

clean:
	rm -rf $(VENV) $(FAST_VENV) out build dist site *.egg-info
