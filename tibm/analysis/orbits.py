"""Orbit class of a filament over a run: rigid, springy, c-shape, s-shape or complex.

No published algorithm exists (the paper and Stockie & Green 1998 classify by eye from the
exterior angle); in this rule every threshold is a named constant.
Shape measures per frame are those of :mod:`tibm.analysis.shape` (B total turning, Theta net
turning, lobes, self-approach).

1. Bending episodes: maximal runs of frames with B > RIGID_MAX_TURNING_DEG. None: **rigid**.
2. Each episode is judged at its frame of largest B:
   * B < SPRINGY_MAX_TURNING_DEG: springy;
   * 3 or more lobes: complex;
   * two lobes and |Theta| / B < S_MAX_NET_RATIO: s-shape;
   * |Theta| / B > C_MIN_NET_RATIO or one lobe: c-shape;
   * otherwise (two lobes of unequal size, a hook) s-shape if |Theta| / B < 1/2, else c-shape.
3. The run is **complex** if any of
   * an episode is complex (step 2);
   * it does not recover: B > NOT_RECOVERED_DEG at a frame where the filament lies within
     ALIGNED_DEG of the flow direction after a tumble that followed the first episode's start (a
     buckled filament that recovers is straight again by the time the extensional quadrant has
     turned it back along the flow), or the run ends in an
     episode that has lasted longer than MAX_EPISODE_STRAIN in units of strain G t (when the
     shear rate is given);
   * it comes near self-contact: self-approach < SELF_CONTACT anywhere.
   Otherwise its class is the most deformed of its episodes' classes, in the order
   rigid < springy < c-shape < s-shape < complex.

The evidence (peak bending, recovery, lobes, self-approach, the episodes) goes with the label.
Calibration (the runs, their peak bending and the classes they got): docs/analysis.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .shape import lobes, self_approach, turning_angles
from ..geometry import unwrapped_orientation, wrap_half_turn
from .tumbling import count_tumbles

CLASSES = ("rigid", "springy", "c-shape", "s-shape", "complex")  # in order of deformation

RIGID_MAX_TURNING_DEG = 10.0
SPRINGY_MAX_TURNING_DEG = 30.0
C_MIN_NET_RATIO = 0.8
S_MAX_NET_RATIO = 0.3
NOT_RECOVERED_DEG = 30.0
ALIGNED_DEG = 10.0
MAX_EPISODE_STRAIN = 40.0
SELF_CONTACT = 0.05


@dataclass
class Episode:
    """One run of bent frames (indices into the run's outputs; end is None if still bent)."""

    start_time: float
    end_time: float | None
    peak_time: float
    peak_turning_deg: float
    net_ratio: float
    lobes: int
    label: str

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass
class OrbitClass:
    """A filament's orbit class and the evidence for it."""

    label: str
    reason: str
    evidence: dict = field(default_factory=dict)
    episodes: list[Episode] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"label": self.label, "reason": self.reason, "evidence": self.evidence,
                "episodes": [e.to_dict() for e in self.episodes]}


def _episode_label(B_deg: float, ratio: float, n_lobes: int) -> str:
    if B_deg < SPRINGY_MAX_TURNING_DEG:
        return "springy"
    if n_lobes >= 3:
        return "complex"
    if n_lobes == 2 and ratio < S_MAX_NET_RATIO:
        return "s-shape"
    if ratio > C_MIN_NET_RATIO or n_lobes <= 1:
        return "c-shape"
    return "s-shape" if ratio < 0.5 else "c-shape"


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of each maximal run of True."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return list(zip(edges[::2], edges[1::2] - 1))


