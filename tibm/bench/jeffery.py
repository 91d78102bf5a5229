"""Section ``jeffery``: the filament with a cross-section against the
bodies it claims to be (section ``jeffery``: tables a-c), and the paper channel's tumbling on it
(section ``tumbling``: table d and the paper's counts). The two are independent and may run as
two processes writing the same OUT (each keeps the other's section).

The tables (docs/validation.md, "The filament's cross-section"):

a. Negative control: a rigid straight line of force-only points turns as a material line,
   1 - B = 0 (Bretherton's constant B; tibm.rigid, two orientations), grid-free and on the
   grid, at L / w = 5, 10 and 25; with rotlets beside it.
b. Resolved ellipses (aspect ratio 5 and 10, boundary markers 2 h apart, Peskin's kernel, in
   steady Stokes shear in a square channel 10 lengths high): the half period against Jeffery's
   pi (r + 1/r) / G on grids of 8, 16 (and 32) cells across the ellipse, the observed order
   and the Richardson limit; the angle's largest departure from Jeffery's over a half turn.
c. The rigid filament with a cross-section (L / w = 5, 10, 15, 25; the Gaussian envelope
   sigma = w / 4; points 1.5 sigma apart) on three grids (sigma = 1, 1.5 and 2 cells) in a
   channel 10 body lengths high, beside the grid-free line of the same envelope and points
   and the resolved stadium of straight length L and width w (the points within w / 2 of the
   filament's centre line: total length L + w) at 8 and 16 (and 32) cells across, with its
   Richardson limit at the order measured on the finest three; r_e against L / w.

(a)-(c) are quasi-steady (tibm.rigid: the orbit from Omega at 16 orientations)."""

from __future__ import annotations

import math
import time

from .section import Section
from .tables import table


CHANNEL_LENGTHS = 10.0  # channel height (and length) in body lengths
ORIENTATIONS = 16
MARKER_SPACING = 2.0  # resolved bodies: markers 2 h apart along the boundary
NEGATIVE_WIDTHS = (5.0, 10.0, 25.0)  # L / w
ELLIPSES = {5.0: (8, 16, 32), 10.0: (8, 16)}  # aspect ratio: cells across the minor axis
FILAMENT_WIDTHS = (5.0, 10.0, 15.0, 25.0)  # L / w
FILAMENT_GRIDS = (1.0, 1.5, 2.0)  # cells per sigma
STADIUM_GRIDS = {5.0: (8, 16, 32), 10.0: (8, 16), 15.0: (8, 16), 25.0: (8,)}  # cells across w
# the stadium's 16-cell grid for L / w = 15 would need 2560 x 2560 cells in the tall channel:
# it runs in a channel half as high, scaled by the 8-cell grid's ratio between the two heights
LOW_CHANNEL = {15.0: 16}


def cells_across(length: float, h: float) -> int:
    n = int(round(length / h))
    return n + n % 2


def timed_orbit(body, height: float, h: float):
    from .. import rigid

    n = cells_across(height, h)
    start = time.perf_counter()
    orbit = rigid.orbit(rigid.StokesChannel(height, height, n, n, body), ORIENTATIONS)
    return orbit, n, time.perf_counter() - start


def aspect_of_half_period(half_period: float, shear_rate: float = 1.0) -> float:
    q = half_period * shear_rate / math.pi
    return 0.5 * (q + math.sqrt(max(q * q - 4.0, 0.0)))


def negative_control() -> list[dict]:
    """1 - B of the force-only line and r_e of the rotlet line, grid-free and on the grid (sigma = h)."""
    from .. import rigid
    from ..analytic import blob_line_bretherton, bretherton_aspect

    rows = []
    for ratio in NEGATIVE_WIDTHS:
        width = 1.0 / ratio
        sigma = width / 4.0
        points = math.ceil(1.0 / (1.5 * sigma) - 1e-9) + 1
        row = {"L_over_w": ratio, "points": points}
        for rotlets in (False, True):
            n = cells_across(CHANNEL_LENGTHS, sigma)
            ch = rigid.StokesChannel(CHANNEL_LENGTHS, CHANNEL_LENGTHS, n, n, rigid.filament(1.0, width, points, rotlets))
            B = ch.rotation(0.0)[0] - ch.rotation(-0.5 * math.pi)[0]
            free = blob_line_bretherton(1.0, sigma, points, rotlets)
            key = "rotlet" if rotlets else "force_only"
            row[key] = {"grid": n, "one_minus_B_grid": 1.0 - B, "one_minus_B_grid_free": 1.0 - free,
                        "aspect_grid": bretherton_aspect(B), "aspect_grid_free": bretherton_aspect(free)}
        rows.append(row)
    return rows


def _convergence(cells, values) -> dict:
    """Observed order and Richardson limit of values on grids of ``cells`` (doubling)."""
    from ..analysis.convergence import observed_order, richardson_limit

    out = {"order": None, "limit": None}
    if len(values) >= 3:
        p = observed_order(cells[-3:], values[-3:])
        out["order"] = p
        if p is not None:
            out["limit"] = richardson_limit(cells, values, p)
    return out


