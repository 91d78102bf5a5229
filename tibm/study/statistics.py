"""The study's statistics: Jeffery aspect ratios, buckling times, the paper's numbers, and the
counts and tests the report quotes. Plain numbers in, plain numbers out."""

from __future__ import annotations

import numpy as np

from ..analysis.orbits import SPRINGY_MAX_TURNING_DEG
from ..analysis.tumbling import JEFFERY_MAX_ASPECT_RATIO


# the paper's rotation counts over t = 2 (Figs. 9-12, F1): (L, G, Kb) -> count
PAPER_ROTATIONS = {(0.1, 32, 0.05): 4, (0.2, 32, 0.05): 2, (0.3, 32, 0.05): 1,
                   (0.1, 32, 0.025): 4, (0.1, 16, 0.025): 2, (0.1, 8, 0.025): 1}


PAPER_SPAN = 2.0


# the paper's energy bands of F1 at L = 0.3 (Fig. 13; Kb = 0.01 in our figure): G -> bands
PAPER_BANDS = {8: 2, 16: 6, 32: 14}


# the paper's Fig. 2 cases: (L, G, Kb) -> its class
PAPER_FIG2 = {(0.3, 8, 0.5): "rigid", (0.3, 16, 0.5): "springy", (0.3, 16, 0.01): "c-shape / s-shape / complex"}


# linear stability of a straight inextensible line held at -45 deg in unbounded 2-D Stokes shear:
# the first (C) mode is unstable above phi = 10.6, the second (S) above 46.8 (docs/analysis.md, "Buckling onset, the linear estimate")
LINEAR_PHI_C, LINEAR_PHI_S = 10.6, 46.8


BUCKLED = ("c-shape", "s-shape", "complex")


def jeffery_aspect_ratio(shear_rate: float, half_turns: float, span: float) -> float:
    """The Jeffery aspect ratio r_e >= 1 whose orbit makes ``half_turns`` half turns in ``span``
    (half period pi (r + 1/r) / G); nan where no Jeffery orbit is that fast (r + 1/r < 2)."""
    q = abs(shear_rate) * span / (np.pi * half_turns)  # r + 1/r
    return float((q + np.sqrt(q * q - 4.0)) / 2.0) if q >= 2.0 else float("nan")


def buckling_time(t: np.ndarray, total_turning_deg: np.ndarray) -> float:
    """The first output at which the filament is bent past the springy limit (total turning
    above SPRINGY_MAX_TURNING_DEG: a C, S or complex shape has begun); nan if it never is."""
    k = np.flatnonzero(np.asarray(total_turning_deg) > SPRINGY_MAX_TURNING_DEG)
    return float(t[k[0]]) if k.size else float("nan")


def differs(v: dict) -> bool:
    return v["F1"]["orbit_class"] != v["F2"]["orbit_class"] or str(v["F1"]["tumbles"]) != str(v["F2"]["tumbles"])


def block_test(k: int, m: int, rest_k: int, rest_m: int) -> float:
    """Does a block of cases stand out? Fisher's exact test on the 2 x 2 table (block / elsewhere
    x changed / not), two-sided: exact at these counts, where a chi-squared test is not. The p-value."""
    from scipy.stats import fisher_exact

    return float(fisher_exact([[k, m - k], [rest_k, rest_m - rest_k]]).pvalue)


NEAR_RIGID = ("rigid", "springy")
CONTINUOUS = ("first_tumble", "half_period", "aspect_ratio", "buckling")


def continuous_measures(entry, name: str, orbit_class: str) -> dict[str, float]:
    """The measures beside the counts, of filament ``name`` in a series.h5 entry (nan where a
    measure does not apply):

    * ``first_tumble``: the time of the first tumble (the first passage through the vertical);
    * ``half_period``: the time of a half turn. For a rigid or springy orbit the Jeffery fit's
      pi (r_e + 1/r_e) / G (:func:`tibm.analysis.jeffery_fit`), which one tumble already fixes,
      so that a rotation slowed by a neighbour shows even where the count over the run does not
      change, unless the fit sits at its bound (a material line's orbit: one tumble, then
      alignment, no period); otherwise the mean time between tumbles (two or more);
    * ``aspect_ratio``: the fitted Jeffery r_e of a rigid or springy orbit (at most
      JEFFERY_MAX_ASPECT_RATIO);
    * ``buckling``: the first output bent past the springy limit (:func:`buckling_time`).
    """
    t, series, analysis = entry
    j = next((i for i, f in enumerate(analysis["filaments"]) if f["name"] == name), 0)
    a = analysis["filaments"][j]
    times = a["tumbles"]["times"]
    jeffery = a.get("jeffery") or {}
    near_rigid = orbit_class in NEAR_RIGID and bool(jeffery)
    periodic = near_rigid and jeffery["aspect_ratio"] < 0.99 * JEFFERY_MAX_ASPECT_RATIO
    half = jeffery["half_period"] if periodic else a["tumbles"].get("mean_period")
    nan = float("nan")
    return {"first_tumble": float(times[0]) if times else nan,
            "half_period": float(half) if half is not None else nan,
            "aspect_ratio": float(jeffery["aspect_ratio"]) if near_rigid else nan,
            "buckling": buckling_time(t, series[j]["total_turning_deg"])}


def median_or_nan(values) -> float:
    v = [x for x in values if np.isfinite(x)]
    return float(np.median(v)) if v else float("nan")
