"""Section ``step``: the paper's pair at each of --grids, the median time per step and its
breakdown by part, and the step as a multiple of a NumPy Laplacian sweep of the grid."""

from __future__ import annotations

import numpy as np

from ..ib.support import WIDTH_PER_SIGMA, Kernel
from .scenes import PAPER_WIDTH, paper_grid, paper_pair
from .section import Section
from .timing import median_time, numpy_laplacian_time


# the step section's kernels: (delta, width, points); the Gaussian only on grids that resolve it
STEP_KERNELS = (("peskin4", None, 100), ("gaussian", PAPER_WIDTH, "auto"))


def bench_step(nx, ny, arch, precision, steps, warmup=20, delta="peskin4", width=None, points=100,
               cross_section="rotlet") -> dict:
    from ..fluid import operators
    from ..simulation import Simulation

    scene = paper_pair(nx, ny, precision=precision, arch=arch, delta=delta, width=width, points=points,
                       cross_section=cross_section)
    sim = Simulation(scene, arch=arch)
    s = sim.stepper
    dt = sim.dt
    for _ in range(warmup):
        s.step(dt)
    coupling = s.coupling
    done, factored, measured = len(coupling.iterations), coupling.factorisations, coupling.measurements
    step = median_time(lambda: s.step(dt), steps)
    solves = float(np.mean(coupling.iterations[done:]))  # stage-2 fluid solves a step
    factor_rate = (coupling.factorisations - factored) / steps
    measure_rate = (coupling.measurements - measured) / steps
    reps = max(20, steps // 2)
    t = lambda fn: median_time(fn, reps)  # noqa: E731
    grad_p = s.fluid.grad_p_in_rhs
    rhs_args = (s.u, s.v, s._u_old, s._v_old, s._p_rhs, s._ru, s._rv, dt, 0.5, s.u_bottom, s.u_top, grad_p)
    stokes = operators.build(s.grid, s.nu, s.rho, advection=False)
    rhs = t(lambda: s.ops.momentum_rhs(*rhs_args))
    rhs_no_adv = t(lambda: stokes.momentum_rhs(*rhs_args))
    fourier = s.fluid  # the default scene (walls, fft) runs the fused Fourier-space stage
    S = fourier.slots.copy()
    scratch_u, scratch_v = s.u.copy(), s.v.copy()
    stages = 1.0 + solves  # stage 1 and the trial solves of stage 2
    res, U = np.zeros_like(s.Q), np.empty_like(s.Q)
    factor = t(lambda: coupling._factor(s, s.Q))
    parts = {
        "advection": 2 * max(rhs - rhs_no_adv, 0.0),
        "momentum rhs, rest": 2 * rhs_no_adv,
        "FFTs (4 a stage)": stages * (t(lambda: fourier.forward(s._ru, s._rv, S))
                                      + t(lambda: fourier.inverse(S, scratch_u, scratch_v))),
        "viscous + pressure solve (Fourier space)": stages * t(lambda: fourier.solve_in_fourier(S, dt, 0.5)),
        "IB spread + interpolation": stages * t(lambda: s.ib.spread_add(s.Q, s._F, s._ru, s._rv, 0.0))
        + t(lambda: s.interpolate(s.Q, U))
        + solves * t(lambda: s.ib.interpolate_mean(s.Q, s._u_old, s._v_old, s.u, s.v, U)),
        "filament forces": stages * t(lambda: s.forces.forces(s.Q, s._F)),
        "preconditioner: solves, factorisations, mobility (amortised)":
            max(solves - 1.0, 0.0) * t(lambda: coupling._precondition(res)) + factor_rate * factor
            + measure_rate * t(lambda: coupling._responses.mobility(s, np.ascontiguousarray(s.Q), 1.0)),
    }
    parts["other (Python, cache misses)"] = max(step - sum(parts.values()), 0.0)
    out_cost = median_time(lambda: sim.record(), 20)
    parts["output (amortised)"] = out_cost / sim.output_every
    ref = numpy_laplacian_time(nx, ny)
    kernel = delta if width is None else f"{delta} {width:g}"
    return {"grid": f"{nx}x{ny}", "kernel": kernel, "cross_section": cross_section, "points": int(s.layout.count[0]),
            "ms_per_step": 1e3 * step, "numpy_laplacian_ms": 1e3 * ref,
            "solves_per_step": solves, "factorisations_per_step": factor_rate, "mobility_measurements_per_step": measure_rate,
            "ratio_to_laplacian": step / ref, "parts_ms": {k: 1e3 * v for k, v in parts.items()}}


def run(args) -> dict:
    rows = []
    for (nx, ny), (delta, width, points), cross_section in ((g, k, c) for g in args.grid_sizes for k in STEP_KERNELS
                                                           for c in ("rotlet", "none")):
        grid = paper_grid(nx, ny)
        if width is not None and not Kernel(delta, width / WIDTH_PER_SIGMA).resolved_by(grid.dx, grid.dy):
            continue  # a grid too coarse for the width (paper_pair's 2 x 0.5 channel)
        r = bench_step(nx, ny, args.arch, args.precision, args.steps, delta=delta, width=width, points=points,
                       cross_section=cross_section)
        rows.append(r)
        print(f"  step {r['grid']} {r['kernel']} {cross_section}: {r['ms_per_step']:.2f} ms (median of {args.steps}), "
              f"{r['solves_per_step']:.2f} stage-2 fluid solves a step, "
              f"{r['ratio_to_laplacian']:.0f}x a NumPy Laplacian sweep", flush=True)
    return {"steps": args.steps, "rows": rows}


def markdown(sec: dict) -> list[str]:
    md: list[str] = []
    rows = sec["rows"]
    names = list(rows[0]["parts_ms"])
    md += [f"## Time per step ({sec['date']})\n",
           f"The paper's C-shape pair, dt = 1e-4, median of {sec['steps']} steps; parts in ms per step. "
           "Kernel: `peskin4` with 100 points a filament, or `gaussian` at the paper scenes' width with "
           "points: auto; with the cross-section (`rotlet`, the default) and without (`none`), one after the "
           "other in the same run.\n",
           "| grid | kernel | cross-section | points | ms / step | stage-2 fluid solves / step | NumPy Laplacian (ms) | "
           "step / Laplacian | " + " | ".join(names) + " |",
           "|---" * (8 + len(names)) + "|"]
    for r in rows:
        md.append(f"| {r['grid']} | {r.get('kernel', 'peskin4')} | {r.get('cross_section', 'none')} | "
                  f"{r.get('points', 100)} | {r['ms_per_step']:.2f} | "
                  f"{r['solves_per_step']:.2f} | {r['numpy_laplacian_ms']:.3f} | "
                  f"{r['ratio_to_laplacian']:.0f} | " + " | ".join(f"{r['parts_ms'][k]:.2f}" for k in names) + " |")
    md.append("")
    return md


SECTION = Section("time per step and its breakdown at each of --grids", run, markdown)
