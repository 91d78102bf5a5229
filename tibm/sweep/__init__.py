"""Parametric sweeps: one command, resumable, on a local pool or a dask cluster.

A sweep file (YAML)::

    name: paper
    base: paper_cshape.yaml          # a scene file (relative to the sweep file) or a mapping
    grid:                            # every combination is a case, in this order
      filaments.*.length: [0.1, 0.2, 0.3]      # "*": every filament
      flow.shear_rate: [8, 16, 32]
      filaments.*.bending: [1.0e-4, 0.01, 1.0]
    tiers:                           # named overrides applied to every case
      quick: {domain.nx: 256, domain.ny: 64, time.dt: 2.0e-4}
      full: {}
    tier: quick                      # the default tier

Each case is the base scene with the tier's and the grid's keys set, validated as a scene. A grid
key may join several scene keys with commas (``filaments.0.center, filaments.1.center``); each of
its values is then a list of one value per key, set together (a zipped axis of the product). Its
folder ``OUT/cases/<id>/`` is named by ``id`` = the first 12 hex digits of the SHA-256 of the
resolved scene (every default filled in, the name left out), so the same physics always lands in
the same folder whatever the sweep file's order. In it: ``case.yaml`` (the scene to run), the run
folder's files (scene.yaml, run.h5, summary.json; what ``python -m tibm run`` writes, run outside
the sweep's process, so a crash or divergence stays in that case), ``log.txt``, the analysis
(analysis.json, ``python -m tibm analyze --no-figures``) and last the completion marker ``done.json`` (status
finished or failed, exit status, wall time, message). Every file the sweep writes is written to a
temporary name and renamed. A case with a marker is skipped on rerun; an interrupted case has none
and goes on from its checkpoint next time (``python -m tibm continue``; from the start if it has
none, or one of another scene). A finished case's checkpoint is deleted: its dataset rows and
series are the record.

After the cases, ``OUT/dataset.csv`` has one row per case and filament (:data:`tibm.analysis.dataset.DATASET_COLUMNS`),
``OUT/series.h5`` the finished cases' series and analyses (:mod:`tibm.analysis.dataset`: what the
study's figures read, a few MB for the paper sweep, committed with the dataset) and
``OUT/sweep.json`` the cases, their parameters, statuses and wall times.

Execution: a local pool of ``workers`` threads, each feeding cases to a worker process of its
own that runs them one after another (:class:`~tibm.sweep.worker.CaseWorker`; the default, needs nothing beyond the
core install), or dask.distributed (optional extra ``dask``; each case in two processes of its own)
through its concurrent.futures executor: ``--dask ADDRESS`` (a running scheduler, e.g. one that
dask-jobqueue started on SLURM; the workers must see OUT on a shared file system) or
``--dask-local N`` (a LocalCluster of N single-threaded worker processes).

The package, one concept a module: :mod:`.spec` (the sweep file, tiers, cases and their ids),
:mod:`.case` (one case folder run and analysed), :mod:`.worker` and :mod:`.processes` (the local
pool's case workers, the processes a sweep stops on Ctrl-C), :mod:`.runner` (the local pool and
dask behind one interface), :mod:`.lock` (the folder's claim), :mod:`.records` (dataset.csv,
series.h5, sweep.json) and :mod:`.cli` (``python -m tibm sweep`` and :func:`run`).
"""

from .cli import SweepInterrupted, main, run
from .lock import SweepInUse
from .spec import Case, Sweep, SweepError, load_sweep

__all__ = ["Case", "Sweep", "SweepError", "SweepInUse", "SweepInterrupted", "load_sweep", "main", "run"]
