"""The study's markdown: each section of report.md as text, from the data, statistics and the
figures already drawn (paths in, text out)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from ..analysis import dataset
from ..analysis.orbits import CLASSES
from ..analysis.spectra import BAND_LEVEL, BAND_LEVELS, band_counts
from ..analysis.tumbling import JEFFERY_MAX_ASPECT_RATIO
from ..geometry import bending_length
from .data import number, rounded
from .statistics import (BUCKLED, LINEAR_PHI_C, LINEAR_PHI_S, NEAR_RIGID, PAPER_BANDS, PAPER_FIG2, PAPER_ROTATIONS, PAPER_SPAN,
                         block_test, differs, jeffery_aspect_ratio, median_or_nan)


def md_image(path: Path, base: Path, alt: str) -> str:
    return f"![{alt}]({path.relative_to(base).as_posix()})\n"


def plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def cases(keys) -> str:
    """(L, G, Kb) triples as "(0.1, 16, 1), (0.1, 32, 1)"."""
    return ", ".join(f"({a:g}, {b:g}, {c:g})" for a, b, c in keys)


OUTSIDE_MARK = " ×"  # after Kb in a table: the case is outside the beam model (outside_section)


def kb_cell(L: float, G: float, Kb: float, outside=frozenset()) -> str:
    """Kb as a table cell, marked where (L, G, Kb) is outside the beam model."""
    return f"{Kb:g}" + (OUTSIDE_MARK if any(np.allclose((L, G, Kb), k) for k in outside) else "")


def outside_section(finished: list[dict], shown: list[str], name: dict, outside: set, width: float | None) -> str:
    """The one place the cases outside the beam model are listed, with their numbers."""
    if width is None:
        return ""
    md = ["\n## Cases outside the beam model\n\n"]
    if not outside:
        md.append(f"Every finished case has a bending length (Kb / mu G)^(1/3) of at least the filament's width "
                  f"w = {width:g}: the beam model holds throughout.\n")
        return "".join(md)
    md.append(f"{plural(len(outside), 'case')} of {len({r['case_id'] for r in finished})} have a bending length "
              f"l_b = (Kb / mu G)^(1/3) below the filament's width w = {width:g}. There the viscous stress strains the "
              "cross-section by more than the bending resists (a beam with bending energy alone does not describe "
              "it), and the shapes sharpen with each refinement of the grid instead of converging. They are listed "
              f"here with their numbers, marked{OUTSIDE_MARK} after Kb in every table and crossed in every map, and "
              "no claim below is drawn from them.\n\n")
    md.append("| L | G | Kb | l_b / w | filament | class | tumbles | peak turning (deg) |\n|---|---|---|---|---|---|---|---|\n")
    for r in sorted((r for r in finished if r["filament"] in shown and (r["L"], r["G"], r["Kb"]) in outside),
                    key=lambda r: (r["L"], r["G"], r["Kb"], r["filament"])):
        l_b = bending_length(r["Kb"], float(r["mu"]), r["G"])
        md.append(f"| {r['L']:g} | {r['G']:g} | {r['Kb']:g} | {l_b / width:.2f} | {name[r['filament']]} | "
                  f"{r['orbit_class']} | {r['tumbles']} | {number(r.get('peak_turning_deg')):.3g} |\n")
    return "".join(md)


def fmt_r(r: float) -> str:
    return "none (faster than any Jeffery orbit)" if np.isnan(r) else f"{r:.2f}"


def against_paper_best(accuracy: float, low: float, high: float, best: float = 0.889) -> str:
    """Our accuracy with its interval against the paper's best KNN accuracy (on its own data)."""
    where = ("above" if low > best else "below" if high < best else
             "not clearly above" if accuracy > best else "not clearly below" if accuracy < best else "level with")
    return f"{where} the paper's best ({best:.3f}, on the paper's data) once its interval is counted"


def median_shift(values) -> str:
    v = [x for x in values if np.isfinite(x)]
    return f"{np.median(v):+.3g} ({len(v)})" if v else "-"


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
    table, blocks = _neighbour_blocks(pairs)
    md.append(table)
    md.append(_neighbour_rates(pairs, outside))
    md.append(_neighbour_classes(pairs, outside))
    md.append(_neighbour_by_length_and_claim(pairs, blocks))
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


