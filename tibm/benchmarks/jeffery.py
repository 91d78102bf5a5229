"""``python -m tibm bench --only jeffery,tumbling``: the filament with a cross-section against the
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
d. The paper channel (512x128 and 1024x256, width 0.016, the default model): rigid (phi = 1)
   and springy (phi = 8) pairs of L = 0.1, 0.2, 0.3 at G = 32 to t = 3, F1's half period and
   fitted r_e; and the paper's Fig. 9 and Fig. 11 tumble counts beside ours.

(a)-(c) are quasi-steady (tibm.rigid: the orbit from Omega at 16 orientations), about an hour
on one core of the 2-core development machine; (d) is the time-dependent run, about 50 minutes.
"""

from __future__ import annotations

import math
import time

import numpy as np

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
PAPER_WIDTH = 0.016
PAPER_GRIDS = ((512, 128), (1024, 256))
PAPER_LENGTHS = (0.1, 0.2, 0.3)
PAPER_PHI = {"rigid": 1.0, "springy": 8.0}
PAPER_SHEAR = 32.0
PAPER_T_END = 3.0
CONFINED_STADIUM = (8, 16)  # cells across the stadium in the paper channel
CONFINED_ORIENTATIONS = 64
# the paper's counts (its Figs. 9 and 11, F1): (L, G, Kb, t_end) -> tumbles
PAPER_FIG9 = {(0.1, 32.0, 0.05, 2.0): 4, (0.2, 32.0, 0.05, 2.0): 2, (0.3, 32.0, 0.05, 2.0): 1}
PAPER_FIG11 = {(0.1, 8.0, 0.025, 3.0): 1, (0.1, 16.0, 0.025, 3.0): 2, (0.1, 32.0, 0.025, 3.0): 4}


def _cells(length: float, h: float) -> int:
    n = int(round(length / h))
    return n + n % 2


def _orbit(body, height: float, h: float):
    from .. import rigid

    n = _cells(height, h)
    start = time.perf_counter()
    orbit = rigid.orbit(rigid.StokesChannel(height, height, n, n, body), ORIENTATIONS)
    return orbit, n, time.perf_counter() - start


def negative_control() -> list[dict]:
    """1 - B of the force-only line and r_e of the rotlet line, grid-free and on the grid (sigma = h)."""
    from .. import rigid
    from ..validation import blob_line_bretherton, bretherton_aspect

    rows = []
    for ratio in NEGATIVE_WIDTHS:
        width = 1.0 / ratio
        sigma = width / 4.0
        points = math.ceil(1.0 / (1.5 * sigma) - 1e-9) + 1
        row = {"L_over_w": ratio, "points": points}
        for rotlets in (False, True):
            n = _cells(CHANNEL_LENGTHS, sigma)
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
    from ..validation import jeffery_half_period

    out = []
    order = None
    for aspect, grids in ELLIPSES.items():
        rows = []
        for across in grids:
            h = 1.0 / aspect / across
            orbit, n, wall = _orbit(rigid.ellipse(1.0, aspect, MARKER_SPACING * h), CHANNEL_LENGTHS, h)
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
            low, n_low, wall = _orbit(rigid.stadium(total, width, MARKER_SPACING * h), 0.5 * height, h)
            coarse = width / STADIUM_GRIDS[ratio][0]
            tall = rows[0]["half_period"]
            short, _, wall2 = _orbit(rigid.stadium(total, width, MARKER_SPACING * coarse), 0.5 * height, coarse)
            rows.append({"across": across, "grid": n_low, "half_period": low.half_period * tall / short.half_period,
                         "channel": "half height, scaled", "wall_s": wall + wall2})
        else:
            orbit, n, wall = _orbit(rigid.stadium(total, width, MARKER_SPACING * h), height, h)
            rows.append({"across": across, "grid": n, "half_period": orbit.half_period, "channel": "tall",
                         "wall_s": wall})
        print(f"[bench jeffery] stadium L/w = {ratio:g}, {across} cells across: t_half {rows[-1]['half_period']:.4f}",
              flush=True)
    return {"rows": rows}


def filaments() -> list[dict]:
    from .. import rigid
    from ..validation import blob_line_bretherton, bretherton_aspect, jeffery_half_period

    out, order = [], None
    for ratio in FILAMENT_WIDTHS:
        width = 1.0 / ratio
        sigma = width / 4.0
        points = math.ceil(1.0 / (1.5 * sigma) - 1e-9) + 1
        height = CHANNEL_LENGTHS * (1.0 + width)
        grids = []
        for cells in FILAMENT_GRIDS:
            orbit, n, wall = _orbit(rigid.filament(1.0, width, points, True), height, sigma / cells)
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
                    "stadium_aspect": None if fit["limit"] is None else _aspect(fit["limit"])})
    return out


