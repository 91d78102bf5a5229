"""The version is written once (tibm.__version__); pyproject.toml, CITATION.cff and the
changelog agree with it."""

import re
from pathlib import Path

import yaml

import tibm

ROOT = Path(__file__).resolve().parents[1]


def test_the_version_is_read_from_one_place():
    text = (ROOT / "pyproject.toml").read_text()  # read as text: tomllib needs Python 3.11
    project = text.split("[project]")[1].split("\n[")[0]
    assert not re.search(r"^version\s*=", project, re.M) and re.search(r'^dynamic = \["version"\]', project, re.M)
    assert 'version = { attr = "tibm.__version__" }' in text.split("[tool.setuptools.dynamic]")[1].split("\n[")[0]
    assert re.fullmatch(r"\d+\.\d+\.\d+", tibm.__version__)


def test_the_citation_and_the_changelog_name_this_version():
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert citation["cff-version"] == "1.2.0" and citation["version"] == tibm.__version__
    assert citation["title"] and citation["authors"]
    first = re.search(r"^## (\S+) \((\d{4}-\d\d-\d\d)\)$", (ROOT / "CHANGELOG.md").read_text(), re.M)
    assert first and first.group(1) == tibm.__version__
    assert first.group(2) == str(citation["date-released"])
