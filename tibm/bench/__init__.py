"""``python -m tibm bench``: speed, its breakdown, the pressure solvers, speed against error.

One module per section (``SECTION``: its run and its markdown), registered in
:data:`tibm.bench.sections.SECTIONS`; the command line in :mod:`tibm.bench.cli`.

Sections (all by default; ``--only`` picks some):

* ``step``: the paper's two-filament case (L = 0.3, G = 16, Kb = 0.01, 100 points each,
  dt = 1e-4, implicit coupling) at 256x64, 512x128 and 1024x256: the median time per step
  over individually timed steps after a warm-up, and its breakdown by part (each part timed
  on its own on the live state, median, times the calls per step; advection is the momentum
  kernel's time less that of the same kernel compiled without advection; output is the cost
  of one output amortised over the default output interval). In the same run a NumPy 5-point
  Laplacian sweep on an array of each grid's size is timed, and the step is reported as a
  multiple of it, so the figures compare across machines.
* ``case``: one case of the paper sweep (``--case SWEEP:TIER:INDEX``, default the full tier's
  L = 0.3, G = 16, Kb = 2.5e-3: 512x128, dt = 1e-4, t = 3) run whole as ``python -m tibm``
  runs it, run folder included, ``--case-repeats`` times, each between two timings of the
  NumPy Laplacian sweep at its grid.
* ``pressure``: each pressure solver on the same random divergence at 256x64 and 512x128:
  time and the max divergence left, relative to max|u| / h.
* ``couette``: work-precision of start-up Couette flow, the error against the analytic series
  against the wall time, over grids and time steps (PNG).
* ``rigid``: work-precision of a near-rigid filament (the Jeffery test's set-up): the time to
  turn from 80 to 40 degrees against the finest run, over grids and time steps.
* ``cshape``: work-precision of the paper's C-shape case: F1's shape at t = 0.6 against the
  finest run (512x128, dt = 5e-5), over three grids and three time steps.
* ``space``: the spatial error at fixed filament width: the C-shape case with the Gaussian
  kernel at the paper scenes' width on 512x128, 768x192 and 1024x256 against 2048x512 (t = 0.3),
  F1's points, its total turning and the wall time per simulated unit; Peskin's kernel beside it
  on 256x64 ... 1024x256, a cell wide on each (long: not in the default sections).
* ``deflection``: the peak total turning of a rigid filament's small deflection (L = 0.1,
  G = 16, Kb = 0.01) at the paper scenes' width and at 1.5 and 2 times it, and of the same
  filament with its bending length under the width (Kb = 1e-4), dt = 6.25e-4, t = 0.8, on
  512x128 ... 1536x384: the observed order and the error against the Richardson limit (long:
  not in the default sections).
* ``speed``: wall time per simulated unit at a stated error (1e-4 L at t = 0.3), the
  default scheme: the C-shape and the stiffest sweep case (L = 0.1, G = 32, Kb = 1) at 256x64
  (Peskin's kernel), 512x128 and 1024x256 (the paper width), a dt ladder against dt = 5e-5, in
  seconds and in NumPy Laplacian sweeps of the grid (long: not in the default sections).
* ``coupling``: work-precision of the coupling schemes (implicit, damped, explicit) with each
  kernel on the C-shape case at 256x64 and 512x128 (t = 0.6) and the stiffest sweep case
  (L = 0.1, G = 32, Kb = 1) at 512x128: F1's points against the implicit scheme at
  dt = 1.25e-5, and the wall time per simulated time unit (long: not in the default sections).
* ``render``: live rendering's share of the wall time at the default render settings.
* ``agreement``: the orbit class and tumble count of each sweep tier against its dt / 4 and of
  the quick tier against the full tier (for the arrangement sweeps at two dt and the offset
  pairs of ``scenes/offset_sweep.yaml`` at both tiers: both filaments, and whether they differ),
  and what the converged step changed against the sweeps
  made with the damped step and the cosine kernel, from the sweeps' dataset.csv files
  (``scenes/check_sweep.yaml`` runs the finer settings; not in the default sections, the sweeps
  take hours).
* ``hard``: every scene of ``scenes/hard/`` run to its t_end (status, length change, wall time).
* ``stability``: the largest stable dt of a ladder, default (implicit) scheme and explicit
  forces, for (L, G, Kb) cases at a grid (``--stability-grid``; ``--stability-cases all``
  for the whole 144-case sweep: long).
* ``jeffery``: the filament with a cross-section against the bodies it claims to be (the
  negative control, resolved ellipses against Jeffery, the rigid filament against the resolved
  stadium and the grid-free line); ``tumbling``: the paper channel's tumbling on it on two
  grids, and the paper's counts; ``confinement``: the paper channel's walls against a tall
  channel for a lone rigid filament (not in the default sections, the first two long).

Writes ``bench.md``, ``bench.json`` and PNGs under ``renders/bench/`` (``--out``).
"""
