"""The study tier on the default model against the grid twice as fine (the acceptance of
:mod:`tibm.study.uncertainty`), and the grid uncertainty by class."""

from __future__ import annotations

from pathlib import Path

from .tables import table


def bench_acceptance(folders) -> dict | None:
    """The study tier (the first of ``folders``) against the grid twice as fine (the last) by the
    acceptance criteria, and, with the middle grid, the grid uncertainty of each measure by class
    (:mod:`tibm.study.uncertainty`); None before the sweeps have run."""
    from ..study.data import beam_width
    from ..study.uncertainty import acceptance, f1_measures, grid_cells, uncertainty_of

    folders = [Path(f) for f in folders]
    measured = [f1_measures(folder) for folder in folders]
    coarse, fine = measured[0], measured[-1]
    if not coarse or not fine:
        print(f"    acceptance: {folders[0]} or {folders[-1]} not there yet (run the sweeps first)", flush=True)
        return None
    width = beam_width(folders[0])
    out = {"coarse": folders[0].name, "fine": folders[-1].name, "width": width,
           "acceptance": acceptance(coarse, fine, width)}
    try:
        if all(measured):
            out["uncertainty"] = uncertainty_of(folders, list(zip(grid_cells(folders), measured)), width)
    except ValueError as exc:  # a sweep.json without its grid: the acceptance alone
        print(f"    grid uncertainty: {exc}", flush=True)
    a = out["acceptance"]
    print(f"    acceptance: {a['cases']} cases, class {a['class_agree']}, tumbles {a['tumbles_agree']}, outside the beam "
          f"model {len(a['outside'])}", flush=True)
    return out


def markdown_acceptance(acc: dict) -> list[str]:
    """The study tier's acceptance against the grid twice as fine, and the GCI by class."""
    from ..study.markdown import uncertainty_text
    from ..study.uncertainty import CLASS_MIN, MEASURE_NAMES, PEAK_ATOL_DEG, PEAK_SMALL_DEG, RTOL, TUMBLES_MIN

    a = acc["acceptance"]
    def cell(m, unit=" %", scale=100.0):
        if not m["compared"]:
            return "-"
        return f"{m['within']} of {m['compared']} (worst {scale * m['worst']:.2g}{unit})"

    rows = [f"| classes | {a['class_agree']} of {a['cases']} | >= {CLASS_MIN} of 24 |",
            f"| tumble counts | {a['tumbles_agree']} of {a['cases']} | >= {TUMBLES_MIN} of 24 |"]
    for name in ("first_tumble", "half_period", "aspect_ratio"):
        rows.append(f"| {MEASURE_NAMES[name]} | {cell(a[name]['relative'])} | within {100 * RTOL:g} % |")
    rows.append(f"| peak turning >= {PEAK_SMALL_DEG:g} deg | {cell(a['peak_turning']['relative'])} | within {100 * RTOL:g} % |")
    rows.append(f"| peak turning < {PEAK_SMALL_DEG:g} deg | {cell(a['peak_turning']['small'], ' deg', 1.0)} | "
                f"within {PEAK_ATOL_DEG:g} deg |")
    outside = ", ".join(f"({L:g}, {G:g}, {Kb:g})" for L, G, Kb in a["outside"]) or "none"
    md = table(f"The study tier on the default model against the grid twice as fine ({acc['coarse']} against "
                f"{acc['fine']})",
                f"F1 of the check cases. The continuous measures are compared on the cases inside the beam model "
                f"(bending length at least the width {acc['width']:g}); outside it, (L, G, Kb) = {outside}.",
                ["measure", "agree", "criterion"], rows)
    failing = [(MEASURE_NAMES[n], f) for n in MEASURE_NAMES for kind in a[n].values() for f in kind["failing"]]
    if failing:
        md += ["Outside the criterion: " + "; ".join(
            f"{name} at (L, G, Kb) = ({f['case'][0]:g}, {f['case'][1]:g}, {f['case'][2]:g}): {f['study']:.4g} against "
            f"{f['fine']:.4g}" for name, f in failing) + ".", ""]
    if acc.get("uncertainty"):
        md += ["## Grid uncertainty of the study tier by class\n", uncertainty_text(acc["uncertainty"]).strip() + "\n"]
    return md
