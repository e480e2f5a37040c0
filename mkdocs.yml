# The docs site: `make docs` builds it into site/ (strict: a warning is an error);
# tests/test_docs.py builds it too and runs every Python block of its pages and of the README.
site_name: drrac-gym
site_description: Gymnasium/MuJoCo environments for singularity-robust resolved-acceleration control (DARAC, DRRAC)
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  hooks/
  reproduce/claims.md
  reproduce/claims.txt
theme:
  name: material
  features:
    - content.code.copy
    - navigation.sections
# docs/envs/*.md are written from the envs' docstrings by `python docs/hooks/env_pages.py` and
# committed (so that their links work in the repository too); the hook fails a stale one.
hooks:
  - docs/hooks/env_pages.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: google
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            members_order: source
            heading_level: 2
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.snippets:
      base_path: [docs]
      check_paths: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Environments:
      - Overview and conventions: environments.md
      - TwoLink-v0: envs/TwoLink-v0.md
      - Puma560Position-v0: envs/Puma560Position-v0.md
      - Puma560Pose-v0: envs/Puma560Pose-v0.md
      - MJCFArm-v0: envs/MJCFArm-v0.md
      - TwoLink-v1: envs/TwoLink-v1.md
      - Puma560Position-v1: envs/Puma560Position-v1.md
      - Puma560Pose-v1: envs/Puma560Pose-v1.md
      - PandaPosition-v1: envs/PandaPosition-v1.md
      - PandaPose-v1: envs/PandaPose-v1.md
      - The PUMA 560 model: puma560.md
      - PandaPosition-v1: envs/PandaPosition-v1.md
      - PandaPose-v1: envs/PandaPose-v1.md
  - Vector envs: vector.md
  - Controllers and equations: controllers.md
  - Actuator limits: actuator-limits.md
  - Redundant arms: panda.md
  - Evaluation and metrics: evaluation.md
  - "Benchmark: success, cost, headroom": benchmark.md
  - Training and pretrained policies: training.md
  - Sweeps (many seeds, Ray, rliable): sweeps.md
  - Reproducing the paper: reproduce.md
  - Rendering and headless machines: rendering.md
  - Performance: performance.md
  - Reliability: reliability.md
  - Development: development.md
  - API reference: api.md
  - Changelog: changelog.md
