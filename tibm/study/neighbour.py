"""The study's sections on the pair's interaction: what the neighbour changes against the
filament alone (``--alone``: classes, tumbles, rates, by block and length, with the paper's
claim on L ~ 0.2, G ~ 32) and, for an arrangement sweep, the classes over the arrangement.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from ..analysis import dataset
from ..analysis.orbits import CLASSES
from .data import number, rounded
from .claims import interaction_counts
from .markdown import kb_cell, md_image, median_shift, plural, share
from .statistics import NEAR_RIGID, block_test, differs


def neighbour_section(pairs: list[dict], map_path: Path | None, out: Path, name: str, alone_dir: Path,
                      outside=frozenset()) -> str:
    """The report's section on what the neighbour changes, every number computed from ``pairs``
    (:func:`tibm.study.data.neighbour_pairs`); ``map_path``: the neighbour map drawn from them;
    the cases of ``outside`` (outside the beam model) marked where they are named."""
    md = [f"\n## The neighbour's effect ({name} against the same filament alone)\n\n",
          f"The isolation baseline `{Path(alone_dir).as_posix()}` runs each (L, G, Kb) case with one filament alone "
          f"in the same channel, at F1's place, on the same grid and time step. Matched cases: {len(pairs)}.\n\n"]
    if not pairs:
        return "".join(md) + "No case of this sweep is in the isolation sweep.\n"
    md.append(md_image(map_path, out, "neighbour map"))
    md.append(_neighbour_changes(pairs))
    md.append(_neighbour_blocks(pairs))
    md.append(_neighbour_rates(pairs, outside))
    md.append(_neighbour_classes(pairs, outside))
    md.append(_neighbour_by_length_and_claim(pairs, outside))
    return "".join(md)


def _neighbour_changes(pairs: list[dict]) -> str:
    """How often the neighbour changes the class and the tumble count, and of which kind."""
    from ..ml.evaluate import wilson_interval

    n = len(pairs)
    changed = [p for p in pairs if p["class_pair"] != p["class_alone"]]
    tumbles = [p for p in pairs if p["tumbles_pair"] != p["tumbles_alone"]]
    lo, hi = wilson_interval(len(changed), n)
    md = [f"\nThe neighbour changes the orbit class in {len(changed)} of {plural(n, 'case')} "
          f"({100 * len(changed) / n:.0f} %, 95 % Wilson interval [{100 * lo:.0f}, {100 * hi:.0f}] %) and the "
          f"tumble count in {len(tumbles)}."]
    # a complex orbit's tumble count is the measure most sensitive to the initial data: a 1e-4 deg
    # nudge of the initial angles moves some by one or two (docs/validation.md, "Accuracy of the
    # sweep tiers"), so changes of that kind are counted apart from the others
    by_one = [p for p in tumbles if p["class_pair"] == p["class_alone"] == "complex"
              and abs(number(p["tumbles_pair"]) - number(p["tumbles_alone"])) == 1]
    if tumbles:
        per_G = ", ".join(f"G = {G:g}: {sum(p['G'] == G for p in by_one)}" for G in sorted({p["G"] for p in by_one}))
        md.append(f" Of the tumble-count changes, {len(by_one)} {'is' if len(by_one) == 1 else 'are'} by one tumble "
                  f"in an orbit complex both beside its neighbour and alone{f' ({per_G})' if by_one else ''}, the "
                  "kind of change a nudge of the initial angles far below the discretisation error can also make; "
                  f"{len(tumbles) - len(by_one)} {'is' if len(tumbles) - len(by_one) == 1 else 'are'} of another kind.")
    return "".join(md)


def _neighbour_blocks(pairs: list[dict]) -> str:
    """The table by (G, L) block."""
    md = ["\n\n| G | L | cases | class changed | tumbles changed | median shift of the first tumble | "
          "median shift of the buckling time | median change of the peak turning (deg) | "
          "median ratio of the half period |\n|---|---|---|---|---|---|---|---|---|\n"]
    for G in sorted({p["G"] for p in pairs}):
        for L in sorted({p["L"] for p in pairs}):
            sub = [p for p in pairs if p["G"] == G and p["L"] == L]
            if not sub:
                continue
            classes, tumbles = (sum(p[f"{k}_pair"] != p[f"{k}_alone"] for p in sub) for k in ("class", "tumbles"))
            md.append(f"| {G:g} | {L:g} | {len(sub)} | {classes} | {tumbles} | "
                      f"{median_shift(p['first_tumble_pair'] - p['first_tumble_alone'] for p in sub)} | "
                      f"{median_shift(p['buckling_pair'] - p['buckling_alone'] for p in sub)} | "
                      f"{median_shift(p['peak_pair'] - p['peak_alone'] for p in sub)} | "
                      f"{_median_ratio(p['half_period_pair'] / p['half_period_alone'] for p in sub)} |\n")
    md.append("\nShifts are paired less alone (time in the flow's units), with the number of cases in which both "
              "runs have the event in brackets; a negative shift: the neighbour brings it earlier. The half period "
              "(the time of a half turn; for rigid and springy orbits the Jeffery fit's) beside the neighbour over "
              "that alone: above 1, the neighbour slows the rotation.\n")
    return "".join(md)


def _median_ratio(values) -> str:
    v = [x for x in values if np.isfinite(x)]
    return f"{np.median(v):.3g} ({len(v)})" if v else "-"


def _neighbour_rates(pairs: list[dict], outside=frozenset()) -> str:
    """By how much the neighbour slows or speeds the rotation where it changes a rigid or springy
    orbit's tumble count but not its class: a count over a fixed time moves by one when a tumble
    falls just past the end, so the half periods say what the counts cannot."""
    moved = [p for p in pairs if p["class_pair"] == p["class_alone"] and p["class_pair"] in NEAR_RIGID
             and p["tumbles_pair"] != p["tumbles_alone"] and np.isfinite(p["half_period_pair"] / p["half_period_alone"])]
    if not moved:
        return ""
    ratios = np.array([p["half_period_pair"] / p["half_period_alone"] for p in moved])
    return (f"\nIn the {plural(len(moved), 'rigid or springy case')} whose tumble count the neighbour changes (class "
            f"unchanged) the half period beside the neighbour is {ratios.min():.3g} to {ratios.max():.3g} times that alone "
            f"(median {np.median(ratios):.3g}): " + "; ".join(
                f"L = {p['L']:g}, G = {p['G']:g}, Kb = {kb_cell(p['L'], p['G'], p['Kb'], outside)}: "
                f"tumbles {p['tumbles_pair']} / {p['tumbles_alone']}, "
                f"G T/2 {p['G'] * p['half_period_pair']:.3g} / {p['G'] * p['half_period_alone']:.3g}" for p in moved) + ".\n")


def _neighbour_classes(pairs: list[dict], outside=frozenset()) -> str:
    """The classes beside the neighbour and alone, and the cases whose class it changes."""
    changed = [p for p in pairs if p["class_pair"] != p["class_alone"]]
    if not changed:
        return ""
    return ("\nClasses beside the neighbour / alone: " + ", ".join(
        f"{c} {sum(p['class_pair'] == c for p in pairs)} / {sum(p['class_alone'] == c for p in pairs)}"
        for c in CLASSES) + ". The changes, alone to beside the neighbour: " + ", ".join(
        f"{a} to {b} {k}" for (a, b), k in Counter((p["class_alone"], p["class_pair"]) for p in changed)
        .most_common()) + ".\n"
        "\nCases whose class the neighbour changes (paired / alone): "
        + "; ".join(f"L = {p['L']:g}, G = {p['G']:g}, Kb = {kb_cell(p['L'], p['G'], p['Kb'], outside)}: "
                    f"{p['class_pair']} / {p['class_alone']}"
                    for p in changed) + ".\n")


def _neighbour_by_length_and_claim(pairs: list[dict], outside=frozenset()) -> str:
    """The class changes by length, and the paper's claim about the L ~ 0.2, G ~ 32 block tested
    on the cases inside the beam model (:func:`tibm.study.claims.interaction_counts`)."""
    md = []
    lengths = sorted({p["L"] for p in pairs})
    if len(lengths) > 1:
        md.append("\nBy length, the class changes in " + "; ".join(
            f"{share(sum(p['class_pair'] != p['class_alone'] for p in pairs if p['L'] == L), sum(p['L'] == L for p in pairs))} "
            f"at L = {L:g}" for L in lengths) + " (95 % Wilson intervals).\n")
    claim = interaction_counts(pairs, outside)
    if claim:
        k, m, rest_k, rest_m = claim
        left = len(pairs) - m - rest_m
        md.append(f"\nThe paper concludes that F1 \"significantly impacts\" F2 at L ~ 0.2, G ~ 32. Here the neighbour "
                  f"changes the class in {k} of {plural(m, 'case')} of that block and in {rest_k} of {rest_m} elsewhere"
                  + (f" ({100 * k / m:.0f} % against {100 * rest_k / rest_m:.0f} %)" if rest_m else "")
                  + (f", {plural(left, 'case')} outside the beam model left out" if left else "") + ".")
        if rest_m:
            p_value = block_test(k, m, rest_k, rest_m)
            verdict = ("the block does not stand out" if p_value >= 0.05 else
                       f"the block stands out, with {'more' if k / m > rest_k / rest_m else 'fewer'} changes")
            md.append(f" With intervals: {share(k, m)} in the block, {share(rest_k, rest_m)} elsewhere; "
                      f"Fisher's exact test p = {p_value:.2g}: {verdict}.")
        md.append("\n")
    return "".join(md)


def arrangement_section(finished: list[dict], archive: dict) -> str:
    """F1 against F2 in each arrangement (the values of the arrangement columns that vary in the
    sweep, as F1's rows give them): the cases where their classes or tumble counts differ, and
    the least gap between them (near contacts flagged)."""
    from ..ml.evaluate import wilson_interval

    by_case: dict[str, dict] = {}
    for r in finished:
        by_case.setdefault(r["case_id"], {})[r["filament"]] = r
    cases = [v for v in by_case.values() if "F1" in v and "F2" in v and v["F1"].get("D") not in (None, "")]
    if not cases:
        return "\n## F1 against F2, by arrangement\n\nNo finished two-filament case.\n"
    def same_as_own(c):  # L_other equal to L in every case (equal filaments) says nothing
        own = {"L_other": "L", "Kb_other": "Kb"}.get(c)
        return own is not None and all(np.isclose(float(v["F1"][c]), float(v["F1"][own])) for v in cases)

    cols = [c for c in dataset.ARRANGEMENT_COLUMNS if len({rounded(v["F1"][c]) for v in cases}) > 1 and not same_as_own(c)]
    cols = cols or ["D"]
    md = ["\n## F1 against F2, by arrangement\n\n",
          "Arrangement columns as F1's rows give them (D and offset: F2's midpoint less F1's at t = 0, along and "
          "across the flow; `_other`: F2's value). F1 and F2 differ where their classes or tumble counts do; the "
          "least gap is over the run, in grid cells (a near contact: closer than the reach of the filaments' force "
          "envelopes, 2 cells for a 4-point kernel, the filament's width for a kernel of physical width).\n\n",
          "| " + " | ".join(cols) + " | cases | class differs | tumbles differ | near contacts | median least gap (cells) |\n"
          "|" + "---|" * (len(cols) + 5) + "\n"]
    groups: dict[tuple, list] = {}
    for v in cases:
        groups.setdefault(tuple(rounded(v["F1"][c]) for c in cols), []).append(v)
    for key, sub in sorted(groups.items()):
        pairs = [archive.get(v["F1"]["case_id"], (None, None, {}))[2].get("pair") for v in sub]
        gaps = [p["min_gap_cells"] for p in pairs if p]
        near = sum(1 for p in pairs if p and p["near_contact"])
        md.append("| " + " | ".join(f"{k:g}" for k in key) + f" | {len(sub)} | "
                  f"{sum(v['F1']['orbit_class'] != v['F2']['orbit_class'] for v in sub)} | "
                  f"{sum(str(v['F1']['tumbles']) != str(v['F2']['tumbles']) for v in sub)} | "
                  + (f"{near} | {np.median(gaps):.3g} |\n" if gaps else "- | - |\n"))
    for j, c in enumerate(cols):
        md.append(f"\nBy {c} alone (the share of cases whose F1 and F2 differ in class or tumble count, with its 95 % "
                  f"Wilson interval):\n\n| {c} | cases | differ | share |\n|---|---|---|---|\n")
        for value in sorted({k[j] for k in groups}):
            sub = [v for k, g in groups.items() if k[j] == value for v in g]
            k = sum(differs(v) for v in sub)
            lo, hi = wilson_interval(k, len(sub))
            md.append(f"| {value:g} | {len(sub)} | {k} | {100 * k / len(sub):.0f} % [{100 * lo:.0f}, {100 * hi:.0f}] |\n")
    differ = [v for v in cases if differs(v)]
    if differ:
        md.append("\nCases where F1 and F2 differ (class and tumbles, F1 / F2): "
                  + "; ".join(f"L = {v['F1']['L']:g}, G = {v['F1']['G']:g}, Kb = {v['F1']['Kb']:g}, "
                              + ", ".join(f"{c} = {rounded(v['F1'][c]):g}" for c in cols)
                              + f": {v['F1']['orbit_class']} {v['F1']['tumbles']} / {v['F2']['orbit_class']} "
                              f"{v['F2']['tumbles']}" for v in differ) + ".\n")
    return "".join(md)
