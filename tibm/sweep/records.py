"""What a sweep folder records, from its case folders: case.yaml in each, dataset.csv and
series.h5 (through :mod:`tibm.analysis.dataset`), and the sweep record sweep.json."""

from __future__ import annotations

import json
import os
from pathlib import Path

from ..config import Scene
from ..scene_file import scene_to_yaml
from ..analysis import dataset
from .case import CASE_FILE, read_marker
from .spec import Case, Sweep


def _write_text_atomic(path: Path, text: str) -> None:
    tmp = path.with_suffix(f"{path.suffix}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def prepare(sweep: Sweep, out: Path) -> list[Path]:
    """Create the case folders (case.yaml in each) and return them in sweep order."""
    dirs = []
    for case in sweep.cases:
        d = out / "cases" / case.id
        d.mkdir(parents=True, exist_ok=True)
        if not (d / CASE_FILE).exists():
            _write_text_atomic(d / CASE_FILE, f"# {sweep.name} case {case.index}: {case.label}\n"
                               + scene_to_yaml(case.scene))
        dirs.append(d)
    return dirs


def _invocations(out: Path) -> list[dict]:
    """The invocations that ran the sweep folder to its end before (its sweep.json's): when each
    started, its wall, the cases it ran and on how many workers. An interrupted invocation is not
    among them, so their walls add up to the sweep's wall only for a sweep never interrupted."""
    try:
        return list(json.loads((out / "sweep.json").read_text()).get("invocations") or [])
    except (OSError, ValueError, AttributeError):
        return []


def dataset_rows(case: Case, case_dir: Path, marker: dict | None) -> list[dict]:
    """The dataset rows of one case: one per filament."""
    status = marker["status"] if marker else "not run"
    analysis = None
    if status == "finished":
        try:
            analysis = json.loads((case_dir / "analysis.json").read_text())
        except (FileNotFoundError, json.JSONDecodeError):
            status = "failed"
    from ..analysis.run import offset_ratio

    rows = []
    gap = (analysis or {}).get("pair", {}).get("min_gap", "")
    for i, fil in enumerate(case.scene.filaments):
        G, mu = case.scene.flow.shear_rate, case.scene.fluid.mu
        a = analysis["filaments"][i] if analysis else {}
        rows.append({"case_id": case.id, "status": status, "filament": f"F{i + 1}", "L": fil.length,
                     "Kb": fil.bending, "G": G, "mu": mu, "phi": offset_ratio(mu, G, fil.length, fil.bending), "Ks": fil.stretching,
                     "orbit_class": a.get("orbit_class", ""), "tumbles": a.get("tumbles", {}).get("count", ""),
                     "peak_turning_deg": a.get("orbit", {}).get("evidence", {}).get("peak_turning_deg", ""),
                     "link_spread": a.get("point_noise", {}).get("link_spread", ""),
                     **arrangement(case.scene, i), "min_gap": gap if status == "finished" else ""})
    return rows


def arrangement(scene: Scene, i: int) -> dict:
    """Filament i's place in a two-filament scene, from the scene: D and offset (the other
    midpoint less this one's, along and across the flow, at t = 0), its own initial angle, and
    the other filament's L, Kb and angle. Empty for one filament or more than two."""
    fils = scene.filaments
    if len(fils) != 2:
        return {k: "" for k in dataset.ARRANGEMENT_COLUMNS}
    me, other = fils[i], fils[1 - i]
    return {"D": other.center[0] - me.center[0], "offset": other.center[1] - me.center[1], "angle": me.angle,
            "L_other": other.length, "Kb_other": other.bending, "angle_other": other.angle}


def kept_rows(out: Path) -> dict[str, list[dict]]:
    """The finished rows of the sweep folder's dataset.csv, by case id.

    A case whose folder has no marker but whose rows there are finished is not run again and
    keeps those rows: its folder was pruned or lost (run.h5 of a full-tier case is tens of MB),
    and the dataset is the record. Delete its rows to run it again.
    """
    path = out / dataset.DATASET_FILE
    if not path.exists():
        return {}
    by_case: dict[str, list[dict]] = {}
    for r in dataset.read_rows(path):
        if r.get("status") == "finished":
            by_case.setdefault(r["case_id"], []).append(r)
    return by_case


def foreign_cases(sweep: Sweep, out: Path) -> list[str]:
    """The ids of the finished cases in the folder's dataset.csv that ``sweep`` does not have.

    dataset.csv is rewritten from the sweep's own cases, so running another sweep into the folder
    (another grid, or another sweep file under the same name and tier) would drop their rows."""
    return sorted(set(kept_rows(out)) - {case.id for case in sweep.cases})


def write_outputs(sweep: Sweep, out: Path, dirs: list[Path]) -> dict:
    """dataset.csv and the sweep record from the case folders as they are now (and the kept rows
    of cases without a marker, see kept_rows)."""
    kept = kept_rows(out)
    rows, cases = [], []
    for case, d in zip(sweep.cases, dirs):
        marker = read_marker(d)
        if marker is None and case.id in kept:
            # rows kept from before the Ks and arrangement columns: the case's scene holds them
            rows.extend({**r, "Ks": r.get("Ks") or fil.stretching,
                         **{k: v for k, v in arrangement(case.scene, i).items() if not r.get(k)}}
                        for i, (r, fil) in enumerate(zip(kept[case.id], case.scene.filaments)))
            cases.append({"index": case.index, "id": case.id, "params": case.params, "status": "finished",
                          "wall_s": None, "message": "kept from dataset.csv (no marker in the case folder)"})
            continue
        rows.extend(dataset_rows(case, d, marker))
        cases.append({"index": case.index, "id": case.id, "params": case.params,
                      "status": marker["status"] if marker else "not run",
                      "wall_s": marker.get("wall_s") if marker else None,
                      "message": marker.get("message", "") if marker else ""})
    dataset.write_rows(out / dataset.DATASET_FILE, rows)
    dataset.update_archive(out, {c["id"]: d for c, d in zip(cases, dirs) if c["status"] == "finished"})
    counts = {s: sum(c["status"] == s for c in cases) for s in ("finished", "failed", "not run")}
    walls = [c["wall_s"] for c in cases if c["wall_s"] is not None]
    return {"name": sweep.name, "tier": sweep.tier, "grid_and_step": sweep.grid_and_step(),
            "filament_model": sweep.filament_model(), "cases": cases, "counts": counts,
            "case_wall_s_total": sum(walls), "case_wall_s_median": float(sorted(walls)[len(walls) // 2]) if walls else None}
