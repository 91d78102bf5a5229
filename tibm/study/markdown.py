"""The study's markdown: each section of report.md as text, from the data, statistics and the
figures already drawn (paths in, text out)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis.tumbling import JEFFERY_MAX_ASPECT_RATIO
from ..geometry import bending_length
from .data import number
from .statistics import median_or_nan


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
    """The median of paired differences with how many there are. Rounded to 1e-9 first: two times
    read off the same output instants differ by rounding only (and print as +0, not +1e-15)."""
    v = [x for x in values if np.isfinite(x)]
    return f"{round(float(np.median(v)), 9) + 0.0:+.3g} ({len(v)})" if v else "-"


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


def share(k: int, m: int) -> str:
    """k of m with the share and its 95 % Wilson interval."""
    from ..ml.evaluate import wilson_interval

    lo, hi = wilson_interval(k, m)
    return f"{k} of {m} ({100 * k / m:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}])"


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
                  f"initial angles within {NUDGE_DEG:g} deg); with the base and tiers of this sweep's file and a name "
                  "of its own (its folder is renders/sweep/<name>-<tier>; this sweep's folder refuses it) it is the "
                  "ensemble's sweep file:\n\n```yaml\n"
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