def _neighbour_blocks(pairs: list[dict]) -> tuple[str, dict]:
    """The table by (G, L) block, and each block's (class changes, cases)."""
    md = ["\n\n| G | L | cases | class changed | tumbles changed | median shift of the first tumble | "
          "median shift of the buckling time | median change of the peak turning (deg) | "
          "median ratio of the half period |\n|---|---|---|---|---|---|---|---|---|\n"]
    blocks = {}
    for G in sorted({p["G"] for p in pairs}):
        for L in sorted({p["L"] for p in pairs}):
            sub = [p for p in pairs if p["G"] == G and p["L"] == L]
            if not sub:
                continue
            k = sum(p["class_pair"] != p["class_alone"] for p in sub)
            blocks[(G, L)] = (k, len(sub))
            md.append(f"| {G:g} | {L:g} | {len(sub)} | {k} | {sum(p['tumbles_pair'] != p['tumbles_alone'] for p in sub)} | "
                      f"{median_shift(p['first_tumble_pair'] - p['first_tumble_alone'] for p in sub)} | "
                      f"{median_shift(p['buckling_pair'] - p['buckling_alone'] for p in sub)} | "
                      f"{median_shift(p['peak_pair'] - p['peak_alone'] for p in sub)} | "
                      f"{_median_ratio(p['half_period_pair'] / p['half_period_alone'] for p in sub)} |\n")
    md.append("\nShifts are paired less alone (time in the flow's units), with the number of cases in which both "
              "runs have the event in brackets; a negative shift: the neighbour brings it earlier. The half period "
              "(the time of a half turn; for rigid and springy orbits the Jeffery fit's) beside the neighbour over "
              "that alone: above 1, the neighbour slows the rotation.\n")
    return "".join(md), blocks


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


def continuous_section(measures: dict[tuple, dict], maps: list[Path], out: Path, name: str, outside=frozenset(),
                       uncertainty: dict | None = None) -> str:
    """The measures beside the counts (statistics.continuous_measures), maps and a table by (G, L)
    block: medians over the block's cases inside the beam model (``outside`` left out), each with
    its grid uncertainty where ``uncertainty`` (uncertainty.sweep_uncertainty) gives one."""
    md = [f"\n## Beside the counts: first tumble, half period, buckling ({name})\n\n",
          "A count of tumbles over the run cannot tell a slower rotation from a tumble falling just past the end, "
          "and a class from a shape at the edge of its class. Per case, from series.h5: the time of the first "
          "tumble, shown as G t (a material line starting at -a passes the vertical at G t = cot a, 11.4 from "
          "-5 deg); the half period T/2, the time of a half turn (for rigid and springy orbits the Jeffery fit's "
          "pi (r_e + 1/r_e) / G, which one tumble already fixes; for the others the mean time between tumbles, "
          "where there are two or more), shown as G T/2 (a Jeffery rod of aspect ratio r_e has "
          "G T/2 = pi (r_e + 1/r_e); a fit at its bound, r_e = 1000, is a material line's orbit: one tumble, then "
          "alignment, no period); the fitted r_e; and the buckling time, "
          "the first output bent past the springy limit. Blank: the measure does not apply.\n\n"]
    md.extend(md_image(p, out, p.stem.replace("_", " ")) for p in maps)
    if uncertainty:
        md.append(uncertainty_text(uncertainty))
    md.append("\n| G | L | cases | median G t of the first tumble | median G T/2 | median r_e (rigid, springy) | buckled "
              "| median buckling time |\n|---|---|---|---|---|---|---|---|\n")
    fmt = lambda v: "-" if not np.isfinite(v) else f"{v:.3g}"  # noqa: E731
    bound = lambda v: f">= {JEFFERY_MAX_ASPECT_RATIO:g} (bound)" if v >= 0.99 * JEFFERY_MAX_ASPECT_RATIO else fmt(v)  # noqa: E731

    def pm(sub, key, text):  # the value with the largest grid uncertainty of the classes it is the median of
        if not uncertainty or text == "-" or "bound" in text:
            return text
        classes = {m["class"] for m in sub if np.isfinite(m[key])}
        per = [uncertainty["by_class"].get(c, {}).get(key) for c in classes]
        if not per or None in per:
            return f"{text} (no grid estimate)"
        return f"{text} ± {100 * max(g['gci'] for g in per):.2g} %"

    for G in sorted({k[1] for k in measures}):
        for L in sorted({k[0] for k in measures}):
            block = [k for k in measures if k[1] == G and k[0] == L]
            sub = [measures[k] for k in block if k not in outside]
            left = len(block) - len(sub)
            if not block:
                continue
            bent = [m["buckling"] for m in sub if np.isfinite(m["buckling"])]
            first = fmt(G * median_or_nan(m['first_tumble'] for m in sub))
            half = fmt(G * median_or_nan(m['half_period'] for m in sub))
            r_e = bound(median_or_nan(m['aspect_ratio'] for m in sub))
            md.append(f"| {G:g} | {L:g} | {len(sub)}" + (f" (and {left} outside the model)" if left else "")
                      + f" | {pm(sub, 'first_tumble', first)} | {pm(sub, 'half_period', half)} | "
                      f"{pm(sub, 'aspect_ratio', r_e)} | {len(bent)} | {fmt(median_or_nan(bent))} |\n")
    return "".join(md)


