"""Sensitive outcomes and their ensembles.

A case's outcome is the orbit class and tumble count of each of its filaments. It is
*sensitive* when a screen changes it. A screen is the same cases run again under a change far
below the discretisation error: both initial angles 1e-3 deg off (paper_sweep.yaml's tier
``study_perturbed``), or half the time step (``study_dt2``). A single run of a sensitive case
is one draw from a distribution of outcomes. The ensemble, a sweep whose grid :func:`grid_yaml`
writes, runs each sensitive case again from :data:`MEMBERS` pairs of initial angles, the
unperturbed pair and pairs within :data:`NUDGE_DEG` of it. The study then reports per case and filament

* the class probabilities, p(c) = (members of class c) / (members);
* the tumble-count distribution;
* the majority class, which the ML stage trains on, with its probability as the
  ``class_probability`` column. A tie goes to the class first in
  :data:`tibm.analysis.orbits.CLASSES` (the physical order, the tie rule of the ML stage's KNN).

Cases are matched across sweeps by (L, G, Kb), rounded to 9 digits; within the ensemble, its
members are the rows of one (L, G, Kb) and filament.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

from ..analysis.orbits import CLASSES
from .data import rounded

MEMBERS = 9  # the unperturbed pair of initial angles and 8 nudged pairs (an odd count: fewer ties)
NUDGE_DEG = 1.0e-3  # the largest nudge of either initial angle, the perturbed screen's
NUDGE_SEED = 34  # numpy.random.default_rng seed of the committed members' nudges

Key = tuple[float, float, float]  # (L, G, Kb)


def case_key(row: dict) -> Key:
    return (rounded(row["L"]), rounded(row["G"]), rounded(row["Kb"]))


def outcomes(rows: list[dict]) -> dict[tuple[Key, str], tuple[str, int]]:
    """(case key, filament) -> (orbit class, tumble count) of the finished rows."""
    return {(case_key(r), r["filament"]): (r["orbit_class"], int(r["tumbles"]))
            for r in rows if r.get("status", "finished") == "finished"}


@dataclass(frozen=True)
class Change:
    """One filament's outcome in the sweep and under one screen."""

    screen: str
    filament: str
    before: tuple[str, int]
    after: tuple[str, int]


def sensitive_cases(rows: list[dict], screens: dict[str, list[dict]]) -> tuple[dict[Key, list[Change]], dict[str, int]]:
    """The cases whose class or tumble count changes under a screen: (case key -> the changes,
    screen name -> the cases it shares with the sweep). A case a screen lacks is not compared."""
    base = outcomes(rows)
    changed: dict[Key, list[Change]] = {}
    shared = {}
    for name, screen_rows in screens.items():
        other = outcomes(screen_rows)
        common = sorted(k for k in base if k in other)
        shared[name] = len({k[0] for k in common})
        for key, filament in common:
            if base[key, filament] != other[key, filament]:
                changed.setdefault(key, []).append(Change(name, filament, base[key, filament], other[key, filament]))
    return dict(sorted(changed.items())), shared


def peak_turning_shift(rows: list[dict], screen_rows: list[dict]) -> tuple[float, float] | None:
    """The largest and the median relative change of peak turning, |b' - b| / |b|, over the
    filaments of the cases both finished (matched by case key and filament; rows whose peak
    turning is zero or missing left out); None if there are none."""
    def peaks(rs):
        out = {}
        for r in rs:
            value = r.get("peak_turning_deg")
            if r.get("status", "finished") == "finished" and value not in (None, ""):
                out[case_key(r), r["filament"]] = float(value)
        return out

    a, b = peaks(rows), peaks(screen_rows)
    shifts = [abs(b[k] - a[k]) / abs(a[k]) for k in a if k in b and a[k] != 0 and np.isfinite(a[k] + b[k])]
    return (max(shifts), float(np.median(shifts))) if shifts else None


@dataclass(frozen=True)
class Ensemble:
    """One filament of one case over the ensemble's members."""

    key: Key
    filament: str
    classes: Counter
    tumbles: Counter

    @property
    def members(self) -> int:
        return sum(self.classes.values())

    @property
    def majority(self) -> str:
        return max(self.classes, key=lambda c: (self.classes[c], -CLASSES.index(c)))

    @property
    def probability(self) -> float:
        return self.classes[self.majority] / self.members

    def class_probabilities(self) -> dict[str, float]:
        return {c: self.classes[c] / self.members for c in CLASSES if self.classes[c]}


def ensembles(rows: list[dict]) -> dict[tuple[Key, str], Ensemble]:
    """The ensemble sweep's finished rows grouped by (case key, filament)."""
    grouped: dict[tuple[Key, str], list[dict]] = {}
    for r in rows:
        if r.get("status", "finished") == "finished":
            grouped.setdefault((case_key(r), r["filament"]), []).append(r)
    return {k: Ensemble(k[0], k[1], Counter(r["orbit_class"] for r in v), Counter(int(r["tumbles"]) for r in v))
            for k, v in sorted(grouped.items())}


def check_covered(sensitive: dict[Key, list[Change]], found: dict[tuple[Key, str], Ensemble], where: str) -> None:
    """Refuse an ensemble that lacks a sensitive case or has fewer than :data:`MEMBERS` members of one."""
    for key in sensitive:
        members = {f: e.members for (k, f), e in found.items() if k == key}
        if not members or min(members.values()) < MEMBERS:
            shown = "(" + ", ".join(f"{v:g}" for v in key) + ")"
            raise ValueError(f"--ensemble {where}: the sensitive case (L, G, Kb) = {shown} has "
                             f"{min(members.values()) if members else 0} finished member(s), {MEMBERS} are needed "
                             "(run the ensemble sweep whose grid the report's section \"Sensitive outcomes\" gives)")


def majority_labels(found: dict[tuple[Key, str], Ensemble]) -> dict[tuple[Key, str], tuple[str, float]]:
    """(case key, filament) -> (majority class, its probability): the ML stage's labels."""
    return {k: (e.majority, e.probability) for k, e in found.items()}


def member_angles(base_deg: float = -5.0, members: int = MEMBERS, nudge_deg: float = NUDGE_DEG,
                  seed: int = NUDGE_SEED) -> list[list[float]]:
    """The members' initial angle pairs (F1, F2) in degrees: the unperturbed pair first, then
    pairs whose two angles are nudged independently, uniform in [-nudge_deg, nudge_deg], rounded
    to 1e-7 deg (the values the ensemble sweep's grid lists)."""
    nudges = np.random.default_rng(seed).uniform(-nudge_deg, nudge_deg, size=(members - 1, 2))
    return [[base_deg, base_deg]] + [[round(base_deg + a, 7), round(base_deg + b, 7)] for a, b in nudges]


def _yaml_number(x: float) -> str:
    """A float as YAML reads it back as one (YAML 1.1 wants a dot in the mantissa: 1.0e-05)."""
    text = f"{x:.10g}"
    mantissa, e, exponent = text.partition("e")
    return f"{mantissa}.0e{exponent}" if e and "." not in mantissa else text


def grid_yaml(keys) -> str:
    """The ensemble sweep file's grid over the given cases and :func:`member_angles`."""
    cases = ", ".join("[" + ", ".join(map(_yaml_number, key)) + "]" for key in keys)
    angles = ", ".join("[" + ", ".join(map(_yaml_number, pair)) + "]" for pair in member_angles())
    return ("grid:\n"
            f"  filaments.*.length, flow.shear_rate, filaments.*.bending: [{cases}]\n"
            f"  filaments.0.angle, filaments.1.angle: [{angles}]\n")
