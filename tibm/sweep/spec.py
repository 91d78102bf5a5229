"""The sweep file: its keys, its tiers, its cases (each a validated scene with an id that names
its folder), and what sweep.json records of the grid and the filament model."""

from __future__ import annotations

import copy
import hashlib
import itertools
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ..config import Scene, SceneError
from ..scene_file import identity_dump, parse_yaml, set_path, validate_scene


SWEEP_KEYS = ("name", "base", "grid", "tiers", "tier")


class SweepError(Exception):
    """A sweep file that cannot be used; ``problems`` holds one line per problem."""

    def __init__(self, problems: list[str]):
        super().__init__("\n".join(problems))
        self.problems = problems


@dataclass
class Case:
    index: int
    id: str
    params: dict[str, Any]
    scene: Scene

    @property
    def label(self) -> str:
        return ", ".join(f"{k}={v}" for k, v in self.params.items())


@dataclass
class Sweep:
    name: str
    tier: str | None
    cases: list[Case] = field(default_factory=list)

    def grid_and_step(self) -> dict:
        """The distinct grid sizes and time steps the cases run with, recorded in sweep.json: what
        makes two sweeps' runs comparable case by case (the study's --alone checks it)."""
        return {"domain.nx": sorted({c.scene.domain.nx for c in self.cases}),
                "domain.ny": sorted({c.scene.domain.ny for c in self.cases}),
                "time.dt": sorted({c.scene.time.dt for c in self.cases})}

    def filament_model(self) -> dict:
        """The distinct filament models the cases run (kernel, width, cross-section), recorded in
        sweep.json beside grid_and_step: runs of another model are not the same body (the study's
        --alone checks it), and the width says which cases the beam model holds for."""
        widths = {c.scene.ib.width for c in self.cases}
        return {"ib.delta": sorted({c.scene.ib.delta for c in self.cases}),
                "ib.width": sorted(w for w in widths if w is not None) + ([None] if None in widths else []),
                "ib.cross_section": sorted({c.scene.ib.cross_section for c in self.cases})}


def _set(data: dict, key: str, value: Any, where: str) -> None:
    try:
        set_path(data, key, copy.deepcopy(value))
    except SceneError as exc:
        raise SweepError([f"{where}: {line.removeprefix('--set ')}" for line in exc.problems]) from None


def _joint_keys(key: str) -> list[str]:
    """'filaments.0.center, filaments.1.center' -> the keys a joint grid entry sets together."""
    return [k.strip() for k in key.split(",")]


def case_id(scene: Scene) -> str:
    """SHA-256 (12 hex digits) of the resolved scene without its name: same physics, same id.

    ``ib.width`` is left out where it is null (a grid-tied kernel), and ``ib.cross_section``
    with the filaments' ``tie`` where there is no cross-section, so that the cases made before
    those keys existed keep their ids (and ``output.formats`` at its default, :func:`identity_dump`)."""
    data = identity_dump(scene)
    data.pop("name", None)
    if data["ib"].get("width") is None:
        data["ib"].pop("width", None)
    if data["ib"].get("cross_section") == "none":
        data["ib"].pop("cross_section")
        for fil in data.get("filaments", []):
            fil.pop("tie", None)
    return hashlib.sha256(yaml.safe_dump(data, sort_keys=True).encode()).hexdigest()[:12]


def load_sweep(path, tier: str | None = None) -> Sweep:
    """Read a sweep file and resolve every case; SweepError lists what is wrong."""
    path = Path(path)
    try:
        raw = parse_yaml(path.read_text(), str(path))
    except FileNotFoundError:
        raise SweepError([f"{path}: no such sweep file"]) from None
    except SceneError as exc:
        raise SweepError(exc.problems) from None
    if not isinstance(raw, dict):
        raise SweepError([f"{path}: the sweep file must hold a mapping with keys {', '.join(SWEEP_KEYS)}"])
    problems = [f"{k}: unknown key; allowed keys: {', '.join(SWEEP_KEYS)}" for k in raw if k not in SWEEP_KEYS]
    base = raw.get("base")
    if isinstance(base, str):
        base_path = (path.parent / base).resolve()
        try:
            base = parse_yaml(base_path.read_text(), str(base_path))
        except FileNotFoundError:
            problems.append(f"base: got {raw['base']!r}; no such scene file ({base_path})")
            base = None
        except SceneError as exc:
            problems.extend(exc.problems)
            base = None
    elif not isinstance(base, dict):
        problems.append(f"base: got {base!r}; a scene file name or a scene mapping is required")
        base = None
    grid = raw.get("grid")
    if not isinstance(grid, dict) or not grid:
        problems.append(f"grid: got {grid!r}; a mapping of scene keys to lists of values is required")
        grid = {}
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            problems.append(f"grid.{key}: got {values!r}; a non-empty list of values is required")
        elif "," in key:  # keys that vary together: each value gives one value per key
            n = len(_joint_keys(key))
            bad = [v for v in values if not isinstance(v, list) or len(v) != n]
            if bad:
                problems.append(f"grid.{key}: got {bad[0]!r}; each value must be a list of {n} values, one per key")
    tiers = raw.get("tiers") or {}
    if not isinstance(tiers, dict) or not all(isinstance(v, dict) or v is None for v in tiers.values()):
        problems.append(f"tiers: got {tiers!r}; a mapping of tier names to mappings of scene keys is required")
        tiers = {}
    tier = tier if tier is not None else raw.get("tier")
    if tier is not None and tier not in tiers:
        problems.append(f"tier: got {tier!r}; this sweep's tiers are {', '.join(map(str, tiers)) or '(none)'}")
    if problems or base is None:
        raise SweepError(problems)

    name = str(raw.get("name") or path.stem)
    sweep = Sweep(name, tier)
    keys = list(grid)
    for index, values in enumerate(itertools.product(*(grid[k] for k in keys))):
        data = copy.deepcopy(base)
        for k, v in (tiers.get(tier) or {}).items() if tier else ():
            _set(data, k, v, f"tiers.{tier}.{k}")
        params = dict(zip(keys, values))
        for k, v in params.items():
            for kk, vv in zip(_joint_keys(k), v) if "," in k else ((k, v),):
                _set(data, kk, vv, f"grid.{k}")
        try:
            scene = validate_scene(data, name=name)
        except SceneError as exc:
            raise SweepError([f"case {index} ({', '.join(f'{k}={v}' for k, v in params.items())}): {line}"
                              for line in exc.problems]) from None
        cid = case_id(scene)
        sweep.cases.append(Case(index, cid, params, scene.model_copy(update={"name": f"{name}-{cid}"})))
    ids = [c.id for c in sweep.cases]
    if len(set(ids)) != len(ids):
        raise SweepError(["grid: two combinations give the same scene (a key listed twice, or a value repeated)"])
    return sweep
