"""Section ``stability``: the largest stable dt of a ladder for sweep cases, the default
(implicit) scheme against explicit forces."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .plots import loglog
from .scenes import paper_grid, paper_pair
from .section import Section


SWEEP_L = (0.1, 0.2, 0.3)
SWEEP_G = (8.0, 16.0, 32.0)
SWEEP_KB = (1e-4, 2.5e-4, 5e-4, 1e-3, 2.5e-3, 5e-3, 7.5e-3, 0.01, 0.025, 0.05, 0.075, 0.1, 0.25, 0.5, 0.75, 1.0)
DT_LADDER = (1e-7, 3e-7, 1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 2e-4, 4e-4)


def stable(scene, steps: int) -> bool:
    """Whether ``steps`` steps stay finite, with lengths within 10 % and energy within bounds.

    The points start perturbed by 1e-3 h at random, so that an unstable mode shows within the
    probe instead of growing from round-off for longer than it lasts.
    """
    from ..coupling import CouplingNotConverged
    from ..simulation import Diverged, Simulation

    sim = Simulation(scene, arch=scene.backend.arch)
    h = sim.stepper.grid.h
    sim.stepper.X += 1e-3 * h * np.random.default_rng(0).standard_normal(sim.stepper.X.shape)
    try:
        for k in range(steps):
            sim.stepper.step(sim.dt)
            if k % 10 == 9 or k == steps - 1:
                sim.record()
    except (Diverged, CouplingNotConverged):
        return False
    return True


def largest_stable_dt(nx, ny, length, shear, kb, coupling, steps, arch) -> float:
    """Largest dt of DT_LADDER that stays stable (0 if none), below CFL 1.

    Bisection over the ladder, taking stability to hold below a threshold dt (so about four
    probes a case instead of up to nine), the top of the ladder first: where it is stable,
    as the default scheme is almost everywhere, one probe settles the case.
    """
    grid = paper_grid(nx, ny)
    h, u_max = grid.h, 0.5 * shear * grid.ly  # the walls' speed
    ladder = [dt for dt in DT_LADDER if dt <= h / u_max]  # beyond CFL 1 the limit is advection's

    def ok(i):
        return stable(paper_pair(nx, ny, length, shear, kb, ladder[i], coupling, arch=arch), steps)

    if not ladder:
        return 0.0
    if ok(len(ladder) - 1):
        return ladder[-1]
    lo, hi = -1, len(ladder) - 1  # invariant: ladder[lo] stable (or lo = -1), ladder[hi] not
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ok(mid):
            lo = mid
        else:
            hi = mid
    return ladder[lo] if lo >= 0 else 0.0


def bench_stability(nx, ny, cases, steps, arch) -> list[dict]:
    rows = []
    for length, shear, kb in cases:
        row = {"L": length, "G": shear, "Kb": kb, "phi": 10.0 * shear * length**3 / kb}
        for coupling in ("implicit", "explicit"):
            row[coupling] = largest_stable_dt(nx, ny, length, shear, kb, coupling, steps, arch)
        rows.append(row)
        print(f"    L={length} G={shear:g} Kb={kb:g}: implicit {row['implicit']:.0e}, explicit {row['explicit']:.0e}",
              flush=True)
    return rows


def plot_stability(rows, path: Path, ny: int = 128, mu: float = 10.0):
    """Largest stable dt against Kb, with the explicit bending estimate 8 mu h^3/(pi^3 Kb)."""
    kb = np.array([r["Kb"] for r in rows])
    series = [(kb, [max(r[c], 1e-8) for r in rows], m, c) for c, m in (("implicit", "o"), ("explicit", "x"))]
    k = np.geomspace(kb.min(), kb.max(), 50)
    h = paper_grid(4 * ny, ny).h
    series.append((k, 8 * mu * h**3 / (np.pi**3 * k), "k--", "explicit estimate 8 mu h^3 / (pi^3 Kb)"))
    loglog(path, series, "Kb (all L and G of the sweep)", "largest stable dt of the ladder",
            f"{len(rows)} cases at {4 * ny}x{ny}, 200-step probes")


def run(args) -> dict:
    nx, ny = (int(n) for n in args.stability_grid.split("x"))
    if args.stability_cases == "all":
        cases = [(L, G, kb) for L in SWEEP_L for G in SWEEP_G for kb in SWEEP_KB]
    else:
        cases = [(L, G, kb) for G in SWEEP_G for L in (0.1, 0.3) for kb in (1e-4, 1.0)]
    rows = bench_stability(nx, ny, cases, args.stability_steps, args.arch)
    plot_stability(rows, args.out / "stability_map.png", ny)
    return {"grid": f"{nx}x{ny}", "steps": args.stability_steps, "rows": rows}


def markdown(sec: dict) -> list[str]:
    md: list[str] = []
    md += [f"## Stability map at {sec['grid']} ({sec['date']})\n",
           f"Largest dt of the ladder {', '.join(f'{d:g}' for d in DT_LADDER)} (below CFL 1; found by "
           f"bisection, stability taken to hold below a threshold) that runs {sec['steps']} steps from points perturbed by 1e-3 h without tripping the divergence guard.\n",
           "![](stability_map.png)\n",
           "| L | G | Kb | phi | implicit (default) | explicit |", "|---|---|---|---|---|---|"]
    md += [f"| {r['L']} | {r['G']:g} | {r['Kb']:g} | {r['phi']:.3g} | {r['implicit']:g} | {r['explicit']:g} |"
           for r in sec["rows"]]
    md.append("")
    return md


SECTION = Section("the largest stable dt of each sweep case (--stability-cases)", run, markdown)