def classify(t, X, shear_rate: float | None = None, series: dict | None = None) -> OrbitClass:
    """Orbit class of a filament with points X (T, N, 2) at times t (T,); see the module docstring.

    ``shear_rate`` (G) enables the "bent for longer than MAX_EPISODE_STRAIN" test; ``series`` is
    X's :func:`tibm.analysis.run.filament_series` where it is already at hand (not recomputed).
    """
    t = np.asarray(t, dtype=np.float64)
    X = np.asarray(X, dtype=np.float64)
    if X.ndim != 3 or X.shape[0] != t.size:
        raise ValueError(f"X must have shape (T, N, 2) with T = len(t) = {t.size}; got {X.shape}")
    if series is None:
        b, approach, theta = turning_angles(X), self_approach(X), unwrapped_orientation(X)
    else:
        b, approach, theta = series["turning_rad"], series["self_approach"], np.radians(series["theta_deg"])
    B = np.degrees(np.abs(b).sum(axis=-1))
    net = np.degrees(b.sum(axis=-1))
    aligned = np.abs(np.degrees(wrap_half_turn(theta))) < ALIGNED_DEG

    episodes = []
    for i0, i1 in _runs(B > RIGID_MAX_TURNING_DEG):
        k = i0 + int(np.argmax(B[i0:i1 + 1]))
        ratio = abs(net[k]) / B[k]
        n_lobes = len(lobes(b[k]))
        episodes.append(Episode(float(t[i0]), None if i1 == t.size - 1 else float(t[i1]), float(t[k]),
                                float(B[k]), float(ratio), n_lobes, _episode_label(B[k], ratio, n_lobes)))

    evidence = {
        "peak_turning_deg": float(B.max()),
        "peak_time": float(t[int(np.argmax(B))]),
        "final_turning_deg": float(B[-1]),
        "max_lobes": int(max((e.lobes for e in episodes), default=0)),
        "min_self_approach": float(approach.min()),
        "episodes": len(episodes),
    }
    if not episodes:
        return OrbitClass("rigid", f"total turning stays below {RIGID_MAX_TURNING_DEG:g} deg", evidence)

    # aligned with the flow again after a tumble that came after bending began
    half_turns = count_tumbles(t, theta).times
    after = half_turns[half_turns > episodes[0].start_time]
    late_aligned = aligned & (t > after[0]) if after.size else np.zeros_like(aligned)
    unrecovered = late_aligned & (B > NOT_RECOVERED_DEG)
    evidence["max_turning_when_aligned_deg"] = float(B[late_aligned].max()) if late_aligned.any() else None
    last = episodes[-1]
    strain = None if shear_rate is None or last.end_time is not None else abs(shear_rate) * (t[-1] - last.start_time)
    evidence["final_episode_strain"] = strain
    evidence["recovered"] = bool(not unrecovered.any() and not (strain is not None and strain > MAX_EPISODE_STRAIN
                                                               and B[-1] > NOT_RECOVERED_DEG))

    worst = max(episodes, key=lambda e: CLASSES.index(e.label))
    if worst.label == "complex":
        return OrbitClass("complex", f"{worst.lobes} curvature lobes at t = {worst.peak_time:.3g}", evidence, episodes)
    if unrecovered.any():
        i = int(np.flatnonzero(unrecovered)[0])
        return OrbitClass("complex", f"still bent {B[i]:.0f} deg when aligned with the flow at t = {t[i]:.3g}",
                          evidence, episodes)
    if not evidence["recovered"]:
        return OrbitClass("complex", f"bent since t = {last.start_time:.3g} ({strain:.0f} strain) without recovering",
                          evidence, episodes)
    if approach.min() < SELF_CONTACT:
        i = int(np.argmin(approach))
        return OrbitClass("complex", f"near self-contact ({approach[i]:.3f} L) at t = {t[i]:.3g}", evidence, episodes)
    return OrbitClass(worst.label, f"episode at t = {worst.peak_time:.3g}: peak turning {worst.peak_turning_deg:.0f} deg, "
                      f"{worst.lobes} lobe(s), |net|/total = {worst.net_ratio:.2f}", evidence, episodes)
