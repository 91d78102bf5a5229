"""The study's comparison with the paper (its section "Against the paper"): the paper's tumble
counts, buckling onset and class map against ours, and its claims one by one, each with its
number and a verdict (holds, does not hold, outside the model, no case).

A claim drawn on a case outside the beam model (bending length below the width) is not judged;
a claim on a block of cases is judged on its cases inside the model.
"""

from __future__ import annotations

import numpy as np

from ..analysis.orbits import CLASSES
from ..analysis.spectra import BAND_LEVEL, BAND_LEVELS, band_counts
from .markdown import fmt_r, kb_cell, share
from .statistics import (BUCKLED, LINEAR_PHI_C, LINEAR_PHI_S, PAPER_BANDS, PAPER_FIG2, PAPER_ROTATIONS, PAPER_SPAN,
                         block_test, jeffery_aspect_ratio)


def archived_filament(finished: list[dict], archive: dict, filament: str, key) -> tuple[tuple, int] | None:
    """The series.h5 entry of the case (L, G, Kb) = ``key`` and the filament's index in it; None
    where this sweep has not archived that case."""
    r = next((r for r in finished if r["filament"] == filament and np.allclose((r["L"], r["G"], r["Kb"]), key)), None)
    entry = archive.get(r["case_id"]) if r else None
    i = next((i for i, f in enumerate(entry[2]["filaments"]) if f["name"] == filament), None) if entry else None
    return None if i is None else (entry, i)


def tumbles_by_span(finished: list[dict], archive: dict, filament: str, keys) -> dict:
    """(L, G, Kb) -> the filament's tumbles by t = PAPER_SPAN, for the keys this sweep has archived."""
    found = {key: archived_filament(finished, archive, filament, key) for key in keys}
    return {key: sum(1 for t in entry[2]["filaments"][i]["tumbles"]["times"] if t <= PAPER_SPAN)
            for key, (entry, i) in ((k, v) for k, v in found.items() if v)}


def band_counts_of(finished: list[dict], archive: dict, filament: str, keys) -> dict:
    """(L, G, Kb) -> the filament's energy-band counts over the run at spectra.BAND_LEVELS, for the
    keys this sweep has archived."""
    found = {key: archived_filament(finished, archive, filament, key) for key in keys}
    return {key: band_counts(entry[0], entry[1][i]["end_to_end"])
            for key, (entry, i) in ((k, v) for k, v in found.items() if v)}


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
            f"impacts\" F2) | class changed beside the neighbour in {share(k, m)} there, {share(rest_k, rest_m)} "
            f"elsewhere; Fisher's exact test p = {p_value:.2g} | {_yes(holds if rest_m else None)} |\n")
