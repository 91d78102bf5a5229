"""The documentation site builds from docs/ without a warning (mkdocs --strict), every page of
the navigation is on it, and every figure a page shows is there too."""

import re
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def nav_pages(nav) -> list[str]:
    out = []
    for entry in nav:
        for value in entry.values():
            out.extend(nav_pages(value) if isinstance(value, list) else [value])
    return out


def test_the_docs_site_builds_without_warnings(tmp_path):
    site = tmp_path / "site"
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
                          cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "WARNING" not in proc.stderr
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text().split("hooks:")[0])
    pages = nav_pages(config["nav"])
    assert sorted(pages) == sorted(p.name for p in (ROOT / "docs").glob("*.md"))  # every page in the navigation
    for page in pages:
        html = site / ("index.html" if page == "index.md" else f"{page.removesuffix('.md')}/index.html")
        assert html.exists(), page
        for src in re.findall(r'<img[^>]+src="([^"]+)"', html.read_text()):
            assert (html.parent / src).resolve().is_file(), f"{page}: {src} is not on the site"
