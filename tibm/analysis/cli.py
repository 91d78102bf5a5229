"""``python -m tibm analyze RUN_DIR [RUN_DIR ...] [--combined DIR] [--partial]``.

Writes analysis.json and the per-run figures (:mod:`tibm.analysis.figures`) into each run folder,
and, for two or more runs, the combined figures into --combined (default: renders/analysis).
A folder that is not a run, an unreadable run.h5, a run without filaments, or a run that did not
finish (interrupted, diverged, still running, or whose outputs stop short of t_end) gets one line
naming the folder and the problem, and exit status 2; --partial analyses unfinished runs anyway.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

EXIT_BAD_INPUT = 2
DEFAULT_COMBINED = Path("renders/analysis")


def load_for_analysis(run_dir: Path, partial: bool = False):
    """Load a run folder's filament data, refusing (RunFolderError, one line) what cannot or
    should not be analysed."""
    from ..io import RunFolderError, open_run_folder

    run = open_run_folder(run_dir, fields=False)
    if run.points is None or run.points.shape[1] == 0:
        raise RunFolderError(f"{run_dir}: the run has no filaments to analyse")
    if run.time.size < 4:
        raise RunFolderError(f"{run_dir}: only {run.time.size} outputs; the analysis needs at least 4")
    status = run.summary.get("status", "unknown (no summary.json)")
    t_end = run.scene.time.t_end
    short = run.time[-1] < t_end - 1.5 * run.scene.output.interval
    if not partial and (status != "finished" or short):
        where = run.summary.get("message") or f"outputs stop at t = {run.time[-1]:.4g} of t_end = {t_end:g}"
        raise RunFolderError(f"{run_dir}: truncated run (status {status}; {where}); rerun it, or pass --partial")
    return run


def analyze_loaded(run, figures: bool = True) -> tuple[list[dict], dict]:
    """A loaded run's series and analysis; writes analysis.json (and the per-run figures) into
    its folder."""
    from ..files import write_json_atomic
    from .run import ANALYSIS_FILE, analyze_run, run_series

    series = run_series(run)
    analysis = analyze_run(run, series)
    write_json_atomic(run.path / ANALYSIS_FILE, analysis)
    if figures:
        from .figures import run_figures

        run_figures(run.time, series, analysis, run.path)
    return series, analysis


def analyze_main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="python -m tibm analyze",
                                description="Orbit class, tumbles and spectra of saved runs.")
    p.add_argument("run_dirs", nargs="+", type=Path)
    p.add_argument("--combined", type=Path, default=DEFAULT_COMBINED,
                   help=f"folder for the figures across runs (two or more runs; default {DEFAULT_COMBINED})")
    p.add_argument("--partial", action="store_true", help="analyse runs that did not reach t_end too")
    p.add_argument("--no-figures", action="store_true", help="analysis.json only")
    args = p.parse_args(argv)
    from ..io import RunFolderError
    from .tumbling import output_turn_warnings

    try:
        runs = [load_for_analysis(d, args.partial) for d in args.run_dirs]
    except RunFolderError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    done = []
    for run in runs:
        series, analysis = analyze_loaded(run, figures=not args.no_figures)
        done.append((run.time, series, analysis))
        print(f"[tibm analyze] {run.path}: " + "; ".join(
            f"{f['name']} {f['orbit_class']}, {f['tumbles']['count']} tumble{'' if f['tumbles']['count'] == 1 else 's'}"
            for f in analysis["filaments"]))  # the result: on stdout
        for line in output_turn_warnings(analysis):
            print(f"[tibm analyze] warning: {run.path}: {line}", file=sys.stderr)
    if len(done) > 1 and not args.no_figures:
        from .figures import combined_figures

        written = combined_figures(done, args.combined)
        print(f"[tibm analyze] combined figures -> {args.combined} ({len(written)} files)")
    return 0