def ellipses() -> list[dict]:
    from .. import rigid
    from ..analytic import jeffery_half_period

    out = []
    order = None
    for aspect, grids in ELLIPSES.items():
        rows = []
        for across in grids:
            h = 1.0 / aspect / across
            orbit, n, wall = timed_orbit(rigid.ellipse(1.0, aspect, MARKER_SPACING * h), CHANNEL_LENGTHS, h)
            rows.append({"across": across, "grid": n, "half_period": orbit.half_period,
                         "ratio": orbit.half_period / jeffery_half_period(aspect, 1.0), "aspect": orbit.aspect,
                         "angle_error_deg": math.degrees(orbit.angle_error(aspect)),
                         "shape_error_deg": math.degrees(orbit.angle_error(orbit.aspect)),
                         "form_rms": orbit.form_rms, "wall_s": wall})
            print(f"[bench jeffery] ellipse r = {aspect:g}, {across} cells across: t_half / Jeffery "
                  f"{rows[-1]['ratio']:.4f} ({wall:.0f} s)", flush=True)
        fit = _convergence([r["across"] for r in rows], [r["half_period"] for r in rows])
        if fit["order"] is not None:
            order = fit["order"]
        elif order is not None:  # two grids: the order measured on the last ellipse
            from ..analysis.convergence import richardson_limit

            fit = {"order": order, "limit": richardson_limit([r["across"] for r in rows],
                                                            [r["half_period"] for r in rows], order),
                   "order_from": "the previous ellipse"}
        limit = fit["limit"]
        out.append({"aspect": aspect, "rows": rows, **fit,
                    "limit_ratio": None if limit is None else limit / jeffery_half_period(aspect, 1.0)})
    return out


def _stadium(ratio: float) -> dict:
    """The resolved stadium of straight length 1 and width 1/ratio (total 1 + w) on its grids."""
    from .. import rigid

    width = 1.0 / ratio
    total = 1.0 + width
    rows = []
    for across in STADIUM_GRIDS[ratio]:
        h = width / across
        height = CHANNEL_LENGTHS * total
        if LOW_CHANNEL.get(ratio) == across:  # half as high, scaled by the coarsest grid's two heights
            low, n_low, wall = timed_orbit(rigid.stadium(total, width, MARKER_SPACING * h), 0.5 * height, h)
            coarse = width / STADIUM_GRIDS[ratio][0]
            tall = rows[0]["half_period"]
            short, _, wall2 = timed_orbit(rigid.stadium(total, width, MARKER_SPACING * coarse), 0.5 * height, coarse)
            rows.append({"across": across, "grid": n_low, "half_period": low.half_period * tall / short.half_period,
                         "channel": "half height, scaled", "wall_s": wall + wall2})
        else:
            orbit, n, wall = timed_orbit(rigid.stadium(total, width, MARKER_SPACING * h), height, h)
            rows.append({"across": across, "grid": n, "half_period": orbit.half_period, "channel": "tall",
                         "wall_s": wall})
        print(f"[bench jeffery] stadium L/w = {ratio:g}, {across} cells across: t_half {rows[-1]['half_period']:.4f}",
              flush=True)
    return {"rows": rows}


def filaments() -> list[dict]:
    from .. import rigid
    from ..analytic import blob_line_bretherton, bretherton_aspect, jeffery_half_period

    out, order = [], None
    for ratio in FILAMENT_WIDTHS:
        width = 1.0 / ratio
        sigma = width / 4.0
        points = math.ceil(1.0 / (1.5 * sigma) - 1e-9) + 1
        height = CHANNEL_LENGTHS * (1.0 + width)
        grids = []
        for cells in FILAMENT_GRIDS:
            orbit, n, wall = timed_orbit(rigid.filament(1.0, width, points, True), height, sigma / cells)
            grids.append({"cells_per_sigma": cells, "grid": n, "half_period": orbit.half_period, "aspect": orbit.aspect,
                          "form_rms": orbit.form_rms, "wall_s": wall})
            print(f"[bench jeffery] filament L/w = {ratio:g}, sigma = {cells:g} h: t_half {orbit.half_period:.4f}",
                  flush=True)
        free = jeffery_half_period(bretherton_aspect(blob_line_bretherton(1.0, sigma, points, True)), 1.0)
        stadium = _stadium(ratio)
        rows = stadium["rows"]
        fit = _convergence([r["across"] for r in rows], [r["half_period"] for r in rows])
        if fit["order"] is not None:
            order = fit["order"]
        elif order is not None and len(rows) >= 2:
            from ..analysis.convergence import richardson_limit

            fit = {"order": order, "limit": richardson_limit([r["across"] for r in rows],
                                                            [r["half_period"] for r in rows], order)}
        elif order is not None:  # one grid: its error at that grid taken from the last stadium
            last = out[-1]["stadium"]
            fit = {"order": order, "limit": rows[0]["half_period"] * last["limit"] / last["rows"][0]["half_period"]}
        stadium.update(fit)
        finest = grids[-1]["half_period"]
        changes = [abs(b["half_period"] / a["half_period"] - 1.0) for a, b in zip(grids, grids[1:])]
        out.append({"L_over_w": ratio, "points": points, "grids": grids, "successive_changes": changes,
                    "grid_free_half_period": free, "grid_free_ratio": finest / free, "stadium": stadium,
                    "stadium_finest_ratio": finest / rows[-1]["half_period"],
                    "stadium_limit_ratio": None if fit["limit"] is None else finest / fit["limit"],
                    "aspect": grids[-1]["aspect"],
                    "stadium_aspect": None if fit["limit"] is None else aspect_of_half_period(fit["limit"])})
    return out


