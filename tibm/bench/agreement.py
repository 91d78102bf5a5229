"""Section ``agreement``: each sweep tier's classes and tumbles against finer settings, what
each change of model changed, the measures beside the counts, and the study tier's acceptance
(reads the committed sweeps under renders/sweep; not in the default sections)."""

from __future__ import annotations

from pathlib import Path

from ..analysis.dataset import DATASET_FILE
from ..analysis.orbits import CLASSES
from .acceptance import bench_acceptance, markdown_acceptance
from .comparisons import bench_agreement, bench_changes, bench_measures
from .section import Section
from .tables import table


# (label, the fast settings' datasets, the datasets of the finer settings), from the sweeps in
# scenes/paper_sweep.yaml, check_sweep.yaml and isolation_sweep.yaml; cases are matched by
# (L, G, Kb), so a check case the paper sweep has run at the same tier is read from there
# (check_sweep.yaml's cases are the paper sweep's, on the same tiers)
# The comparisons of the agreement section, by sweep folder under SWEEP_ROOT (the committed
# sweeps): (label, the fast settings' folders, the finer settings' folders[, the filaments])
SWEEP_ROOT = Path("renders/sweep")
AGREEMENT = (
    ("quick tier: dt = 2e-4 against dt / 4 (256x64)", ("check-quick", "paper-quick"), ("check-quick_ref",)),
    ("quick tier: dt = 2e-4 against the same with both initial angles 1e-4 deg off (256x64)",
     ("check-quick", "paper-quick"), ("check-quick_perturbed",)),
    ("the quick grid at dt = 4e-4 against dt / 4 (256x64)", ("check-quick_dt4e-4",), ("check-quick_dt4e-4_ref",)),
    ("full tier: dt = 1e-4 against dt / 4 (512x128)", ("check-full", "paper-full"), ("check-full_ref",)),
    ("quick tier against full tier", ("paper-quick",), ("paper-full",)),
    ("isolation sweep (one filament): quick tier against full tier", ("isolation-quick",), ("isolation-full",)),
    # in the arrangement and asymmetry sweeps F1 and F2 differ, so both are compared, matched by
    # their arrangement too (the pairs of scenes/offset_sweep.yaml, D = 0.3 and 0.6 with offsets
    # 0.02 and 0.05, are cases of scenes/arrangement_sweep.yaml)
    ("arrangement sweep, F1 and F2: the quick grid at dt = 4e-4 against 2e-4 (256x64)",
     ("arrangement-quick_dt4e-4",), ("arrangement-quick",), ("F1", "F2")),
    ("asymmetry sweep, F1 and F2: the quick grid at dt = 4e-4 against 2e-4 (256x64)",
     ("asymmetry-quick_dt4e-4",), ("asymmetry-quick",), ("F1", "F2")),
    ("offset pairs, F1 and F2: quick tier against full tier", ("arrangement-quick",), ("offset-full",), ("F1", "F2")),
    # the study tier (the Gaussian filament 0.016 wide, 512x128, dt = 6.25e-4) on check_sweep.yaml's cases
    ("study tier: 512x128 against 1024x256 (the same width and dt)", ("paper-study",), ("check-study_fine",)),
    ("study tier: dt = 6.25e-4 against dt / 4 (512x128)", ("paper-study",), ("check-study_ref",)),
    ("study tier: against both initial angles 1e-3 deg off", ("paper-study",), ("check-study_perturbed",)),
    # the study tier on the default model, the filament with a cross-section, on grids 1.5 and 2 times as fine
    ("study tier, the cross-section: 512x128 against 768x192", ("paper-study_rotlet",), ("check-study_rotlet_768",)),
    ("study tier, the cross-section: 512x128 against 1024x256", ("paper-study_rotlet",), ("check-study_rotlet_fine",)),
    ("study tier, the cross-section: dt = 6.25e-4 against dt / 2 (512x128)", ("paper-study_rotlet",),
     ("paper-study_rotlet_dt2",)),
    ("study tier, the cross-section: against both initial angles 1e-3 deg off", ("paper-study_rotlet",),
     ("paper-study_rotlet_perturbed",)),
    # what the filament of physical width changes in the arrangement sweep: the grid-set width's
    # quick tier and the full tier's offset pairs against the study tier
    ("arrangement sweep, F1 and F2: quick tier against study tier", ("arrangement-quick",), ("arrangement-study",),
     ("F1", "F2")),
    ("offset pairs, F1 and F2: full tier against study tier", ("offset-full",), ("arrangement-study",), ("F1", "F2")),
    # and what the cross-section changes in it: the force-only points against the default model
    ("arrangement sweep, F1 and F2: force-only points against the cross-section (study tier)", ("arrangement-study",),
     ("arrangement-study_rotlet",), ("F1", "F2")),
)
# the same comparisons in the measures beside the counts (F1; dataset.csv's peak turning and
# series.h5's first tumble, Jeffery r_e and buckling time): (label, fast folder, fine folder)
MEASURES = (
    ("study tier: 512x128 against 1024x256", "paper-study", "check-study_fine"),
    ("study tier: dt = 6.25e-4 against dt / 4", "paper-study", "check-study_ref"),
    ("study tier: against both initial angles 1e-3 deg off", "paper-study", "check-study_perturbed"),
    ("study tier: force-only points against the cross-section", "paper-study", "paper-study_rotlet"),
    ("study tier, the cross-section: dt = 6.25e-4 against dt / 2", "paper-study_rotlet", "paper-study_rotlet_dt2"),
    ("study tier, the cross-section: against both initial angles 1e-3 deg off", "paper-study_rotlet",
     "paper-study_rotlet_perturbed"),
)
# the study tier on the default model and its check cases on two finer grids: the grids of the
# grid convergence index, coarse to fine; the acceptance (tibm.study.uncertainty) is the first
# against the last, twice as fine
CHECK_GRIDS = ("paper-study_rotlet", "check-study_rotlet_768", "check-study_rotlet_fine")
# (label, the folder before, the folder after): what the converged step and the peskin4 kernel
# changed against the sweeps made with ib.coupling: damped and ib.delta: cosine4 (kept in the
# *-damped folders), and what the filament of physical width changed
CHANGES = (
    ("quick tier", "paper-quick-damped", "paper-quick"),
    ("full tier", "paper-full-damped", "paper-full"),
    # the filament of physical width against the grid's: the study tier against the full tier
    ("study tier against full tier", "paper-full", "paper-study"),
    # the default model against the material line it replaced: the cross-section's torques on
    # the same study tier (the force-only points of paper-study against paper-study_rotlet)
    ("study tier: the cross-section against force-only points", "paper-study", "paper-study_rotlet"),
)