def _aspect(half_period: float, shear_rate: float = 1.0) -> float:
    q = half_period * shear_rate / math.pi
    return 0.5 * (q + math.sqrt(max(q * q - 4.0, 0.0)))


def _pair_run(nx: int, ny: int, length: float, shear: float, kb: float, t_end: float, arch: str) -> dict:
    """The paper's pair (width 0.016, default model, dt 6.25e-4) to t_end: F1's and F2's
    analysis (tumbles, Jeffery fit) and the wall time."""
    from ..analysis.run import analyze_filament
    from .common import paper_pair, timed_run as _timed_run

    scene = paper_pair(nx, ny, length=length, shear=shear, kb=kb, dt=6.25e-4, delta="gaussian", width=PAPER_WIDTH,
                       points="auto", t_end=t_end)
    every = 8  # an output each 0.005
    t, X = [0.0], []
    n = int(scene.filaments[0].points)

    def probe(s):
        if s.step_count % every == 0:
            t.append(s.t)
            X.append(s.X.astype(np.float64).copy())

    from ..timestep import TwoStageIB

    X.append(TwoStageIB(scene, arch=arch).X.astype(np.float64).copy())
    wall, s = _timed_run(scene, arch, t_end, probe)
    P = np.array(X)
    out = {"grid": f"{nx}x{ny}", "wall_s": wall, "link_spread_final": None}
    for f, rows in (("F1", slice(0, n)), ("F2", slice(n, 2 * n))):
        a = analyze_filament(np.array(t), P[:, rows], shear_rate=shear, mu=scene.fluid.mu, length=length, bending=kb)
        jeff = a["jeffery"]
        out[f] = {"class": a["orbit_class"], "tumbles": a["tumbles"]["count"], "times": a["tumbles"]["times"],
                  "mean_half_period": a["tumbles"]["mean_period"],
                  "aspect": None if jeff is None else jeff["aspect_ratio"],
                  "fit_rms_deg": None if jeff is None else jeff["rms_deg"],
                  "link_spread": a["point_noise"]["link_spread"]}
    return out


def paper_channel(arch: str) -> dict:
    tumbling = []
    for kind, phi in PAPER_PHI.items():
        for length in PAPER_LENGTHS:
            kb = 10.0 * PAPER_SHEAR * length**3 / phi
            runs = [_pair_run(nx, ny, length, PAPER_SHEAR, kb, PAPER_T_END, arch) for nx, ny in PAPER_GRIDS]
            tumbling.append({"kind": kind, "L": length, "Kb": kb, "phi": phi, "runs": runs})
            print(f"[bench jeffery] paper channel {kind} L = {length:g}: F1 "
                  + ", ".join(f"{r['grid']} {r['F1']['tumbles']} tumbles, half period {r['F1']['mean_half_period']}"
                              for r in runs), flush=True)
    counts = []
    for figure, cases in (("Fig. 9", PAPER_FIG9), ("Fig. 11", PAPER_FIG11)):
        for (length, shear, kb, t_end), paper in cases.items():
            run = _pair_run(*PAPER_GRIDS[0], length, shear, kb, t_end, arch)
            counts.append({"figure": figure, "L": length, "G": shear, "Kb": kb, "t_end": t_end, "paper_F1": paper,
                           "F1": run["F1"]["tumbles"], "F2": run["F2"]["tumbles"], "class_F1": run["F1"]["class"],
                           "aspect_F1": run["F1"]["aspect"]})
    return {"tumbling": tumbling, "counts": counts}


