"""The study's figures: parameter maps (classes, the neighbour's effect) and the combined
figures of picked cases (:func:`tibm.analysis.figures.combined_figures`)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

from ..analysis.orbits import CLASSES  # noqa: E402
from .data import case_id  # noqa: E402

CLASS_COLOURS = ("#4c72b0", "#55a868", "#dd8452", "#c44e52", "#8172b3")  # rigid ... complex


NEIGHBOUR_COLOURS = ("#d9d9d9", "#f2b447", "#c44e52")  # same orbit, tumbles changed, class changed


def _over_the_parameters(values: dict[tuple, float]):
    """The (G, L) x Kb array of ``values`` ((L, G, Kb) -> value; nan where a case is missing) and
    the sorted L, G and Kb values."""
    Ls, Gs, Kbs = (sorted({k[j] for k in values}) for j in range(3))
    grid = np.full((len(Gs) * len(Ls), len(Kbs)), np.nan)
    for (L, G, Kb), v in values.items():
        grid[Gs.index(G) * len(Ls) + Ls.index(L), Kbs.index(Kb)] = v
    return grid, Ls, Gs, Kbs


def _parameter_axes(ax, Ls, Gs, Kbs) -> None:
    """Kb along x, (G, L) up y (G = 8 at the bottom), a white line between the shear rates."""
    ax.set_xticks(range(len(Kbs)))
    ax.set_xticklabels([f"{k:g}" for k in Kbs], rotation=60, fontsize=7)
    ax.set_yticks(range(len(Gs) * len(Ls)))
    ax.set_yticklabels([f"G={g:g}, L={L:g}" for g in Gs for L in Ls], fontsize=7)
    for j in range(1, len(Gs)):
        ax.axhline(j * len(Ls) - 0.5, color="white", linewidth=2)
    ax.set_xlabel("Kb")


OUTSIDE_LABEL = "x: bending length below the width\n(outside the beam model)"


def _mark_outside(ax, outside, Ls, Gs, Kbs):
    """A cross on each cell (L, G, Kb) of ``outside``; its legend handle (None if none is shown)."""
    cells = [(Kbs.index(Kb), Gs.index(G) * len(Ls) + Ls.index(L)) for L, G, Kb in outside
             if L in Ls and G in Gs and Kb in Kbs]
    if not cells:
        return None
    x, y = zip(*cells)
    return ax.scatter(x, y, marker="x", s=22, color="black", linewidths=1.0)


def parameter_map(codes: dict[tuple, int], colours, labels, title: str, path: Path, outside=frozenset()) -> Path:
    """A map over Kb (columns) and (G, L) (rows, G = 8 at the bottom) of ``codes`` ((L, G, Kb) ->
    an index into ``colours`` and ``labels``), as the paper's Figs. 3-4 are laid out; the cases of
    ``outside`` (outside the beam model) crossed."""
    grid, Ls, Gs, Kbs = _over_the_parameters(codes)
    fig, ax = plt.subplots(figsize=(8, 3.8))
    ax.imshow(grid, origin="lower", cmap=ListedColormap(colours), vmin=-0.5, vmax=len(colours) - 0.5, aspect="auto")
    _parameter_axes(ax, Ls, Gs, Kbs)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in colours]
    crosses = _mark_outside(ax, outside, Ls, Gs, Kbs)
    if crosses is not None:
        handles, labels = [*handles, crosses], [*labels, OUTSIDE_LABEL]
    ax.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1))
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def class_maps(rows: list[dict], out: Path, names: dict | None = None, outside=frozenset()) -> list[Path]:
    """Figs. 3-4: per filament, the class over Kb and (G, L) (:func:`parameter_map`); ``names``:
    how the title names each filament (e.g. "F1 = F2"); ``outside``: the cases crossed."""
    paths = []
    for fil in sorted({r["filament"] for r in rows}):
        codes = {(r["L"], r["G"], r["Kb"]): CLASSES.index(r["orbit_class"]) for r in rows
                 if r["filament"] == fil and r["orbit_class"] in CLASSES}
        paths.append(parameter_map(codes, CLASS_COLOURS, CLASSES, f"orbit class of {(names or {}).get(fil, fil)}",
                                   out / f"class_map_{fil}.png", outside))
    return paths


def neighbour_map(pairs: list[dict], path: Path, name: str, outside=frozenset()) -> Path:
    """Where the neighbour changes the orbit (:func:`parameter_map`): the same orbit, a changed
    tumble count, or a changed class."""
    codes = {(p["L"], p["G"], p["Kb"]): 2 if p["class_pair"] != p["class_alone"]
             else 1 if p["tumbles_pair"] != p["tumbles_alone"] else 0 for p in pairs}
    return parameter_map(codes, NEIGHBOUR_COLOURS, ("same class and tumbles", "tumble count changed", "class changed"),
                         f"{name} beside its neighbour, against alone", path, outside)


def figure_set(archive: dict, rows, picks: list[tuple[float, float, float]], out: Path) -> tuple[list, list]:
    """combined figures for the cases (L, G, Kb) in the archive; returns (written, missing)."""
    from ..analysis.figures import combined_figures

    runs, missing = [], []
    for L, G, Kb in picks:
        cid = case_id(rows, L, G, Kb)
        if cid is None or cid not in archive:
            missing.append((L, G, Kb))
            continue
        runs.append(archive[cid])
    return (combined_figures(runs, out) if runs else []), missing


def value_map(values: dict[tuple, float], title: str, label: str, path: Path, log: bool = False,
              outside=frozenset()) -> Path:
    """A continuous quantity ((L, G, Kb) -> value, nan where it does not apply: blank) over Kb
    (columns) and (G, L) (rows), laid out as :func:`parameter_map`, the cases of ``outside``
    crossed."""
    from matplotlib.colors import LogNorm

    grid, Ls, Gs, Kbs = _over_the_parameters(values)
    finite = grid[np.isfinite(grid)]
    fig, ax = plt.subplots(figsize=(8, 3.8))
    norm = LogNorm(finite.min(), finite.max()) if log and finite.size and finite.min() > 0 else None
    im = ax.imshow(np.ma.masked_invalid(grid), origin="lower", cmap="viridis", aspect="auto", norm=norm)
    _parameter_axes(ax, Ls, Gs, Kbs)
    fig.colorbar(im, ax=ax, label=label)
    crosses = _mark_outside(ax, outside, Ls, Gs, Kbs)
    if crosses is not None:
        ax.legend([crosses], [OUTSIDE_LABEL], fontsize=6, loc="lower left", bbox_to_anchor=(0, 1.0), frameon=False)
    ax.set_title(title, fontsize=9, loc="center" if crosses is None else "right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def measure_maps(measures: dict[tuple, dict], name: str, out: Path, outside=frozenset()) -> list[Path]:
    """Maps of G times the first tumble's time, G times the half period and the buckling time
    (blank where the filament does not tumble, has no half period or does not buckle); the cases
    of ``outside`` crossed."""
    def pick(k, scale=lambda key: 1.0):
        return {key: scale(key) * m[k] for key, m in measures.items()}

    return [value_map(pick("first_tumble", lambda key: key[1]), f"{name}: G x time of the first tumble", "G t",
                      out / "first_tumble_map.png", outside=outside),
            value_map(pick("half_period", lambda key: key[1]), f"{name}: G x half period (Jeffery fit for rigid "
                      "and springy orbits)", "G T/2", out / "half_period_map.png", log=True, outside=outside),
            value_map(pick("buckling"), f"{name}: buckling time (bent past the springy limit)", "t",
                      out / "buckling_map.png", outside=outside)]


def phi_points(measures: dict[tuple, dict], uncertainty: dict, key: str, outside=frozenset()) -> dict[str, tuple]:
    """class -> (phi, G x measure, its error bar: value x the class's GCI, or None where the class
    has no grid estimate), of the cases inside the beam model where the measure applies."""
    out = {}
    for c in CLASSES:
        points = [(m["phi"], k[1] * m[key]) for k, m in measures.items()
                  if m["class"] == c and k not in outside and np.isfinite(m[key])]
        if points:
            x, y = np.array(points).T
            gci = uncertainty["by_class"].get(c, {}).get(key)
            out[c] = (x, y, None if gci is None else gci["gci"] * y)
    return out


def measures_against_phi(measures: dict[tuple, dict], uncertainty: dict, name: str, path: Path,
                         outside=frozenset()) -> Path:
    """G times the first tumble's time and G times the half period against phi, each case inside
    the beam model (``outside`` left out) a point in its class's colour with its class's grid
    uncertainty as an error bar (:func:`phi_points`); a hollow point where its class has none."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for ax, key, label in zip(axes, ("first_tumble", "half_period"), ("G t of the first tumble", "G T/2")):
        points = phi_points(measures, uncertainty, key, outside)
        if not points:
            ax.text(0.5, 0.5, f"no case with a {label}", ha="center", va="center", transform=ax.transAxes, fontsize=8)
            ax.set_axis_off()
            continue
        for c, (x, y, bar) in points.items():
            colour = CLASS_COLOURS[CLASSES.index(c)]
            if bar is None:
                ax.plot(x, y, "o", ms=3.5, mfc="none", color=colour, label=f"{c} (no grid estimate)")
            else:
                ax.errorbar(x, y, yerr=bar, fmt="o", ms=3.5, color=colour, capsize=2, elinewidth=0.8,
                            label=f"{c} (+-{100 * np.max(bar / y):.2g} %)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("phi = mu G L^3 / Kb")
        ax.set_ylabel(label)
        ax.legend(fontsize=6, frameon=False)
    fig.suptitle(f"{name}: the measures with their grid uncertainty (cases inside the beam model)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