def uncertainty_text(uncertainty: dict) -> str:
    """What the ± of the study's continuous numbers are, and their values by class
    (:func:`tibm.study.uncertainty.uncertainty_of`)."""
    from .uncertainty import MEASURE_NAMES as names

    rows = [f"| {c} | " + " | ".join(f"{100 * per[n]['gci']:.2g} % ({per[n]['cases']})" if n in per else "-"
                                     for n in names) + " |\n" for c, per in uncertainty["by_class"].items()]
    order = lambda v: f"{np.median(v):.2g} ({len(v)})" if v else "-"  # noqa: E731
    return ("\nGrid uncertainty: Roache's grid convergence index of each measure (F_s = 1.25 at the observed order, at "
            "most 2; 3 at order 2 where the grids do not converge monotonically), from the "
            f"{plural(uncertainty['cases'], 'check case')} run on " + ", ".join(uncertainty["grids"])
            + "; a measure's uncertainty in a class is the largest over that class's check cases inside the beam "
            "model (in brackets: how many), and a number below carries the largest of the classes it is taken over "
            "(\"no grid estimate\": a class without such a check case). The median observed order (of the cases "
            "with one): " + ", ".join(f"{names[n]} {order(v)}" for n, v in uncertainty["orders"].items())
            + ".\n\n| class | " + " | ".join(names.values()) + " |\n|---|" + "---|" * len(names) + "\n" + "".join(rows))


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


def _share(k: int, m: int) -> str:
    """k of m with the share and its 95 % Wilson interval."""
    from ..ml.evaluate import wilson_interval

    lo, hi = wilson_interval(k, m)
    return f"{k} of {m} ({100 * k / m:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}])"