def confinement(args) -> dict:
    """Section ``confinement``: the paper's lone rigid filament (width 0.016, points auto) at the
    centre of the paper's channel (2 x 0.5) on 512x128 and 1024x256, quasi-steady, against the
    resolved stadium of its width in the same channel (8 and 16 cells across) and the same
    filament in a channel 10 lengths high (sigma = h). 64 orientations: walls within a body
    length slow the turning near alignment to a few thousandths of G, where 16 samples
    would not resolve Omega's dip."""
    from .. import rigid

    sigma = PAPER_WIDTH / 4.0
    rows = []
    for length in PAPER_LENGTHS:
        points = math.ceil(length / (1.5 * sigma) - 1e-9) + 1
        body = rigid.filament(length, PAPER_WIDTH, points, True)
        paper = [rigid.orbit(rigid.StokesChannel(2.0, 0.5, nx, ny, body, mu=10.0), CONFINED_ORIENTATIONS)
                 for nx, ny in PAPER_GRIDS]
        tall, n, _ = _orbit(body, CHANNEL_LENGTHS * length, sigma)
        stadium = {}
        for across in CONFINED_STADIUM:  # the body of its width, resolved, in the same channel
            h = PAPER_WIDTH / across
            shape = rigid.stadium(length + PAPER_WIDTH, PAPER_WIDTH, MARKER_SPACING * h)
            stadium[across] = rigid.orbit(rigid.StokesChannel(2.0, 0.5, _cells(2.0, h), _cells(0.5, h), shape, mu=10.0),
                                          CONFINED_ORIENTATIONS)
        filament = [{"grid": f"{nx}x{ny}", **_confined(o)} for (nx, ny), o in zip(PAPER_GRIDS, paper)]
        resolved = [{"across": a, **_confined(o)} for a, o in stadium.items()]
        rows.append({"L": length, "points": points, "confinement": length / 0.5, "filament": filament,
                     "omega_aligned_tall": float(-tall.omega[0] / tall.shear_rate), "half_period_tall": tall.half_period,
                     "tall_grid": n,
                     "stadium": resolved})
        print(f"[bench confinement] L = {length:g}: G t_half " + " / ".join(map(_turning, filament))
              + " in the paper channel (the stadium: " + " / ".join(map(_turning, resolved))
              + f"), {tall.half_period:.2f} in a channel 10 L high", flush=True)
    return {"rows": rows}


def _confined(orbit) -> dict:
    """A confined orbit's record: Omega / G at alignment (signed: positive turns with the shear,
    clockwise), the half period (None if the body stops) and where it stops (deg, or None)."""
    stops = orbit.stationary_angle
    return {"omega_aligned": float(-orbit.omega[0] / orbit.shear_rate),
            "half_period": None if stops is not None else orbit.half_period,
            "stops_deg": None if stops is None else math.degrees(stops)}


def _turning(record: dict) -> str:
    """G t_half, or where the body stops."""
    if record["stops_deg"] is not None:
        return f"stops at {record['stops_deg']:+.2f} deg"
    return f"{record['half_period']:.2f}"


def markdown_confinement(sec: dict) -> list[str]:
    from .common import table as _table

    def both(items, key, spec):
        return " / ".join(format(x[key], spec) for x in items)

    return _table(f"Cross-section: the paper channel's confinement ({sec['date']})",
                  "A lone rigid filament of the paper's width at the centre of the paper's channel (2 x 0.5, "
                  "512x128 / 1024x256), quasi-steady in Stokes shear (64 orientations), beside the resolved stadium "
                  "of its width in the same channel (8 / 16 cells across) and the same filament in a channel 10 "
                  "lengths high (sigma = h): Omega / G at alignment (clockwise, with the shear, positive), "
                  "G t_half or the orientation at which the body stops (counter-clockwise from the flow), the "
                  "filament's half period against the stadium's on its finer grid, and the filament's t_half at "
                  "G = 8 and 32 (`python -m tibm bench --only confinement`).",
                  ["L", "L / channel height", "points", "Omega / G aligned: filament", "stadium", "tall channel",
                   "G t_half: filament", "stadium", "filament / stadium", "tall channel", "t_half at G = 8",
                   "at G = 32"],
                  [f"| {r['L']:g} | {r['confinement']:.1f} | {r['points']} | {both(r['filament'], 'omega_aligned', '+.5f')} | "
                   f"{both(r['stadium'], 'omega_aligned', '+.5f')} | {r['omega_aligned_tall']:+.5f} | "
                   + " / ".join(_turning(x) for x in r["filament"]) + " | "
                   + " / ".join(_turning(x) for x in r["stadium"]) + " | "
                   + (f"{r['filament'][-1]['half_period'] / r['stadium'][-1]['half_period'] - 1.0:+.1%}"
                      if r["filament"][-1]["half_period"] and r["stadium"][-1]["half_period"] else "-")
                   + f" | {r['half_period_tall']:.2f} | "
                   + (f"{r['filament'][0]['half_period'] / 8:.2f} | {r['filament'][0]['half_period'] / 32:.3f} |"
                      if r["filament"][0]["half_period"] else "- | - |")
                   for r in sec["rows"]])


def run(args) -> dict:
    """Section ``jeffery``: tables a-c."""
    return {"negative": negative_control(), "ellipses": ellipses(), "filaments": filaments()}


