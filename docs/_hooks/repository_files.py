"""MkDocs hook: the repository files the pages link to (figures under renders/, the committed
reports, the scenes, the README) are copied into the site under repo/, and the links point there,
so that the site shows them as the repository does."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

LINK = re.compile(r"(\]\()\.\./([^)#\s]+)")
_referenced: set[str] = set()


def on_page_markdown(markdown, page, config, files):
    depth = page.url.count("/") if config["use_directory_urls"] else page.file.src_uri.count("/")
    prefix = "../" * depth

    def rewrite(m):
        _referenced.add(m.group(2))
        return f"{m.group(1)}{prefix}repo/{m.group(2)}"

    return LINK.sub(rewrite, markdown)


def on_post_build(config):
    root = Path(config["config_file_path"]).parent
    site = Path(config["site_dir"])
    for rel in sorted(_referenced):
        source = root / rel
        if source.is_file():
            target = site / "repo" / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target)
