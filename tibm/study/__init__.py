"""``python -m tibm study SWEEP_DIR``: the paper's results regenerated from a sweep, as one report.

Reads the sweep folder's dataset.csv and series.h5 (``python -m tibm sweep`` wrote them; both are
committed for the shipped sweeps, so no case folder is needed) and writes ``SWEEP_DIR/report/``
(or --out): ``report.md`` with

* orbit-class maps for F1 and F2 over G, L and Kb (Figs. 3-4);
* time at each inclination for near-rigid and complex filaments at G = 8, 16, 32 (Figs. 7-8);
* inclination against time for G = 32, Kb = 0.05 and three lengths (Figs. 9-10) and for
  L = 0.1, Kb = 0.025 and three shear rates (Figs. 11-12);
* FFT and spectrograms at L = 0.3 over G (Figs. 13-14) and, per G, a c-shape beside a complex
  case (Figs. 15-17);
* the ML stage (:mod:`tibm.ml.report`): Table 2 and Figs. 19-21 beside the paper's numbers, and
  the honest evaluation;
* a short discussion whose numbers are computed from the data.

Cases the paper's figures name but the sweep lacks are skipped with a note in the report. Where
every case's filaments have identical results (a symmetric set-up) the report shows one filament
and says so. With ``--alone ISOLATION_DIR`` (``scenes/isolation_sweep.yaml``'s folder) it adds the
neighbour's effect: each case's filament against the same filament alone. With ``--screen
SCREEN_DIR`` (repeatable: the same cases under a 1e-3 deg nudge or half the dt) it adds the
sensitive outcomes, and with ``--ensemble ENSEMBLE_DIR`` their class probabilities; the ML stage
then trains on the ensembles' majority classes (:mod:`.ensemble`). With ``--grids FINER_DIR
FINEST_DIR`` (the check cases on two finer grids) every continuous number of the measures' table
carries its grid uncertainty (:mod:`.uncertainty`).

A sweep whose arrangement columns vary (``scenes/arrangement_sweep.yaml``) gets the interaction
report instead: F1 against F2 by arrangement (D, offset), with the least gap between them, and
the honest protocol with and without the arrangement inputs (:mod:`tibm.ml.interaction`).

The parts: :mod:`.data` reads the sweep folder, :mod:`.statistics` computes, :mod:`.figures`
draws, :mod:`.markdown` writes each section's text and :mod:`.report` puts them together.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .report import build_interaction_report, build_report

EXIT_BAD_INPUT = 2

__all__ = ["build_report", "build_interaction_report", "report", "main"]


def report(sweep_dir, *, out=None, alone=None, screens=(), ensemble=None, repeats: int = 2, grids=()) -> Path:
    """The study report of a sweep folder (``tibm.study.report`` from Python, ``python -m tibm
    study`` from the command line): report.md and its figures in ``out`` (default
    SWEEP_DIR/report); returns report.md's path. A sweep over arrangements gets the interaction
    report, which takes no ``alone``, ``screens``, ``ensemble`` or ``grids``. ValueError, with the command
    line's message, for a folder or an option that cannot be used."""
    from ..ml.interaction import arrangement_inputs

    sweep_dir = Path(sweep_dir)
    out = Path(out) if out is not None else sweep_dir / "report"
    screens = [Path(d) for d in screens]
    if (sweep_dir / "dataset.csv").exists() and arrangement_inputs(sweep_dir / "dataset.csv"):
        given = [f"--{k} {v}" for k, v in (("alone", alone), ("screen", screens[0] if screens else None),
                                           ("ensemble", ensemble), ("grids", grids[0] if grids else None))
                 if v is not None]
        if given:  # the isolation baseline, screens and ensembles are per (L, G, Kb) of the paper's arrangement
            raise ValueError(f"{given[0]}: {sweep_dir} is a sweep over arrangements; the neighbour's effect and "
                             "the sensitive outcomes are measured on a sweep of the paper's arrangement "
                             "(scenes/paper_sweep.yaml)")
        return build_interaction_report(sweep_dir, out, repeats)
    return build_report(sweep_dir, out, repeats, alone, screens, ensemble, [Path(g) for g in grids])


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="python -m tibm study", description="The paper's results from a sweep.")
    p.add_argument("sweep_dir", type=Path)
    p.add_argument("--out", type=Path, help="report folder (default: SWEEP_DIR/report)")
    p.add_argument("--repeats", type=int, default=2, help="repeats of the nested CV (default 2)")
    p.add_argument("--alone", type=Path, metavar="ISOLATION_DIR",
                   help="an isolation sweep's folder (scenes/isolation_sweep.yaml): adds the neighbour's effect")
    p.add_argument("--screen", type=Path, action="append", default=[], metavar="SCREEN_DIR",
                   help="the same cases under a nudge or a finer dt (paper_sweep.yaml's tiers study_perturbed, "
                        "study_dt2); repeatable: adds the sensitive outcomes")
    p.add_argument("--ensemble", type=Path, metavar="ENSEMBLE_DIR",
                   help="the ensemble sweep's folder (its grid: the report's section \"Sensitive outcomes\"): the "
                        "sensitive cases' class probabilities; the ML stage trains on their majority class")
    p.add_argument("--grids", type=Path, nargs=2, default=(), metavar=("FINER_DIR", "FINEST_DIR"),
                   help="the check cases on two finer grids (check_sweep.yaml's tiers study_rotlet_768, "
                        "study_rotlet_fine): the grid uncertainty of the continuous numbers")
    args = p.parse_args(argv)
    try:
        report(args.sweep_dir, out=args.out, alone=args.alone, screens=args.screen, ensemble=args.ensemble,
               repeats=args.repeats, grids=args.grids)
    except ValueError as exc:
        print(f"error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return 0
