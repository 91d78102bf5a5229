"""The README's scene reference lists every scene key, with the default the code uses."""

import re
from pathlib import Path

from pydantic_core import PydanticUndefined

from tibm.config import Filament, Scene

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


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
    rows = dict(re.findall(r"^\| `([a-zN_.]+)` \| ([^|]+) \|", README, flags=re.M))
    for key, default in scene_keys():
        assert key in rows, f"README scene reference lacks {key}"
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