def run_tumbling(args) -> dict:
    """Section ``tumbling``: table d and the paper's counts."""
    return paper_channel(args.arch)


def _fmt(x, spec=".4g") -> str:
    return "-" if x is None else format(x, spec)


def markdown(sec: dict) -> list[str]:
    from .common import table as _table

    md = _table(f"Cross-section: negative control ({sec['date']})",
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
        rows.append(f"| {e['aspect']:g} | limit (order {_fmt(e['order'], '.2f')}) | | {_fmt(e['limit_ratio'], '.4f')} "
                    "| | | | |")
    md += _table("Cross-section: resolved ellipses against Jeffery",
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
                    + f" | {_fmt(st['limit'], '.3f')} | {(f['stadium_finest_ratio'] - 1) * 100:+.1f} % | "
                    f"{_fmt(None if f['stadium_limit_ratio'] is None else (f['stadium_limit_ratio'] - 1) * 100, '+.1f')} % | "
                    f"{f['aspect']:.2f} | {_fmt(f['stadium_aspect'], '.2f')} |")
    md += _table("Cross-section: the rigid filament against the stadium and the grid-free line",
                 "Half period G t_half of the rigid filament with a cross-section (L / w, sigma = w / 4, points 1.5 "
                 "sigma apart) on grids of sigma = 1, 1.5, 2 cells in a channel 10 body lengths high; the grid-free "
                 "line of the same envelope and points (difference of the finest grid from it); the resolved stadium "
                 "of straight length L and width w (total L + w) on 8, 16 (32) cells across and its Richardson limit "
                 "(order from the finest three: the L / w = 5 stadium's where fewer grids ran); the filament's "
                 "difference from the finest stadium and from the limit; r_e of each (the calibration).",
                 ["L / w", "points", "filament, 3 grids", "largest change", "grid-free", "stadium, grids", "limit",
                  "vs finest", "vs limit", "r_e filament", "r_e stadium"], rows)
    return md


def _fitted(f1: dict) -> dict:
    """F1's record with r_e left out where it did not tumble twice (the fit then sits at its bound)."""
    return f1 if f1["mean_half_period"] is not None else {**f1, "aspect": None}


def markdown_tumbling(p: dict) -> list[str]:
    from .common import table as _table

    rows = []
    for c in p["tumbling"]:
        a, b = ({**r, "F1": _fitted(r["F1"])} for r in c["runs"])
        ratio = lambda k: None if a["F1"][k] is None or b["F1"][k] is None else (a["F1"][k] / b["F1"][k] - 1) * 100  # noqa: E731
        rows.append(f"| {c['kind']} | {c['L']:g} | {c['Kb']:.3g} | {a['F1']['tumbles']} / {b['F1']['tumbles']} | "
                    f"{_fmt(a['F1']['mean_half_period'], '.4f')} / {_fmt(b['F1']['mean_half_period'], '.4f')} "
                    f"({_fmt(ratio('mean_half_period'), '+.1f')} %) | {_fmt(a['F1']['aspect'], '.3f')} / "
                    f"{_fmt(b['F1']['aspect'], '.3f')} ({_fmt(ratio('aspect'), '+.1f')} %) | "
                    f"{a['F1']['class']} / {b['F1']['class']} | "
                    f"{max(a['F1']['link_spread'], b['F1']['link_spread']) * 100:.2f} % |")
    md = _table(f"Cross-section: the paper channel ({p['date']})",
                 f"The paper's pair at G = {PAPER_SHEAR:g}, width {PAPER_WIDTH:g}, the default model, to t = "
                 f"{PAPER_T_END:g}: F1 on 512x128 / 1024x256 (mean time between tumbles, the fitted r_e).",
                 ["kind (phi)", "L", "Kb", "tumbles", "half period", "r_e", "class", "link spread (larger)"], rows)
    md += _table("Cross-section: the paper's tumble counts beside ours",
                 "F1's tumbles (half turns) to the paper's t_end on 512x128 (the paper's Figs. 9 and 11), and F2's.",
                 ["figure", "L", "G", "Kb", "t_end", "paper F1", "ours F1", "ours F2", "class F1", "r_e F1"],
                 [f"| {c['figure']} | {c['L']:g} | {c['G']:g} | {c['Kb']:g} | {c['t_end']:g} | {c['paper_F1']} | "
                  f"{c['F1']} | {c['F2']} | {c['class_F1']} | {_fmt(c['aspect_F1'], '.2f')} |" for c in p["counts"]])
    return md