def run(args) -> dict:
    """Section ``jeffery``: tables a-c."""
    return {"negative": negative_control(), "ellipses": ellipses(), "filaments": filaments()}


def fmt(x, spec=".4g") -> str:
    return "-" if x is None else format(x, spec)


def markdown(sec: dict) -> list[str]:
    md = table(f"Cross-section: negative control ({sec['date']})",
                "A rigid straight line of L / w = 5, 10, 25 in steady Stokes shear (quasi-steady, tibm.rigid; "
                "on the grid: a channel 10 lengths high, sigma = h): 1 - B for force-only points, and the rotlet "
                "line's r_e. `python -m tibm bench --only jeffery`.",
                ["L / w", "points", "force only: 1 - B, grid-free", "on the grid", "rotlets: r_e grid-free",
                 "on the grid"],
                [f"| {r['L_over_w']:g} | {r['points']} | {r['force_only']['one_minus_B_grid_free']:.1e} | "
                 f"{r['force_only']['one_minus_B_grid']:.1e} | {r['rotlet']['aspect_grid_free']:.3f} | "
                 f"{r['rotlet']['aspect_grid']:.3f} |" for r in sec["negative"]])
    rows = []
    for e in sec["ellipses"]:
        rows += [f"| {e['aspect']:g} | {r['across']} | {r['grid']}^2 | {r['ratio']:.4f} | {r['aspect']:.3f} | "
                 f"{r['angle_error_deg']:.1f} | {r['shape_error_deg']:.2f} | {r['form_rms']:.1e} |" for r in e["rows"]]
        rows.append(f"| {e['aspect']:g} | limit (order {fmt(e['order'], '.2f')}) | | {fmt(e['limit_ratio'], '.4f')} "
                    "| | | | |")
    md += table("Cross-section: resolved ellipses against Jeffery",
                 "Boundary markers 2 h apart (peskin4) in a square channel 10 lengths high: the half period over "
                 "Jeffery's pi (r + 1/r) / G, r_e from the half period, the largest angle error over a half turn "
                 "against Jeffery's tan phi = -(1/r) tan(G r t / (r^2 + 1)) with the true r and with the measured "
                 "r_e, and Omega's rms departure from Bretherton's form (of G / 2).",
                 ["r", "cells across", "grid", "t_half / Jeffery", "r_e", "angle error (deg)",
                  "angle error, own r_e (deg)", "form rms"], rows)
    rows = []
    for f in sec["filaments"]:
        g = f["grids"]
        st = f["stadium"]
        rows.append(f"| {f['L_over_w']:g} | {f['points']} | " + " / ".join(f"{x['half_period']:.3f}" for x in g)
                    + f" | {max(f['successive_changes']) * 100:.2f} % | {f['grid_free_half_period']:.3f} "
                    f"({(f['grid_free_ratio'] - 1) * 100:+.1f} %) | "
                    + " / ".join(f"{x['half_period']:.3f}" for x in st["rows"])
                    + f" | {fmt(st['limit'], '.3f')} | {(f['stadium_finest_ratio'] - 1) * 100:+.1f} % | "
                    f"{fmt(None if f['stadium_limit_ratio'] is None else (f['stadium_limit_ratio'] - 1) * 100, '+.1f')} % | "
                    f"{f['aspect']:.2f} | {fmt(f['stadium_aspect'], '.2f')} |")
    md += table("Cross-section: the rigid filament against the stadium and the grid-free line",
                 "Half period G t_half of the rigid filament with a cross-section (L / w, sigma = w / 4, points 1.5 "
                 "sigma apart) on grids of sigma = 1, 1.5, 2 cells in a channel 10 body lengths high; the grid-free "
                 "line of the same envelope and points (difference of the finest grid from it); the resolved stadium "
                 "of straight length L and width w (total L + w) on 8, 16 (32) cells across and its Richardson limit "
                 "(order from the finest three: the L / w = 5 stadium's where fewer grids ran); the filament's "
                 "difference from the finest stadium and from the limit; r_e of each (the calibration).",
                 ["L / w", "points", "filament, 3 grids", "largest change", "grid-free", "stadium, grids", "limit",
                  "vs finest", "vs limit", "r_e filament", "r_e stadium"], rows)
    return md


SECTION = Section("the filament with a cross-section against resolved bodies, Jeffery and the grid-free line (long)", run, markdown, default=False)
