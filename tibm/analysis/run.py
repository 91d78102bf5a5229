"""analysis.json for a saved run: per filament phi, orbit class, tumbles, Jeffery fit, spectra;
with two or more filaments the least gap between them (:mod:`tibm.analysis.pair`).

``analyze_run(run)`` takes a :class:`tibm.io.Run` (``tibm.load_run(DIR)``) and returns the
analysis.json content; ``analyze_filament`` does the same for bare arrays (t, X) and the
parameters. Filaments are named F1, F2, ... in the scene's order (the paper's F1 is the left one,
as in the shipped scenes).
"""

from __future__ import annotations

import math

import numpy as np

from .orbits import classify
from .pair import pair_summary
from .shape import shape_series
from .spectra import spectral_summary
from ..grid import Grid
from ..geometry import inclination_deg
from .tumbling import count_tumbles, jeffery_fit, time_at_angle

ANALYSIS_FILE = "analysis.json"
JEFFERY_CLASSES = ("rigid", "springy")  # the Jeffery fit is made for near-rigid filaments only


def offset_ratio(mu: float, shear_rate: float, length: float, bending: float) -> float:
    """phi = mu G L^3 / Kb, the paper's flow-filament offset ratio (Eq. 24); inf for Kb = 0."""
    return math.inf if bending == 0 else mu * abs(shear_rate) * length**3 / bending


def filament_series(t, X) -> dict[str, np.ndarray]:
    """Every per-output series of one filament: the shape measures (theta unwrapped in time) and
    alpha."""
    series = shape_series(X)
    theta = np.unwrap(2 * np.radians(series["theta_deg"])) / 2  # a line is defined mod pi
    series["theta_deg"] = np.degrees(theta)
    series["alpha_deg"] = inclination_deg(theta)
    return series


def analyze_filament(t, X, *, shear_rate: float, mu: float | None = None, length: float | None = None,
                     bending: float | None = None, series: dict | None = None) -> dict:
    """The analysis of one filament (X (T, N, 2) at times t) as a JSON-ready dict."""
    t = np.asarray(t, dtype=np.float64)
    X = np.asarray(X, dtype=np.float64)
    s = series if series is not None else filament_series(t, X)
    orbit = classify(t, X, shear_rate, series=s)
    tumbles = count_tumbles(t, np.radians(s["theta_deg"]))
    out = {
        "orbit_class": orbit.label,
        "orbit": orbit.to_dict(),
        "tumbles": tumbles.to_dict(),
        "jeffery": None,
        "spectrum": spectral_summary(t, s["end_to_end"]),
        "time_at_angle": time_at_angle(t, s["alpha_deg"]),
        "final_theta_deg": float(s["theta_deg"][-1]),
        # the largest point noise over the run (tibm.analysis.shape): a check on the discretisation
        "point_noise": {"link_spread": float(np.max(s["link_spread"])),
                        "point_curvature": float(np.max(s["point_curvature"]))},
    }
    if mu is not None and length is not None and bending is not None:
        out = {"phi": offset_ratio(mu, shear_rate, length, bending), "length": length, "bending": bending,
               "shear_rate": shear_rate, "mu": mu, **out}
    if orbit.label in JEFFERY_CLASSES and shear_rate:
        fit = jeffery_fit(t, np.radians(s["theta_deg"]), shear_rate)
        fit["measured_mean_half_period"] = out["tumbles"]["mean_period"]
        fit["measured_tumble_times"] = out["tumbles"]["times"]
        out["jeffery"] = fit
    return out


def filament_points(run, i: int) -> np.ndarray:
    """Filament i's points (T, N_i, 2) from a run, without the NaN padding of shorter filaments."""
    X = run.points[:, i]
    return X[:, ~np.isnan(X[0, :, 0])]


def run_series(run) -> list[dict]:
    """:func:`filament_series` of every filament of a run."""
    return [filament_series(run.time, filament_points(run, i)) for i in range(run.points.shape[1])]


def analyze_run(run, series: list[dict] | None = None) -> dict:
    """analysis.json content for a :class:`tibm.io.Run` with filaments (``series``: its
    :func:`run_series`, if already computed)."""
    if run.points is None or run.points.shape[1] == 0:
        raise ValueError(f"{run.path}: the run has no filaments to analyse")
    scene = run.scene
    G, mu = scene.flow.shear_rate, scene.fluid.mu
    series = series if series is not None else run_series(run)
    filaments = []
    for i, fil in enumerate(scene.filaments):
        a = analyze_filament(run.time, filament_points(run, i), shear_rate=G, mu=mu, length=fil.length,
                             bending=fil.bending, series=series[i])
        filaments.append({"name": f"F{i + 1}", "key": f"filaments.{i}", **a})
    out = {
        "run": str(run.path),
        "scene": scene.name,
        "status": run.summary.get("status"),
        "t_end": float(run.time[-1]),
        "outputs": int(run.time.size),
        "filaments": filaments,
    }
    if len(scene.filaments) >= 2:  # the gap between the filaments over the run
        grid = Grid.from_scene(scene)
        contact = scene.ib.width if scene.ib.delta == "gaussian" else None  # the envelopes' +-2 sigma bands touch
        out["pair"] = pair_summary(run.time, run.points, grid.lx, grid.h, [f.length for f in scene.filaments],  # x periodic
                                   contact=contact)
    return out