# the neighbour's effect under the material line and under the default model, as a change from
# the filament alone (the isolation sweep) to the same filament beside its neighbour (the paper
# sweep): (label, the alone folder, the pair's folder)
NEIGHBOUR = (
    ("study tier, force-only points", "isolation-study", "paper-study"),
    ("study tier, the cross-section", "isolation-study_rotlet", "paper-study_rotlet"),
)


def _datasets(folders) -> tuple[Path, ...]:
    """The dataset.csv of each sweep folder named (under SWEEP_ROOT)."""
    return tuple(SWEEP_ROOT / name / DATASET_FILE for name in folders)


def run(args) -> dict:
    agreement = [(label, _datasets(fast), _datasets(fine), *rest) for label, fast, fine, *rest in AGREEMENT]
    changes = [(label, *_datasets((before, after))) for label, before, after in CHANGES]
    measures = [(label, SWEEP_ROOT / fast, SWEEP_ROOT / fine) for label, fast, fine in MEASURES]
    accepted = bench_acceptance([SWEEP_ROOT / folder for folder in CHECK_GRIDS])
    neighbour = [(label, *_datasets((alone, pair))) for label, alone, pair in NEIGHBOUR]
    return {"rows": bench_agreement(agreement), "changes": bench_changes(changes), "measures": bench_measures(measures),
            "neighbour": bench_changes(neighbour),
            **({"acceptance": accepted} if accepted else {})}


