"""MkDocs hook: the env pages ``docs/envs/<name>.md``, one per registered env, are written from
the envs' docstrings (:func:`drrac_gym.envs.docstrings.env_page`), so the tables stay in the code;
they are committed, so that their links work in the repository too, and the build fails on one that
the code has left behind (``python docs/hooks/env_pages.py`` writes them anew). It also serves
``changelog.md``, the repository's ``CHANGELOG.md``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File, Files

from drrac_gym.envs import ENV_SPECS
from drrac_gym.envs.docstrings import env_page

ENV_DIR = Path(__file__).resolve().parents[1] / "envs"


def env_pages() -> dict[Path, str]:
    """Each env page's path and the text the code gives it."""
    return {ENV_DIR / f"{env_id.split('/')[1]}.md": env_page(env_id) for env_id in ENV_SPECS}


def on_pre_build(config) -> None:
    stale = [path.name for path, text in env_pages().items()
             if not path.is_file() or path.read_text() != text]
    if stale:
        raise PluginError(f"docs/envs/ {', '.join(stale)} differ from the envs' docstrings: run "
                          "python docs/hooks/env_pages.py")


def on_files(files: Files, config) -> Files:
    changelog = Path(config.config_file_path).parent / "CHANGELOG.md"
    files.append(File.generated(config, "changelog.md", content=changelog.read_text()))
    return files


if __name__ == "__main__":
    ENV_DIR.mkdir(exist_ok=True)
    for path, text in env_pages().items():
        path.write_text(text)
        print(f"wrote {path}", file=sys.stderr)
