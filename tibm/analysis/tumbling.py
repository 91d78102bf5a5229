"""Orientation in time: unwrapping, the paper's inclination angle, tumbles and Jeffery's orbit.

* theta(t): the principal-axis angle (``shape.orientation``) unwrapped in time mod pi, so that
  one tumble (a pi rotation of the line) changes it by pi. Output times must be close enough that
  the filament turns less than pi/2 between them (at most G dt_out for a rigid rod).
* alpha = 90 deg - |theta wrapped to (-90, 90]|, the inclination from the vertical in [0, 90] deg:
  0 when the filament stands across the flow, 90 when it lies along it (the paper's tumbling angle,
  Figs. 7-12).
* A half turn ("tumble") is counted each time theta passes the vertical (theta = pi/2 mod pi) in
  the sense the filament turns over the run (clockwise for G > 0), and counts once theta is
  TUMBLE_MARGIN_DEG past it: a filament wobbling about the vertical does not tumble twice. Its
  time is the last crossing before it counted. A straight filament in a Jeffery orbit tumbles
  twice per period.
* The unwrapping needs theta to turn less than pi/2 between outputs: a turn of 90 + x deg reads
  as one of 90 - x deg the other way, and the count is then wrong. A straight filament turns at
  most G dt_out between outputs, but a coiled one (R/L small, its gyration tensor near
  isotropic) swings its principal axis much faster. ``max_output_turn_deg`` is the largest turn
  between consecutive outputs; above OUTPUT_TURN_LIMIT_DEG the count is not vouched for
  (:func:`output_turn_warnings`): a smaller output interval resolves a fast swing, while a jump
  that stays at any interval is a coil whose gyration tensor passes through isotropy, where the
  principal axis is undefined.
* Jeffery (1922), Eq. (1) of the paper, for a rigid body of aspect ratio r_e in u = (G y, 0):
      tan theta = tan(psi_0 - G r_e t / (r_e^2 + 1)) / r_e,   half period T/2 = pi (r_e + 1/r_e) / G;
  ``jeffery_fit`` fits r_e and theta_0 by least squares on sin(theta_model - theta).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..geometry import unwrapped_orientation
from ..analytic import jeffery_angle

TUMBLE_MARGIN_DEG = 10.0  # a crossing of the vertical counts once theta is this far past it
# two thirds of the unwrapping's 90 deg: a swing this fast between two outputs may be faster still
# between others (a sampled turn cannot show more than 90 deg)
OUTPUT_TURN_LIMIT_DEG = 60.0


@dataclass
class Tumbles:
    """Half turns of a filament: how many, when (passing the vertical) and the times between."""

    count: int
    times: np.ndarray
    periods: np.ndarray
    sense: int  # -1 clockwise, +1 counter-clockwise, 0 no net rotation
    max_output_turn_deg: float  # the largest |theta change| between consecutive outputs

    def to_dict(self) -> dict:
        return {"count": self.count, "times": self.times.tolist(), "periods": self.periods.tolist(),
                "mean_period": float(self.periods.mean()) if self.periods.size else None,
                "sense": {-1: "clockwise", 1: "counter-clockwise", 0: "none"}[self.sense],
                "max_output_turn_deg": self.max_output_turn_deg}


def count_tumbles(t, theta, margin_deg: float = TUMBLE_MARGIN_DEG) -> Tumbles:
    """Half turns of the unwrapped orientation theta(t) (radians); see the module docstring."""
    t = np.asarray(t, dtype=np.float64)
    theta = np.asarray(theta, dtype=np.float64)
    if t.shape != theta.shape or t.ndim != 1:
        raise ValueError(f"t and theta must be 1-D and alike; got {t.shape} and {theta.shape}")
    net = theta[-1] - theta[0] if theta.size else 0.0
    sense = int(np.sign(net)) if abs(net) > np.radians(margin_deg) else 0
    times: list[float] = []
    if sense:
        psi = sense * theta  # increasing on the whole
        margin = np.radians(margin_deg)
        level = np.pi / 2 + np.pi * (np.floor((psi[0] - np.pi / 2) / np.pi) + 1)
        pending = None
        for i in range(1, psi.size):
            if psi[i - 1] < level <= psi[i]:
                pending = t[i - 1] + (level - psi[i - 1]) / (psi[i] - psi[i - 1]) * (t[i] - t[i - 1])
            if pending is not None and psi[i] < level - margin:
                pending = None
            if pending is not None and psi[i] >= level + margin:
                times.append(float(pending))
                pending = None
                level += np.pi
    times_a = np.array(times)
    turn = float(np.degrees(np.abs(np.diff(theta)).max())) if theta.size > 1 else 0.0
    return Tumbles(len(times), times_a, np.diff(times_a), sense, turn)


def output_turn_warnings(analysis: dict) -> list[str]:
    """One line per filament of an analysis.json whose orientation turns more than
    OUTPUT_TURN_LIMIT_DEG between outputs: its tumble count is not vouched for."""
    lines = []
    for f in analysis["filaments"]:
        turn = f["tumbles"]["max_output_turn_deg"]
        if turn > OUTPUT_TURN_LIMIT_DEG:
            lines.append(f"{f['name']}: the orientation turns up to {turn:.0f} deg between outputs (above "
                         f"{OUTPUT_TURN_LIMIT_DEG:.0f}; the tumble count needs under 90): its count of "
                         f"{f['tumbles']['count']} is not vouched for. A smaller output.interval resolves a "
                         "fast swing; a jump that stays is a coil with no orientation at that moment "
                         "(its gyration tensor near isotropic)")
    return lines


def tumbles(t, X) -> Tumbles:
    """Half turns of a filament whose points are X (T, N, 2) at times t (T,)."""
    return count_tumbles(t, unwrapped_orientation(X))


JEFFERY_MAX_ASPECT_RATIO = 1000.0  # the fit's bound: a fit there is a material line's orbit (one tumble, no period)


def jeffery_fit(t, theta, shear_rate: float) -> dict:
    """Fit Jeffery's orbit (aspect ratio r_e, initial angle) to theta(t) (radians) in shear G.

    Returns r_e, the predicted half period pi (r_e + 1/r_e) / |G|, the tumble times of the
    fitted orbit (to compare with the measured ones) and the rms misfit (degrees).
    """
    t = np.asarray(t, dtype=np.float64)
    theta = np.asarray(theta, dtype=np.float64)
    gt = shear_rate * (t - t[0])

    def residual(p):  # sin of the angle difference: smooth, and a line is the same after pi
        return np.sin(jeffery_angle(gt, p[1], np.exp(p[0])) - theta)

    # a coarse scan over r_e first: the misfit has a local minimum at every wrong tumble count
    grid = np.log(np.geomspace(1.01, 500.0, 120))
    start = min(grid, key=lambda g: np.sum(residual((g, theta[0])) ** 2))
    best = least_squares(residual, (start, theta[0]),
                         bounds=([np.log(1.0001), theta[0] - np.pi / 2],
                                 [np.log(JEFFERY_MAX_ASPECT_RATIO), theta[0] + np.pi / 2]))
    re = float(np.exp(best.x[0]))
    fine = np.linspace(t[0], t[-1], 20 * t.size)
    model = np.unwrap(2 * jeffery_angle(shear_rate * (fine - t[0]), best.x[1], re)) / 2
    return {"aspect_ratio": re, "theta0_deg": float(np.degrees(best.x[1])),
            "predicted_tumble_times": count_tumbles(fine, model).times.tolist(),
            "half_period": float(np.pi * (re + 1 / re) / abs(shear_rate)),
            "rms_deg": float(np.degrees(np.sqrt(np.mean(np.arcsin(np.clip(best.fun, -1, 1)) ** 2))))}


def time_at_angle(t, alpha_deg, bins: int = 18) -> dict:
    """Share of the run's time spent at each inclination alpha (Figs. 7-8): bins over [0, 90] deg,
    each sample weighted by the time it stands for; the probabilities sum to 1."""
    t = np.asarray(t, dtype=np.float64)
    weights = np.gradient(t) if t.size > 1 else np.ones_like(t)
    hist, edges = np.histogram(np.asarray(alpha_deg), bins=bins, range=(0.0, 90.0), weights=weights)
    return {"bin_edges_deg": edges.tolist(), "probability": (hist / hist.sum()).tolist()}