def markdown(sec: dict) -> list[str]:
    md: list[str] = []
    md += table(f"Accuracy of the sweep tiers ({sec['date']})",
                 "Orbit class and tumble count of F1 (F2 is the same in every case of the paper's arrangement; "
                 "both where they differ) against finer runs of the same cases (t = 3), from the sweeps' dataset.csv.",
                 ["comparison", "cases", "class agrees", "tumbles agree",
                  "cases that differ (L, G, Kb[, the arrangement, filament]: fast / fine)"],
                 [f"| {r['comparison']} | {r['cases']} | {r['class_agree']} | {r['tumbles_agree']} | "
                  + ("; ".join(f"{d['L']:g}, {d['G']:g}, {d['Kb']:g}"
                               + ("".join(f", {c} {v:g}" for c, v in d["arrangement"].items())
                                  + f", {d['filament']}" if "arrangement" in d else "")
                               + f": {d['fast'][0]} {d['fast'][1]} / {d['fine'][0]} {d['fine'][1]}"
                               for d in r["differ"]) or "none") + " |"
                  for r in sec["rows"]])
    split = [r for r in sec["rows"] if "pairs" in r]
    if split:
        md += table("Whether F1 and F2 differ, across tiers",
                     "Pairs in which F1 and F2 differ in class or tumble count, with the fast and the fine "
                     "settings, and the pairs of which both give the same verdict.",
                     ["comparison", "pairs", "differ (fast)", "differ (fine)", "same verdict"],
                     [f"| {r['comparison']} | {r['pairs']} | {r['split_fast']} | {r['split_fine']} | "
                      f"{r['split_agree']} |" for r in split])
    if sec.get("changes"):
        md += table("What the converged step, the physical width and the cross-section changed",
                     "F1's class and tumble count, before -> after: on the quick and full tiers the defaults "
                     "(implicit coupling, peskin4) against the same cases made with `ib.coupling: damped` and "
                     "`ib.delta: cosine4`; on the study tier the filament 0.016 wide (Gaussian kernel, dt = "
                     "6.25e-4) against the full tier's grid-set width (peskin4, dt = 1e-4), and the filament with "
                     "a cross-section (the default model) against the same filament of force-only points.",
                     ["tier", "cases", "class changed", "tumbles changed",
                      *CLASSES, "changed cases (L, G, Kb: before / after)"],
                     [_change_cells(r) + " | "
                      + ("; ".join(f"{d['L']:g}, {d['G']:g}, {d['Kb']:g}: {d['before'][0]} {d['before'][1]} / "
                                   f"{d['after'][0]} {d['after'][1]}" for d in r["changed"]) or "none") + " |"
                      for r in sec["changes"]])
    if sec.get("measures"):
        def cell(m: dict) -> str:
            notes = ([f"max {100 * m['max_rel']:.2g} %"] if m["max_rel"] is not None else []) + (
                [f"median ratio {m['median_ratio']:.3g}"] if m.get("median_ratio") is not None else [])
            return f"{m['within']} of {m['compared']}" + (f" ({', '.join(notes)})" if notes else "")
        md += table("The measures beside the counts",
                     f"F1's peak turning, first tumble time, half period (the Jeffery fit's for rigid and springy "
                     f"orbits, else the mean time between tumbles), fitted Jeffery r_e (both at the fit's bound agree) and "
                     f"buckling time, fast against fine: the cases within {100 * sec['measures'][0]['rtol']:g} % of each "
                     "other, of those where both have the measure, the largest difference and the median ratio fast / "
                     "fine.",
                     ["comparison", "cases", "peak turning", "first tumble", "half period", "r_e", "buckling time"],
                     [f"| {r['comparison']} | {r['cases']} | {cell(r['peak_turning'])} | {cell(r['first_tumble'])} | "
                      f"{cell(r['half_period']) if 'half_period' in r else '-'} | {cell(r['aspect_ratio'])} | "
                      f"{cell(r['buckling'])} |" for r in sec["measures"]])
    if sec.get("neighbour"):
        md += table("The neighbour's effect under each filament model",
                    "F1 alone in the channel (the isolation sweep) -> beside its neighbour (the paper sweep), on the "
                    "same tier: the cases in which the neighbour changes its class or its tumble count, and the "
                    "cases of each class alone -> beside the neighbour.",
                    ["filament model", "cases", "class changed by the neighbour", "tumbles changed by the neighbour",
                     *CLASSES],
                    [_change_cells(r) + " |" for r in sec["neighbour"]])
    if sec.get("acceptance"):
        md += markdown_acceptance(sec["acceptance"])
    return md


SECTION = Section("each sweep tier's classes and tumbles against dt / 4 and the other tier (reads the "
                  "committed sweeps)", run, markdown, default=False)


def _change_cells(r: dict) -> str:
    """A change row's first cells (bench_changes): label, cases, class and tumble changes, and the
    cases of each class before -> after."""
    return (f"| {r['tier']} | {r['cases']} | {r['class_changed']} | {r['tumbles_changed']} | "
            + " | ".join(f"{r['before'][c]} -> {r['after'][c]}" for c in CLASSES))
