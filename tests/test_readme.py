"""The README and docs/: every scene key documented with the default the code uses, every command
in the README, every link inside the repository."""

import re
from pathlib import Path

from pydantic_core import PydanticUndefined

from tibm.config import Filament, Scene

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
SCENES_DOC = (ROOT / "docs" / "scenes.md").read_text()
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def scene_keys():
    for name, field in Scene.model_fields.items():
        ann = field.annotation
        models = [a for a in getattr(ann, "__args__", ()) if hasattr(a, "model_fields")]  # Optional[Section]
        sub = getattr(models[0] if models else ann, "model_fields", None)
        if name == "filaments":
            yield name, field.default
            for fname, ffield in Filament.model_fields.items():
                yield f"filaments.N.{fname}", ffield.default
        elif sub is None:
            yield name, field.default
        else:
            if models:
                yield name, "on"
            for sname, sfield in sub.items():
                yield f"{name}.{sname}", sfield.default


def test_scene_reference_lists_every_key_with_its_default():
    rows = dict(re.findall(r"^\| `([a-zN_.]+)` \| ([^|]+) \|", SCENES_DOC, flags=re.M))
    for key, default in scene_keys():
        assert key in rows, f"docs/scenes.md's scene reference lacks {key}"
        cell = rows[key].strip()
        if default is PydanticUndefined:
            assert cell == "*required*", key
        elif isinstance(default, (int, float, str)) and default != "":
            assert cell.strip("`") == str(default), (key, cell, default)


def test_readme_starts_with_the_two_commands():
    blocks = re.findall(r"```bash\n(.*?)\n```", README, flags=re.S)
    assert blocks[0] == "python -m pip install -e . && python -m tibm scenes/demo.yaml"
    assert blocks[1] == 'python -m pip install -e ".[test]" && python -m pytest'
    ci = (Path(__file__).resolve().parents[1] / ".ci/run").read_text()
    assert blocks[1] in ci


def test_readme_shows_every_command_and_stays_short():
    from tibm.cli import SUMMARIES

    for name in SUMMARIES:
        assert re.search(rf"^python -m tibm {name} ", README, flags=re.M), f"the README's tour lacks {name}"
    assert len(README.splitlines()) <= 250


def test_every_link_stays_inside_the_repository():
    for page in PAGES:
        text = page.read_text()
        assert "../shared" not in text and "numerics.md" not in text, page.name
        for target in re.findall(r"\]\(([^)]+)\)", text):
            assert not re.match(r"[a-z]+://", target), f"{page.name} links outside the repository: {target}"
            path = (page.parent / target.split("#")[0]).resolve()
            assert path.exists() and ROOT in path.parents, f"{page.name}: {target} does not exist in the repository"
            anchor = target.partition("#")[2]
            if anchor and path.suffix == ".md":
                headings = re.findall(r"^#+ (.+)$", path.read_text(), flags=re.M)
                # Python-Markdown's toc slugify, as the docs site makes them: word characters
                # (underscores too), spaces and hyphens kept, spaces to hyphens
                slugs = {re.sub(r"[-\s]+", "-", re.sub(r"[^\w\s-]", "", h.lower()).strip()) for h in headings}
                assert anchor in slugs, f"{page.name}: {target}: no such heading"


def test_code_and_tests_cite_only_what_ships():
    for path in [*ROOT.glob("tibm/**/*.py"), *ROOT.glob("tests/*.py")]:
        if path.name == "test_readme.py":
            continue
        text = path.read_text()
        for outside in ("../shared", "numerics.md", "ml-protocol.md", "architecture.md"):
            assert outside not in text, f"{path.relative_to(ROOT)} cites {outside}"
