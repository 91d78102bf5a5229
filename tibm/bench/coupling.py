"""Section ``coupling``: work-precision of the coupling schemes and kernels (long)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .scenes import paper_pair
from .section import Section
from .tables import table
from .timing import timed_run


# work-precision cases: label, grid, (L, G, Kb), t_end, and the runs: (coupling, kernel, time steps)
_IMPLICIT_DT = (4e-4, 2e-4, 1e-4, 5e-5)
WORK_PRECISION_CASES = (
    ("C-shape", (256, 64), (0.3, 16.0, 0.01), 0.6,
     (("implicit", "peskin4", _IMPLICIT_DT), ("implicit", "cosine4", _IMPLICIT_DT), ("damped", "peskin4", (4e-4, 2e-4, 1e-4)),
      ("explicit", "peskin4", (4e-5, 2e-5, 1e-5)))),
    ("C-shape", (512, 128), (0.3, 16.0, 0.01), 0.6,
     (("implicit", "peskin4", _IMPLICIT_DT), ("implicit", "cosine4", _IMPLICIT_DT), ("damped", "peskin4", (4e-4, 2e-4, 1e-4)),
      ("explicit", "peskin4", (1e-5, 5e-6)))),
    ("stiffest", (512, 128), (0.1, 32.0, 1.0), 0.05,
     (("implicit", "peskin4", _IMPLICIT_DT), ("implicit", "cosine4", _IMPLICIT_DT), ("damped", "peskin4", (4e-4, 2e-4, 1e-4)),
      ("explicit", "peskin4", (2.5e-6, 1.25e-6)))),
)
WORK_PRECISION_REF_DT = 1.25e-5


def bench_coupling(arch, cases=WORK_PRECISION_CASES, ref_dt=WORK_PRECISION_REF_DT) -> list[dict]:
    """Work-precision of the couplings: F1's points at t_end against the implicit scheme at
    ``ref_dt`` on the same grid and kernel (the time error alone), and the wall time per
    simulated time unit (the implicit scheme's mobility measurement included). A run that
    diverges (or whose length change passes 10 %) is listed with its status and no error."""
    from ..coupling import CouplingNotConverged

    rows = []
    for label, (nx, ny), (length, shear, kb), t_end, runs in cases:
        refs = {}

        def run(coupling, delta, dt):
            # damped has no orientation unknowns: every scheme runs force-only points, as compared
            scene = paper_pair(nx, ny, length, shear, kb, dt, coupling, arch=arch, delta=delta, cross_section="none")
            try:
                wall, s = timed_run(scene, arch, t_end)
            except CouplingNotConverged:
                return None, None, None
            X = s.X[:100].astype(np.float64)
            ok = bool(np.all(np.isfinite(X))) and float(np.max(np.abs(s.length_change()))) < 0.1
            solves = float(np.mean(s.coupling.iterations)) if coupling == "implicit" else None
            return (X if ok else None), wall, solves

        for coupling, delta, ladder in runs:
            if delta not in refs:
                refs[delta] = run("implicit", delta, ref_dt)[0]
            for dt in ladder:
                X, wall, solves = run(coupling, delta, dt)
                row = {"case": label, "grid": f"{nx}x{ny}", "delta": delta, "coupling": coupling, "dt": dt,
                       "t_end": t_end, "status": "finished" if X is not None else "diverged",
                       "wall_per_time_unit_s": None if wall is None else wall / t_end, "solves_per_step": solves,
                       "error": None if X is None else float(np.max(np.linalg.norm(X - refs[delta], axis=1)) / length)}
                rows.append(row)
                print(f"    {label} {nx}x{ny} {delta} {coupling} dt={dt:g}: {row['status']}, error "
                      f"{row['error'] if row['error'] is not None else float('nan'):.2e}, "
                      f"{row['wall_per_time_unit_s'] or float('nan'):.1f} s per time unit", flush=True)
    return rows


def plot_coupling(rows, path: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = list(dict.fromkeys((r["case"], r["grid"]) for r in rows))
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 4.2), squeeze=False)
    for ax, (case, grid) in zip(axes[0], panels):
        for (coupling, delta), fmt in zip(dict.fromkeys((r["coupling"], r["delta"]) for r in rows),
                                          ("o-", "s-", "^-", "o--", "s--", "^--")):
            rr = [r for r in rows if (r["case"], r["grid"], r["coupling"], r["delta"]) == (case, grid, coupling, delta)
                  and r["error"]]
            if rr:
                ax.loglog([r["wall_per_time_unit_s"] for r in rr], [r["error"] for r in rr], fmt,
                          label=f"{coupling}, {delta}")
        ax.set_title(f"{case}, {grid}")
        ax.set_xlabel("wall s per simulated time unit")
        ax.set_ylabel("max |X - X_ref| / L (F1)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(args) -> dict:
    rows = bench_coupling(args.arch)
    plot_coupling(rows, args.out / "coupling_work_precision.png")
    return {"rows": rows, "ref_dt": WORK_PRECISION_REF_DT}


def markdown(sec: dict) -> list[str]:
    return table(f"Work-precision of the couplings ({sec['date']})",
                 f"F1's points at t_end against the implicit scheme at dt = {sec['ref_dt']:g} on the same grid "
                 "and kernel (the time error alone); wall time per simulated time unit.\n\n"
                 "![](coupling_work_precision.png)",
                 ["case", "grid", "kernel", "coupling", "dt", "status", "error / L", "wall s per time unit",
                  "fluid solves / step (stage 2)"],
                 [f"| {r['case']} | {r['grid']} | {r['delta']} | {r['coupling']} | {r['dt']:g} | {r['status']} | "
                  + (f"{r['error']:.2e}" if r["error"] is not None else "-") + " | "
                  + (f"{r['wall_per_time_unit_s']:.1f}" if r["wall_per_time_unit_s"] is not None else "-") + " | "
                  + (f"{r['solves_per_step']:.2f}" if r["solves_per_step"] is not None else "-") + " |"
                  for r in sec["rows"]])


SECTION = Section("work-precision of the coupling schemes and kernels (long)", run, markdown, default=False)
