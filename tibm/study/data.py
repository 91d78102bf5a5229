"""The study's data: a sweep folder's rows and series, read, matched and looked up.

Everything here reads the sweep folder's dataset.csv and series.h5 (:mod:`tibm.analysis.dataset`)
and returns plain rows and dicts; nothing here computes a statistic, draws or writes markdown.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..analysis import dataset
from ..geometry import bending_length
from .statistics import CONTINUOUS, continuous_measures


def read_rows(sweep_dir: Path) -> list[dict]:
    path = sweep_dir / dataset.DATASET_FILE
    if not path.exists():
        raise ValueError(f"{sweep_dir}: no dataset.csv (run python -m tibm sweep first)")
    return dataset.read_rows(path, numeric=("L", "Kb", "G", "phi"))


def sweep_tier(sweep_dir: Path) -> tuple[str | None, dict]:
    """The tier the sweep folder was run at and its cases' settings: grid sizes, time steps and
    filament model (its sweep.json, Sweep.grid_and_step and Sweep.filament_model); None and {}
    where that is not recorded (a sweep recorded before the filament model: its grid and step)."""
    try:
        record = json.loads((sweep_dir / "sweep.json").read_text())
        return record.get("tier"), {**(record.get("grid_and_step") or {}), **(record.get("filament_model") or {})}
    except (OSError, ValueError, AttributeError, TypeError):
        return None, {}


def beam_width(sweep_dir: Path) -> float | None:
    """The filament width of a sweep whose cases all run one filament of physical width (the
    Gaussian kernel: the bending length must exceed it for the beam model to hold); None for
    a grid-tied kernel, several widths, or a sweep.json that does not record it."""
    _, recorded = sweep_tier(sweep_dir)
    widths = recorded.get("ib.width") or []
    return float(widths[0]) if recorded.get("ib.delta") == ["gaussian"] and len(widths) == 1 and widths[0] else None


def check_same_tier(sweep_dir: Path, alone: Path) -> None:
    """Refuse an isolation sweep run on another grid, time step or filament model than the sweep
    (by what both sweep.json record, else by the tier's name)."""
    (tier, settings), (alone_tier, alone_settings) = sweep_tier(sweep_dir), sweep_tier(alone)
    differ = {k: (settings[k], alone_settings[k]) for k in settings.keys() & alone_settings.keys()
              if settings[k] != alone_settings[k]}
    if differ:
        raise ValueError(f"--alone {alone}: " + "; ".join(f"its {k} is {b} and this sweep's {a}" for k, (a, b) in differ.items())
                         + "; the neighbour's effect compares runs on the same grid, time step and filament model (run "
                         "the isolation sweep with those)")
    if not (settings and alone_settings) and None not in (tier, alone_tier) and tier != alone_tier:
        raise ValueError(f"--alone {alone}: its tier is {alone_tier!r} and this sweep's {tier!r}; the neighbour's "
                         "effect compares runs on the same grid and time step (run the isolation sweep at that tier)")


def case_id(rows, L, G, Kb):
    for r in rows:
        if np.isclose(r["L"], L) and np.isclose(r["G"], G) and np.isclose(r["Kb"], Kb) and r["status"] == "finished":
            return r["case_id"]
    return None


def read_sweep_archive(sweep_dir: Path, finished: list[dict]) -> dict:
    """The sweep's series.h5, written first from the case folders if it is missing."""

    path = sweep_dir / dataset.ARCHIVE_FILE
    if not path.exists() and (sweep_dir / "cases").is_dir():
        dataset.update_archive(sweep_dir, {r["case_id"]: sweep_dir / "cases" / r["case_id"] for r in finished})
    return dataset.read_archive(path)


def first_of_class(rows, L, G, label):
    """Kb of the stiffest case at (L, G) whose F1 has ``label``."""
    kbs = sorted((r["Kb"] for r in rows if r["filament"] == "F1" and np.isclose(r["L"], L) and np.isclose(r["G"], G)
                  and r["orbit_class"] == label), reverse=True)
    return kbs[0] if kbs else None


PEAK_TURNING_RTOL, PEAK_TURNING_ATOL_DEG = 0.02, 0.5  # "identical" filaments (identical_filaments)


def identical_filaments(finished: list[dict]) -> bool:
    """True if every case has more than one filament and all its filaments have the same class
    and tumble count and a peak turning within PEAK_TURNING_RTOL (or PEAK_TURNING_ATOL_DEG): a
    symmetric set-up, where one filament stands for all. (The implicit coupling's iteration stops
    at a tolerance, not at round-off, so the images differ a little, most in chaotic orbits.)"""
    by_case: dict[str, list[dict]] = {}
    for r in finished:
        by_case.setdefault(r["case_id"], []).append(r)

    def turning_close(a, b):
        try:
            return bool(np.isclose(float(a), float(b), rtol=PEAK_TURNING_RTOL, atol=PEAK_TURNING_ATOL_DEG))
        except ValueError:
            return a == b

    def agree(a, b):
        return (a["orbit_class"] == b["orbit_class"] and str(a["tumbles"]) == str(b["tumbles"])
                and turning_close(a.get("peak_turning_deg", ""), b.get("peak_turning_deg", "")))

    return bool(by_case) and all(len(v) > 1 and all(agree(v[0], r) for r in v[1:]) for v in by_case.values())


PAPER_SWEEP = "paper_sweep.yaml"  # the paper's parametric study, among the shipped scenes


@functools.lru_cache(maxsize=1)  # read once: every section of a report asks
def paper_cases() -> tuple[dict[str, list[float]], float]:
    """The paper study's grid of L, G and Kb and the time its runs span, read from the shipped
    sweep file and its base scene (the one place they are written)."""
    import yaml

    from ..api import scenes_dir

    sweep = yaml.safe_load((scenes_dir() / PAPER_SWEEP).read_text())
    base = yaml.safe_load((scenes_dir() / sweep["base"]).read_text())
    g = sweep["grid"]
    grid = {"L": g["filaments.*.length"], "G": g["flow.shear_rate"], "Kb": g["filaments.*.bending"]}
    return {k: [float(v) for v in vs] for k, vs in grid.items()}, float(base["time"]["t_end"])


@dataclass
class Study:
    """A sweep folder read for the report: its rows, the finished ones, their series, which
    filaments the report shows and how it names them (one, "F1 = F2", where they are images
    of each other), and the isolation sweep's finished rows and series (``--alone``)."""

    sweep_dir: Path
    rows: list[dict]
    finished: list[dict]
    archive: dict
    filaments: list[str]
    symmetric: bool
    shown: list[str]
    name: dict
    alone_dir: Path | None = None
    alone_rows: list[dict] | None = None
    alone_archive: dict | None = None
    screens: dict[str, list[dict]] = field(default_factory=dict)  # screen folder -> its finished rows
    screen_settings: dict[str, str] = field(default_factory=dict)  # screen folder -> its tier, grid and dt
    ensemble_dir: Path | None = None
    ensemble_rows: list[dict] | None = None
    width: float | None = None  # the filament's width, where its sweep.json records one (beam_width)
    uncertainty: dict | None = None  # the grid uncertainty by class (uncertainty.sweep_uncertainty, --grids),
    # set by the report

    @property
    def outside_beam(self) -> set[tuple]:
        """(L, G, Kb) of the finished cases whose bending length is below the filament's width:
        outside the beam model (no claim is drawn from them); empty without a recorded width."""
        return outside_beam(((r["L"], r["G"], r["Kb"], float(r["mu"])) for r in self.finished), self.width)

    @property
    def n_cases(self) -> int:
        return len({r["case_id"] for r in self.rows})

    @property
    def t_end(self) -> float | None:
        """The longest run's last output time among the archived cases (None without series)."""
        ends = [float(entry[0][-1]) for entry in self.archive.values() if len(entry[0])]
        return max(ends) if ends else None

    @property
    def paper(self) -> bool:
        """Whether this is a sweep of the paper's cases: every finished case's (L, G, Kb) on the
        paper's grid and the runs as long as the paper's (:func:`paper_cases`). Only then does
        the report compare with the paper's figures and claims."""
        def on(value, values):
            return any(np.isclose(value, v) for v in values)

        grid, paper_t_end = paper_cases()
        t_end = self.t_end
        return (bool(self.finished) and t_end is not None and t_end >= paper_t_end * (1 - 1e-9)
                and all(on(r[k], grid[k]) for r in self.finished for k in ("L", "G", "Kb")))

    @property
    def n_finished(self) -> int:
        return len({r["case_id"] for r in self.finished})


def outside_beam(cases, width: float | None) -> set[tuple]:
    """(L, G, Kb) of the cases ((L, G, Kb, mu) each) whose bending length (Kb / mu G)^(1/3) is
    below ``width``: outside the beam model; none without a width."""
    if width is None:
        return set()
    return {(L, G, Kb) for L, G, Kb, mu in cases if bending_length(Kb, mu, G) < width}


def settings(sweep_dir: Path) -> str:
    """"tier T, NXxNY, dt DT" as the sweep folder's sweep.json records them."""
    tier, grid = sweep_tier(sweep_dir)
    parts = [f"tier {tier}"] if tier else []
    if grid.get("domain.nx") and grid.get("domain.ny"):
        parts.append(", ".join(f"{nx}x{ny}" for nx, ny in zip(grid["domain.nx"], grid["domain.ny"])))
    if grid.get("time.dt"):
        parts.append("dt " + ", ".join(f"{dt:g}" for dt in grid["time.dt"]))
    return ", ".join(parts) or "settings not recorded"


def read_study(sweep_dir: Path, alone: Path | None = None, progress=lambda msg: None, screens=(),
               ensemble: Path | None = None) -> Study:
    """The sweep folder (and the isolation sweep's, the screens' and the ensemble's, read first: a
    wrong folder is said before anything is drawn)."""
    rows = read_rows(sweep_dir)
    alone_rows = [r for r in read_rows(Path(alone)) if r["status"] == "finished"] if alone is not None else None
    if alone is not None:
        check_same_tier(sweep_dir, Path(alone))
    if ensemble is not None and not screens:
        raise ValueError(f"--ensemble {ensemble}: give the screens that find the sensitive cases too (--screen)")
    screen_rows = {Path(d).as_posix(): [r for r in read_rows(Path(d)) if r["status"] == "finished"] for d in screens}
    ensemble_rows = [r for r in read_rows(Path(ensemble)) if r["status"] == "finished"] if ensemble is not None else None
    finished = [r for r in rows if r["status"] == "finished"]
    progress(f"{sweep_dir}: reading dataset.csv and series.h5")
    archive = read_sweep_archive(sweep_dir, finished)
    fils = sorted({r["filament"] for r in finished})
    symmetric = identical_filaments(finished)
    shown = fils[:1] if symmetric else fils
    name = {f: (" = ".join(fils) if symmetric else f) for f in shown}
    alone_archive = read_sweep_archive(Path(alone), alone_rows) if alone is not None else None
    return Study(sweep_dir, rows, finished, archive, fils, symmetric, shown, name,
                 None if alone is None else Path(alone), alone_rows, alone_archive,
                 screen_rows, {d: settings(Path(d)) for d in screen_rows},
                 None if ensemble is None else Path(ensemble), ensemble_rows, beam_width(sweep_dir))


def neighbour_pairs(finished: list[dict], archive: dict, alone: list[dict], alone_archive: dict,
                    filament: str = "F1") -> list[dict]:
    """Per (L, G, Kb) in both sweeps: ``filament`` beside its neighbour against the same filament
    alone (the isolation sweep's F1): classes, tumbles, peak turning and the continuous measures
    (:func:`tibm.study.statistics.continuous_measures`: first tumble, half period, r_e, buckling)."""
    alone_by = {(r["L"], r["G"], r["Kb"]): r for r in alone if r["filament"] == "F1" and r["status"] == "finished"}
    out = []
    for r in finished:
        if r["filament"] != filament:
            continue
        key = next((k for k in alone_by if np.allclose(k, (r["L"], r["G"], r["Kb"]))), None)
        if key is None:
            continue
        a = alone_by[key]
        item = {"L": r["L"], "G": r["G"], "Kb": r["Kb"], "phi": r["phi"],
                "class_pair": r["orbit_class"], "class_alone": a["orbit_class"],
                "tumbles_pair": str(r["tumbles"]), "tumbles_alone": str(a["tumbles"]),
                "peak_pair": number(r.get("peak_turning_deg")), "peak_alone": number(a.get("peak_turning_deg"))}
        for side, row, entry, name in (("pair", r, archive.get(r["case_id"]), filament),
                                       ("alone", a, alone_archive.get(a["case_id"]), "F1")):
            measures = (continuous_measures(entry, name, row["orbit_class"]) if entry is not None
                        else dict.fromkeys(CONTINUOUS, float("nan")))
            item.update({f"{k}_{side}": v for k, v in measures.items()})
        out.append(item)
    return out


def number(text) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")


def rounded(value) -> float:
    return round(float(value), 9)


def measures_by_case(study: "Study", filament: str) -> dict[tuple, dict]:
    """(L, G, Kb) -> the continuous measures of ``filament`` (statistics.continuous_measures), its
    class and phi, for the finished cases with series in series.h5."""
    out = {}
    for r in study.finished:
        entry = study.archive.get(r["case_id"])
        if r["filament"] == filament and entry is not None:
            out[(r["L"], r["G"], r["Kb"])] = {"class": r["orbit_class"], "phi": r["phi"],
                                              **continuous_measures(entry, filament, r["orbit_class"])}
    return out
