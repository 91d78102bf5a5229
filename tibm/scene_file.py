"""Scene files: YAML -> a validated :class:`tibm.config.Scene`, with short error messages, and
the resolved scene written back.

Validation is strict: unknown keys are rejected, strings are not coerced to numbers, integers
are accepted where a float is expected. PyYAML follows YAML 1.1 and reads ``1e-3`` as a string;
our loader also resolves the YAML 1.2 float spellings (``1e-3``, ``5E4``, ``.5``), so write
numbers as usual. Errors are collected into :class:`tibm.config.SceneError`, one line per
problem, each naming the key path (``filaments.0.length``), the value given and what is
allowed. ``--set KEY=VALUE`` overrides (:func:`apply_overrides`) read VALUE as YAML.
"""

from __future__ import annotations

import copy
import re
from pathlib import Path
from typing import Any, Union

import yaml
from pydantic import ValidationError

from .config import Output, Scene, SceneError


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads YAML 1.2 floats such as 1e-3 (PyYAML needs 1.0e-3)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def parse_yaml(text: str, source: str = "<string>") -> Any:
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SceneError([f"{source}: not valid YAML{where}: {problem}"]) from None


def set_path(data: dict, path: str, value: Any) -> None:
    """Set data[a][b][0][c] = value for path 'a.b.0.c', creating mappings as needed.

    A ``*`` in place of a list index sets the key in every element: 'filaments.*.length'.
    """
    keys = path.split(".")
    if "*" in keys:
        star = keys.index("*")
        node = data
        for key in keys[:star]:
            node = node.get(key) if isinstance(node, dict) else None
        if not isinstance(node, list) or not node:
            head = ".".join(keys[:star])
            raise SceneError([f"--set {path}: '{head}' is not a non-empty list, so '*' matches nothing"])
        for index in range(len(node)):
            set_path(data, ".".join(keys[:star] + [str(index)] + keys[star + 1:]), copy.deepcopy(value))
        return
    node: Any = data
    walked = []
    for key, nxt in zip(keys, keys[1:] + [None]):
        walked.append(key)
        if isinstance(node, list):
            if not key.isdigit() or int(key) >= len(node):
                raise SceneError(
                    [f"--set {path}: '{'.'.join(walked)}' is not an index of a list of {len(node)}"]
                )
            key = int(key)
        elif not isinstance(node, dict):
            raise SceneError([f"--set {path}: '{'.'.join(walked[:-1])}' is not a section"])
        if nxt is None:
            node[key] = value
        else:
            if isinstance(node, dict) and key not in node:
                node[key] = {}
            node = node[key]


def apply_overrides(data: dict, overrides: list[str]) -> dict:
    """Apply ``key.path=value`` strings (values parsed as YAML) to a raw scene mapping."""
    for item in overrides:
        if "=" not in item:
            raise SceneError([f"--set {item}: expected key.path=value"])
        path, raw = item.split("=", 1)
        value = parse_yaml(raw, f"--set {path}") if raw.strip() else None
        set_path(data, path.strip(), value)
    return data


def _describe(error: dict) -> str:
    loc = ".".join(str(p) for p in error["loc"]) or "scene"
    kind = error["type"]
    if kind == "value_error":
        # our own validators already write "key: got ...; allowed ..." lines
        msg = error["msg"].removeprefix("Value error, ")
        return msg
    if kind == "extra_forbidden":
        allowed = _allowed_keys(error["loc"][:-1])
        hint = f"; allowed keys: {', '.join(allowed)}" if allowed else ""
        return f"{loc}: unknown key{hint}"
    if kind == "missing":
        return f"{loc}: missing; this key is required"
    return f"{loc}: got {error['input']!r}; {error['msg'][0].lower()}{error['msg'][1:]}"


def _allowed_keys(loc: tuple) -> list[str]:
    model: Any = Scene
    for part in loc:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part) if hasattr(model, "model_fields") else None
        if field is None:
            return []
        ann = field.annotation
        args = getattr(ann, "__args__", ())
        model = args[0] if args else ann
    return list(model.model_fields) if hasattr(model, "model_fields") else []


def validate_scene(data: Any, name: str = "scene") -> Scene:
    if not isinstance(data, dict):
        raise SceneError([f"scene: got {type(data).__name__}; the file must hold a mapping of sections"])
    data = dict(data)
    data.setdefault("name", name)
    try:
        return Scene.model_validate(data)
    except ValidationError as exc:
        lines: list[str] = []
        unions: dict[tuple, list[dict]] = {}
        for err in exc.errors():
            loc = tuple(p for p in err["loc"] if not _is_union_tag(p))
            if len(loc) != len(err["loc"]):  # one branch of a Union failed: merge the branches
                unions.setdefault(loc, []).append({**err, "loc": loc})
            else:
                lines.extend(_describe(err).splitlines())
        for loc, errs in unions.items():
            allowed = " or ".join(e["msg"][0].lower() + e["msg"][1:] for e in errs)
            lines.append(f"{'.'.join(map(str, loc))}: got {errs[0]['input']!r}; {allowed}")
        raise SceneError(lines) from None


def _is_union_tag(part) -> bool:
    """pydantic names Union branches in error locations, e.g. "literal['auto']", "constrained-float"."""
    return isinstance(part, str) and ("[" in part or part in ("constrained-float", "constrained-int", "float", "int", "str"))


def read_scene_data(path: Union[str, Path]) -> Any:
    """A scene file's raw content (before defaults and ``auto`` values are resolved, so that
    overrides apply to what the file says). Raises SceneError for a missing or unreadable file."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise SceneError([f"{path}: no such scene file"]) from None
    except OSError as exc:
        raise SceneError([f"{path}: cannot read ({exc.strerror})"]) from None
    data = parse_yaml(text, str(path))
    return {} if data is None else data


def load_scene(path: Union[str, Path], overrides: list[str] = ()) -> Scene:
    """Read, override and validate a scene file. Raises SceneError with one line per problem."""
    data = read_scene_data(path)
    if isinstance(data, dict):
        apply_overrides(data, list(overrides))
    return validate_scene(data, name=Path(path).stem)


def identity_dump(scene: Scene) -> dict:
    """The resolved scene as JSON data for the ids and checks that tell one scene from another
    (a sweep case's id, a checkpoint's scene): ``output.formats`` is left out at its default, so
    that runs and checkpoints made before the key existed keep matching (the formats choose files,
    not numbers)."""
    data = scene.model_dump(mode="json")
    if data["output"]["formats"] == Output.model_fields["formats"].default:
        del data["output"]["formats"]
    return data


def scene_to_yaml(scene: Scene) -> str:
    """The resolved scene, every default filled in, as YAML that load_scene reads back."""
    return yaml.safe_dump(scene.model_dump(mode="json"), sort_keys=False)
