"""The version is written once (tibm/version.py, tibm.__version__); pyproject.toml, CITATION.cff and the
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
    assert 'version = { attr = "tibm.version.__version__" }' in text.split("[tool.setuptools.dynamic]")[1].split("\n[")[0]
    assert re.fullmatch(r"\d+\.\d+\.\d+", tibm.__version__)


def test_the_citation_and_the_changelog_name_this_version():
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert citation["cff-version"] == "1.2.0" and citation["version"] == tibm.__version__
    assert citation["title"] and citation["authors"]
    first = re.search(r"^## (\S+) \((\d{4}-\d\d-\d\d)\)$", (ROOT / "CHANGELOG.md").read_text(), re.M)
    assert first and first.group(1) == tibm.__version__
    assert first.group(2) == str(citation["date-released"])


def test_the_package_states_its_licence_authors_and_the_study_it_reproduces():
    text = (ROOT / "pyproject.toml").read_text()
    project = text.split("[project]")[1].split("\n[")[0]
    assert 'license = "MIT"' in project and 'license-files = ["LICENSE"]' in project
    assert "authors = " in project and "Topic :: Scientific/Engineering :: Physics" in project
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    paper = [r for r in citation["references"] if "Two Side-by-Side Flexible Filaments" in r["title"]]
    assert paper and [a["family-names"] for a in paper[0]["authors"]] == ["Kanchan", "Maniyeri", "Powar"]


def test_version_and_the_public_interface(capsys):
    from tibm.cli import main

    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"tibm {tibm.__version__}\n"
    assert set(tibm.__all__) <= set(dir(tibm))
    for name in tibm.__all__:
        if name != "__version__":
            assert getattr(tibm, name).__doc__, name


def test_the_package_carries_its_scenes_and_the_study_model(tmp_path, capsys):
    from tibm.cli import main
    from tibm.ml.cli import STUDY_MODEL

    shipped = tibm.scenes_dir()
    assert shipped.is_relative_to(Path(tibm.__file__).resolve().parent)  # package data: a wheel has it
    assert (ROOT / "scenes").resolve() == shipped  # the repository's scenes/ is that folder
    assert main(["scenes"]) == 0
    out = capsys.readouterr().out
    assert "demo.yaml " in out and "verify/jeffery.yaml " in out and "python -m tibm scenes --copy DIR" in out
    assert main(["scenes", "--copy", str(tmp_path / "mine")]) == 0
    copied = sorted(p.relative_to(tmp_path / "mine") for p in (tmp_path / "mine").rglob("*.yaml"))
    assert copied == sorted(p.relative_to(shipped) for p in shipped.rglob("*.yaml")) and len(copied) >= 20
    assert (tmp_path / "mine/demo.yaml").read_bytes() == (shipped / "demo.yaml").read_bytes()
    capsys.readouterr()
    assert main(["scenes", "--copy", str(tmp_path / "mine")]) == 2
    assert "pass --force to replace them" in capsys.readouterr().err
    assert main(["scenes", "--copy", str(tmp_path / "mine"), "--force"]) == 0
    # predict's default model is the committed study's, in the package
    assert STUDY_MODEL.is_relative_to(Path(tibm.__file__).resolve().parent)
    study = ROOT / "renders/sweep/paper-study_rotlet/report/ml/model.joblib"
    assert STUDY_MODEL.read_bytes() == study.read_bytes()
