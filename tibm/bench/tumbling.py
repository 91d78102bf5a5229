"""Section ``tumbling``: the paper channel (512x128 and 1024x256, width 0.016, the default model):
rigid (phi = 1) and springy (phi = 8) pairs of L = 0.1, 0.2, 0.3 at G = 32 to t = 3, F1's half
period and fitted r_e; and the paper's Fig. 9 and Fig. 11 tumble counts beside ours (long)."""

from __future__ import annotations

import numpy as np

from .jeffery import fmt
from .scenes import PAPER_WIDTH, paper_pair
from .section import Section
from .tables import table
from .timing import timed_run


PAPER_GRIDS = ((512, 128), (1024, 256))
PAPER_LENGTHS = (0.1, 0.2, 0.3)
PAPER_PHI = {"rigid": 1.0, "springy": 8.0}
PAPER_SHEAR = 32.0
PAPER_T_END = 3.0
# the paper's counts (its Figs. 9 and 11, F1): (L, G, Kb, t_end) -> tumbles
PAPER_FIG9 = {(0.1, 32.0, 0.05, 2.0): 4, (0.2, 32.0, 0.05, 2.0): 2, (0.3, 32.0, 0.05, 2.0): 1}
PAPER_FIG11 = {(0.1, 8.0, 0.025, 3.0): 1, (0.1, 16.0, 0.025, 3.0): 2, (0.1, 32.0, 0.025, 3.0): 4}


def _pair_run(nx: int, ny: int, length: float, shear: float, kb: float, t_end: float, arch: str) -> dict:
    """The paper's pair (width 0.016, default model, dt 6.25e-4) to t_end: F1's and F2's
    analysis (tumbles, Jeffery fit) and the wall time."""
    from ..analysis.run import analyze_filament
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
    wall, s = timed_run(scene, arch, t_end, probe)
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


def run(args) -> dict:
    """Section ``tumbling``: table d and the paper's counts."""
    return paper_channel(args.arch)


def _fitted(f1: dict) -> dict:
    """F1's record with r_e left out where it did not tumble twice (the fit then sits at its bound)."""
    return f1 if f1["mean_half_period"] is not None else {**f1, "aspect": None}


def markdown(p: dict) -> list[str]:
    rows = []
    for c in p["tumbling"]:
        a, b = ({**r, "F1": _fitted(r["F1"])} for r in c["runs"])
        ratio = lambda k: None if a["F1"][k] is None or b["F1"][k] is None else (a["F1"][k] / b["F1"][k] - 1) * 100  # noqa: E731
        rows.append(f"| {c['kind']} | {c['L']:g} | {c['Kb']:.3g} | {a['F1']['tumbles']} / {b['F1']['tumbles']} | "
                    f"{fmt(a['F1']['mean_half_period'], '.4f')} / {fmt(b['F1']['mean_half_period'], '.4f')} "
                    f"({fmt(ratio('mean_half_period'), '+.1f')} %) | {fmt(a['F1']['aspect'], '.3f')} / "
                    f"{fmt(b['F1']['aspect'], '.3f')} ({fmt(ratio('aspect'), '+.1f')} %) | "
                    f"{a['F1']['class']} / {b['F1']['class']} | "
                    f"{max(a['F1']['link_spread'], b['F1']['link_spread']) * 100:.2f} % |")
    md = table(f"Cross-section: the paper channel ({p['date']})",
                 f"The paper's pair at G = {PAPER_SHEAR:g}, width {PAPER_WIDTH:g}, the default model, to t = "
                 f"{PAPER_T_END:g}: F1 on 512x128 / 1024x256 (mean time between tumbles, the fitted r_e).",
                 ["kind (phi)", "L", "Kb", "tumbles", "half period", "r_e", "class", "link spread (larger)"], rows)
    md += table("Cross-section: the paper's tumble counts beside ours",
                 "F1's tumbles (half turns) to the paper's t_end on 512x128 (the paper's Figs. 9 and 11), and F2's.",
                 ["figure", "L", "G", "Kb", "t_end", "paper F1", "ours F1", "ours F2", "class F1", "r_e F1"],
                 [f"| {c['figure']} | {c['L']:g} | {c['G']:g} | {c['Kb']:g} | {c['t_end']:g} | {c['paper_F1']} | "
                  f"{c['F1']} | {c['F2']} | {c['class_F1']} | {fmt(c['aspect_F1'], '.2f')} |" for c in p["counts"]])
    return md


SECTION = Section("the paper channel's rigid and springy pairs on two grids, and the paper's tumble counts (long)", run, markdown, default=False)