def _neighbour_by_length_and_claim(pairs: list[dict], blocks: dict) -> str:
    """The class changes by length, and the paper's claim about the L ~ 0.2, G ~ 32 block tested."""
    md = []
    n, changed = len(pairs), sum(p["class_pair"] != p["class_alone"] for p in pairs)
    lengths = sorted({p["L"] for p in pairs})
    if len(lengths) > 1:
        md.append("\nBy length, the class changes in " + "; ".join(
            f"{_share(sum(p['class_pair'] != p['class_alone'] for p in pairs if p['L'] == L), sum(p['L'] == L for p in pairs))} "
            f"at L = {L:g}" for L in lengths) + " (95 % Wilson intervals).\n")
    claim = next((v for k, v in blocks.items() if np.allclose(k, (32, 0.2))), None)
    if claim:
        k, m = claim
        rest_k, rest_m = changed - k, n - m
        md.append(f"\nThe paper concludes that F1 \"significantly impacts\" F2 at L ~ 0.2, G ~ 32. Here the neighbour "
                  f"changes the class in {k} of {plural(m, 'case')} of that block and in {rest_k} of {rest_m} elsewhere"
                  + (f" ({100 * k / m:.0f} % against {100 * rest_k / rest_m:.0f} %)" if rest_m else "") + ".")
        if rest_m:
            p_value = block_test(k, m, rest_k, rest_m)
            verdict = ("the block does not stand out" if p_value >= 0.05 else
                       f"the block stands out, with {'more' if k / m > rest_k / rest_m else 'fewer'} changes")
            md.append(f" With intervals: {_share(k, m)} in the block, {_share(rest_k, rest_m)} elsewhere; "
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


def tumbles_by_span(finished: list[dict], archive: dict, filament: str, keys) -> dict:
    """(L, G, Kb) -> the filament's tumbles by t = PAPER_SPAN, for the keys this sweep has archived."""
    out = {}
    for key in keys:
        r = next((r for r in finished if r["filament"] == filament and np.allclose((r["L"], r["G"], r["Kb"]), key)), None)
        entry = archive.get(r["case_id"]) if r else None
        a = next((f for f in entry[2]["filaments"] if f["name"] == filament), None) if entry else None
        if a:
            out[key] = sum(1 for t in a["tumbles"]["times"] if t <= PAPER_SPAN)
    return out


def band_counts_of(finished: list[dict], archive: dict, filament: str, keys) -> dict:
    """(L, G, Kb) -> the filament's energy-band counts over the run at spectra.BAND_LEVELS, for the
    keys this sweep has archived."""
    out = {}
    for key in keys:
        r = next((r for r in finished if r["filament"] == filament and np.allclose((r["L"], r["G"], r["Kb"]), key)), None)
        entry = archive.get(r["case_id"]) if r else None
        i = next((i for i, f in enumerate(entry[2]["filaments"]) if f["name"] == filament), None) if entry else None
        if i is not None:
            out[key] = band_counts(entry[0], entry[1][i]["end_to_end"])
    return out


def interaction_counts(pairs: list[dict], outside=frozenset()) -> tuple[int, int, int, int] | None:
    """The neighbour's class changes in the paper's L ~ 0.2, G ~ 32 block and elsewhere, over the
    cases inside the beam model: (changed in the block, its cases, changed elsewhere, cases
    elsewhere); None without such a block."""
    inside = [p for p in pairs if not any(np.allclose((p["L"], p["G"], p["Kb"]), o) for o in outside)]
    block = [p for p in inside if np.isclose(p["L"], 0.2) and np.isclose(p["G"], 32)]
    if not block:
        return None
    rest = [p for p in inside if p not in block]
    changed = lambda ps: sum(p["class_pair"] != p["class_alone"] for p in ps)  # noqa: E731
    return changed(block), len(block), changed(rest), len(rest)


def paper_comparison(finished: list[dict], archive: dict, shown: list[str], name: dict, outside=frozenset(),
                     interaction: tuple | None = None) -> str:
    """The paper's tumbling counts, buckling onset and class map against ours (markdown); the
    cases of ``outside`` (outside the beam model) marked, and no claim drawn from them;
    ``interaction`` (:func:`interaction_counts`, with an isolation sweep) judges the paper's
    claim that F1 acts on F2 at L ~ 0.2, G ~ 32."""
    f0 = shown[0]
    rows = {(r["L"], r["G"], r["Kb"]): r for r in finished if r["filament"] == f0}
    md = ["\n## Against the paper\n\n",
          f"Tumbling ({name[f0]}; Figs. 9-12). The paper counts rotations over t = {PAPER_SPAN:g} without saying "
          "whether a rotation is a half turn (the filament's direction reversed, our tumble) or a full one. A rigid "
          "rod's Jeffery orbit makes a half turn every pi (r_e + 1/r_e) / G; the last two columns give the aspect "
          "ratio r_e a Jeffery orbit needs to make the paper's count either way, beside the r_e fitted to our run "
          "(near-rigid classes only).\n\n",
          f"| L | G | Kb | our class | our tumbles by t = {PAPER_SPAN:g} | over the run | our fitted r_e | paper's count "
          "| r_e for the paper's count as half turns | as full turns |\n|---|---|---|---|---|---|---|---|---|---|\n"]
    counts = {}  # (L, G, Kb) -> our tumbles by t = PAPER_SPAN
    for (L, G, Kb), n in PAPER_ROTATIONS.items():
        r = next((v for k, v in rows.items() if np.allclose(k, (L, G, Kb))), None)
        if r is None:
            md.append(f"| {L:g} | {G:g} | {kb_cell(L, G, Kb, outside)} | no finished case | | | | {n} | "
                      f"{fmt_r(jeffery_aspect_ratio(G, n, PAPER_SPAN))} | {fmt_r(jeffery_aspect_ratio(G, 2 * n, PAPER_SPAN))} |\n")
            continue
        entry = archive.get(r["case_id"])
        a = next((f for f in entry[2]["filaments"] if f["name"] == f0), None) if entry else None
        by_span = sum(1 for t in a["tumbles"]["times"] if t <= PAPER_SPAN) if a else "not archived"
        fit = f"{a['jeffery']['aspect_ratio']:.2f}" if a and a.get("jeffery") else "-"
        md.append(f"| {L:g} | {G:g} | {kb_cell(L, G, Kb, outside)} | {r['orbit_class']} | {by_span} | {r['tumbles']} | {fit} | {n} | "
                  f"{fmt_r(jeffery_aspect_ratio(G, n, PAPER_SPAN))} | {fmt_r(jeffery_aspect_ratio(G, 2 * n, PAPER_SPAN))} |\n")
        if a:
            counts[L, G, Kb] = by_span

    md.append("\nBuckling onset: per (G, L), the largest phi = mu G L^3 / Kb whose filament stays unbuckled (rigid or "
              "springy) and the smallest that buckles (c-shape, s-shape or complex). For comparison: the paper's "
              "Fig. 2 cases, " + "; ".join(f"L = {L:g}, G = {G:g}, Kb = {Kb:g} (phi = {10 * G * L**3 / Kb:.3g}): {c}"
                                           for (L, G, Kb), c in PAPER_FIG2.items())
              + f"; and a linear estimate, the first shape mode of a straight line held at -45 deg in unbounded 2-D "
              f"Stokes shear unstable above phi = {LINEAR_PHI_C:g} (C) and {LINEAR_PHI_S:g} (S).\n\n"
              "| G | L | unbuckled up to phi | buckled from phi | buckled cases (of the Kb values) |\n|---|---|---|---|---|\n")
    Gs, Ls = sorted({k[1] for k in rows}), sorted({k[0] for k in rows})
    for G in Gs:
        for L in Ls:
            sub = [v for k, v in rows.items() if k[1] == G and k[0] == L]
            flat = [v["phi"] for v in sub if v["orbit_class"] not in BUCKLED]
            bent = [v["phi"] for v in sub if v["orbit_class"] in BUCKLED]
            md.append(f"| {G:g} | {L:g} | {max(flat):.3g} | " if flat else f"| {G:g} | {L:g} | - | ")
            md.append(f"{min(bent):.3g} | {len(bent)} of {len(sub)} |\n" if bent else f"- | 0 of {len(sub)} |\n")

    md.append("\nClass map by the paper's sub-groups (its Figs. 3-4 are read in nine blocks of shear rate and length; "
              "its text: the low-shear, short block is dominated by rigid orbits and the high-shear, long block by "
              "complex ones). Ours, the classes of each block over its Kb values:\n\n"
              "| G | L | " + " | ".join(CLASSES) + " | most common |\n|---|---|" + "---|" * (len(CLASSES) + 1) + "\n")
    for G in Gs:
        for L in Ls:
            sub = [v["orbit_class"] for k, v in rows.items() if k[1] == G and k[0] == L]
            block = [sub.count(c) for c in CLASSES]
            md.append(f"| {G:g} | {L:g} | " + " | ".join(str(c) for c in block)
                      + f" | {CLASSES[int(np.argmax(block))]} |\n")
    pair_keys = [(L, 32, 0.05) for L in (0.1, 0.2)]
    by_filament = {f: tumbles_by_span(finished, archive, f, pair_keys) for f in ("F1", "F2")}
    bands = {f: band_counts_of(finished, archive, f, BAND_KEYS) for f in ("F1", "F2")}
    md.append(paper_claims(rows, counts, outside, by_filament, interaction, bands))
    return "".join(md)


def _yes(holds: bool | None, outside: bool = False) -> str:
    """The verdict on a claim: holds, does not hold, outside the model (a case it rests on is
    outside the beam model), or no case (this sweep lacks one)."""
    return "outside the model" if outside else "no case" if holds is None else "holds" if holds else "does not hold"


def paper_claims(rows: dict, counts: dict, outside=frozenset(), by_filament: dict | None = None,
                 interaction: tuple | None = None, bands: dict | None = None) -> str:
    """The paper's claims one by one, against this sweep: (L, G, Kb) -> F1's row, and -> its
    tumbles by t = PAPER_SPAN. A count holds if ours equals the paper's read as half turns or as
    full turns (twice as many of ours); a trend holds if ours orders the cases the same way,
    strictly. A claim on cases outside the beam model (``outside``) is not judged; a claim on a
    block of cases is judged on its cases inside the model."""
    def lookup(table, key):
        return next((v for k, v in table.items() if np.allclose(k, key)), None)

    def out(keys):
        return any(np.allclose(k, o) for k in keys for o in outside)

    md = ["\nThe paper's claims, one by one, on this sweep:\n\n| the paper | this sweep | verdict |\n|---|---|---|\n"]
    for G, L, label in ((8, 0.1, "rigid"), (32, 0.3, "complex")):
        block = [k for k in rows if np.isclose(k[1], G) and np.isclose(k[0], L)]
        sub = [rows[k]["orbit_class"] for k in block if not out([k])]
        left = len(block) - len(sub)
        top = max(CLASSES, key=lambda c: (sub.count(c), -CLASSES.index(c))) if sub else None
        md.append(f"| G = {G:g}, L = {L:g} is mostly {label} (Figs. 3-4) | "
                  + (f"{top} most common, {label} {sub.count(label)} of {len(sub)}" if sub else "-")
                  + (f" (and {left} outside the model)" if left else "")
                  + f" | {_yes(top == label if sub else None, bool(block) and not sub)} |\n")
    for title, keys in (("rotations fall with length at G = 32, Kb = 0.05 (Figs. 9-10): at L = 0.1, 0.2, 0.3",
                         [(L, 32, 0.05) for L in (0.1, 0.2, 0.3)]),
                        ("rotations rise with shear rate at L = 0.1, Kb = 0.025 (Figs. 11-12): at G = 32, 16, 8",
                         [(0.1, G, 0.025) for G in (32, 16, 8)])):
        paper = [PAPER_ROTATIONS[k] for k in keys]
        ours = [lookup(counts, k) for k in keys]
        found = None not in ours
        exact = found and (ours == paper or ours == [2 * n for n in paper])
        trend = found and all(a > b for a, b in zip(ours, ours[1:]))
        md.append(f"| {title}: {', '.join(map(str, paper))} | our tumbles by t = {PAPER_SPAN:g}: "
                  f"{', '.join('-' if n is None else str(n) for n in ours)} | counts {_yes(exact if found else None, out(keys))}, "
                  f"order {_yes(trend if found else None, out(keys))} |\n")
    for (L, G, Kb), label in PAPER_FIG2.items():
        r = lookup(rows, (L, G, Kb))
        ours = r["orbit_class"] if r else None
        holds = ours in BUCKLED if ours and "/" in label else ours == label
        md.append(f"| L = {L:g}, G = {G:g}, Kb = {kb_cell(L, G, Kb, outside)} is {label} (Fig. 2) | {ours or '-'} | "
                  f"{_yes(holds if ours else None, out([(L, G, Kb)]))} |\n")
    if by_filament is not None:
        md.append(_f2_claim(by_filament, out))
    if interaction is not None:
        md.append(_interaction_claim(*interaction))
    if bands is not None:
        md.append(_band_claims(bands, out))
    return "".join(md)


BAND_KEYS = [(0.3, G, 0.01) for G in PAPER_BANDS]  # the cases of our Figs. 13-14


def _band_claims(bands: dict, out) -> str:
    """The paper's energy bands (Figs. 13-14, 17): F1's count rising with G at L = 0.3 (2, 6, 14),
    and F1 with more bands than F2 at G = 32; judged at spectra.BAND_LEVEL, the counts at the
    other BAND_LEVELS given as their range."""
    at = BAND_LEVELS.index(BAND_LEVEL)
    f1 = [bands.get("F1", {}).get(k) for k in BAND_KEYS]

    def fmt(counts):
        return ", ".join("-" if c is None else str(c[at]) for c in counts)

    def spread(counts):
        return ", ".join("-" if c is None else f"{min(c)}-{max(c)}" for c in counts)

    found = None not in f1
    ours = [c[at] for c in f1] if found else None
    exact = found and ours == list(PAPER_BANDS.values())
    trend = found and all(a < b for a, b in zip(ours, ours[1:]))
    levels = f"{min(BAND_LEVELS):g}-{max(BAND_LEVELS):g}"
    md = [f"| F1's energy bands rise with shear rate at L = 0.3 (Fig. 13): at G = 8, 16, 32, "
          f"{', '.join(map(str, PAPER_BANDS.values()))} | our bands over the run (Kb = 0.01, level {BAND_LEVEL:g}): "
          f"{fmt(f1)}; at levels {levels}: {spread(f1)} | counts {_yes(exact if found else None, out(BAND_KEYS))}, "
          f"order {_yes(trend if found else None, out(BAND_KEYS))} |\n"]
    last = BAND_KEYS[-1]
    a, b = bands.get("F1", {}).get(last), bands.get("F2", {}).get(last)
    md.append(f"| F1 has more energy bands than F2 at G = 32, L = 0.3 (Figs. 14, 17: F1 takes up the flow's forces) | "
              f"F1 {fmt([a])} against F2 {fmt([b])} (Kb = 0.01; at levels {levels}: {spread([a])} against {spread([b])}) | "
              f"{_yes(a[at] > b[at] if a and b else None, out([last]))} |\n")
    return "".join(md)


PAPER_F2_ROTATIONS = {(0.1, 32, 0.05): 6, (0.2, 32, 0.05): 4}  # Fig. 10: F2 over t = 2, against F1's 4 and 2


def _f2_claim(by_filament: dict, out) -> str:
    """The paper's F2 tumbling more than F1 at G = 32, Kb = 0.05 (Figs. 9-10), against ours."""
    keys = list(PAPER_F2_ROTATIONS)
    f1, f2 = ([by_filament.get(f, {}).get(k) for k in keys] for f in ("F1", "F2"))
    found = None not in f1 + f2
    holds = found and all(b > a for a, b in zip(f1, f2))
    fmt = lambda v: ", ".join("-" if n is None else str(n) for n in v)  # noqa: E731
    return (f"| F2 tumbles more than F1 at G = 32, Kb = 0.05 (Figs. 9-10): at L = 0.1, 0.2, F2 "
            f"{', '.join(str(PAPER_F2_ROTATIONS[k]) for k in keys)} against F1 {', '.join(str(PAPER_ROTATIONS[k]) for k in keys)} "
            f"| our tumbles by t = {PAPER_SPAN:g}: F2 {fmt(f2)} against F1 {fmt(f1)} | {_yes(holds if found else None, out(keys))} |\n")


def _interaction_claim(k: int, m: int, rest_k: int, rest_m: int) -> str:
    """The paper's "F1 significantly impacts F2" at L ~ 0.2, G ~ 32: the neighbour's class changes
    there against elsewhere (cases inside the beam model), Fisher's exact test at 5 %."""
    p_value = block_test(k, m, rest_k, rest_m) if rest_m else float("nan")
    holds = rest_m > 0 and p_value < 0.05 and k / m > rest_k / rest_m
    return (f"| the neighbour acts on the filament most at L ~ 0.2, G ~ 32 (the abstract: F1 \"significantly "
            f"impacts\" F2) | class changed beside the neighbour in {_share(k, m)} there, {_share(rest_k, rest_m)} "
            f"elsewhere; Fisher's exact test p = {p_value:.2g} | {_yes(holds if rest_m else None)} |\n")


def discussion(res: dict, name: dict, finished: list[dict], shown: list[str], paper: bool = True) -> str:
    """The ML stage's and the counts' summary; ``paper``: with the paper's numbers beside ours (a
    sweep of the paper's cases)."""
    lines = ["\n## Discussion\n\n"]
    for f in sorted(res["saved_models"]):
        knn = res["paper_protocol"][f]["rows"]["KNN"]
        honest = [r for r in res["honest"] if r["filament"] == f]
        sel = res["selected"][f]
        raw_knn = next(r for r in honest if r["model"] == "KNN" and r["features"] == "raw")
        top_choice = next(iter(sel["chosen"]))
        lines.append(
            f"* {name[f]}: the paper's protocol gives KNN ({knn['chosen']}) accuracy {knn['accuracy']:.3f} "
            f"[{knn['accuracy_low']:.2f}, {knn['accuracy_high']:.2f}] and ROC area {knn['roc_area']:.3f}"
            + (" (paper, KNN on F2: 0.889 and 0.929)" if paper else "") + ". With k chosen inside the training folds "
            f"KNN on the same inputs reaches "
            f"{raw_knn['accuracy']:.3f} [{raw_knn['accuracy_low']:.2f}, {raw_knn['accuracy_high']:.2f}]. Choosing the "
            f"model and inputs inside each training fold as well gives {sel['accuracy']:.3f} "
            f"[{sel['accuracy_low']:.2f}, {sel['accuracy_high']:.2f}] (most often chosen: {top_choice})"
            + (", " + against_paper_best(sel["accuracy"], sel["accuracy_low"], sel["accuracy_high"]) if paper else "")
            + ".\n")
        best = {kind: max((r["accuracy"] for r in honest if r["features"] == kind), default=float("nan"))
                for kind in ("raw", "logphi", "raw+logphi")}
        lines.append(f"* {name[f]}, best single configuration by inputs (optimistic, picked on the same folds): "
                     f"raw (L, Kb, G) {best['raw']:.3f}, log phi alone {best['logphi']:.3f}, both {best['raw+logphi']:.3f}.\n")
    for f in shown:
        counts = [int(r["tumbles"]) for r in finished if r["filament"] == f and str(r["tumbles"]).isdigit()]
        if counts:
            values, n = np.unique(counts, return_counts=True)
            lines.append(f"* Tumbles (half turns) of {name[f]} over the run: "
                         + ", ".join(f"{plural(int(v), 'tumble')} in {plural(int(c), 'case')}" for v, c in zip(values, n))
                         + (". The paper counts up to 4-6 rotations over t = 2 for L = 0.1 at G = 32.\n" if paper else ".\n"))
    return "".join(lines)


def _outcome(o: tuple[str, int]) -> str:
    return f"{o[0]}, {plural(o[1], 'tumble')}"


def sensitivity_section(sensitive: dict, shared: dict[str, int], screens: dict[str, str], found: dict | None,
                        ensemble_dir: Path | None, shown: list[str], name: dict,
                        shifts: dict[str, tuple[float, float] | None] | None = None, outside=frozenset()) -> str:
    """Which outcomes a screen changes (:func:`tibm.study.ensemble.sensitive_cases`) and, with an
    ensemble, their class probabilities and tumble-count distributions; ``shifts``: per screen
    the largest and median relative change of peak turning (:func:`tibm.study.ensemble.peak_turning_shift`)."""
    from .ensemble import MEMBERS, NUDGE_DEG, grid_yaml

    md = ["\n## Sensitive outcomes\n\n",
          "A class or tumble count that changes when the run is repeated under a change far below the discretisation "
          "error is one draw of a distribution, not a property of the case. Screens, each compared case by case "
          "(by L, G, Kb):\n\n"]
    def shift(folder):
        found_shift = (shifts or {}).get(folder)
        return "" if found_shift is None else (f"; peak turning moves by {100 * found_shift[0]:.2g} % at most "
                                               f"(median {100 * found_shift[1]:.2g} %)")

    md.extend(f"- `{folder}` ({what}): {plural(shared[folder], 'case')} in both{shift(folder)}\n"
              for folder, what in screens.items())
    if not sensitive:
        md.append("\nNo class or tumble count changes under any screen: every outcome in this report is that of a "
                  "single run, and the ML stage trains on it.\n")
        return "".join(md)
    md.append(f"\n{plural(len(sensitive), 'case')} change:\n\n| L | G | Kb | screen | filament | this sweep | screen |\n"
              "|---|---|---|---|---|---|---|\n")
    for (L, G, Kb), changes in sensitive.items():
        md.extend(f"| {L:g} | {G:g} | {kb_cell(L, G, Kb, outside)} | `{c.screen}` | {c.filament} | {_outcome(c.before)} | {_outcome(c.after)} |\n"
                  for c in changes)
    if found is None:
        md.append(f"\nNo ensemble was given (`--ensemble`). The ensemble sweep's grid for these cases ({MEMBERS} members, "
                  f"initial angles within {NUDGE_DEG:g} deg); with the name, base and tiers of the sweep file "
                  "of this sweep it is the ensemble's sweep file:\n\n```yaml\n"
                  + grid_yaml(sensitive) + "```\n")
        return "".join(md)
    md.append(f"\nThe ensemble, `{ensemble_dir.as_posix()}`: each sensitive case from {MEMBERS} pairs of initial angles "
              f"(the unperturbed pair and {MEMBERS - 1} with each angle nudged by up to {NUDGE_DEG:g} deg). p: the share of the members "
              "in each class; the ML stage trains on the majority class, with its share as the class probability.\n\n"
              "| L | G | Kb | filament | members | class probabilities | tumbles (count: members) | majority | p |\n"
              "|---|---|---|---|---|---|---|---|---|\n")
    for key in sensitive:
        for f in shown:
            e = found.get((key, f))
            if e is None:
                continue
            probs = ", ".join(f"{c} {p:.2f}" for c, p in e.class_probabilities().items())
            tumbles = ", ".join(f"{t}: {n}" for t, n in sorted(e.tumbles.items()))
            md.append(f"| {key[0]:g} | {key[1]:g} | {kb_cell(*key, outside)} | {name[f]} | {e.members} | {probs} | {tumbles} | "
                      f"{e.majority} | {e.probability:.2f} |\n")
    return "".join(md)
