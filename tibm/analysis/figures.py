"""Analysis figures as PNG (matplotlib, headless): the paper's Figs. 7-17 from analysed runs.

Per run (into the run folder):
  angle.png           inclination alpha against time per filament, tumbles marked (Figs. 9-12)
  time_at_angle.png   share of time at each alpha (Figs. 7-8)
  spectra.png         FFT of the deformation 1 - R/L and its spectrogram, bands marked (Figs. 13-17)
  shape.png           total and net turning, R/L and lobes against time: the orbit-class evidence
Across runs (``combined``): angle_F1.png, angle_F2.png, ... with one curve per run, labelled by the
parameters that differ between the runs (e.g. Fig. 9: three lengths), time_at_angle_F*.png and
spectra_F*.png (one column per run).
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .spectra import amplitude_spectrum, deformation, deformation_spectrogram  # noqa: E402

FILAMENT_COLOURS = ("black", "tab:green", "tab:blue", "tab:red")  # F1 black, F2 green, as the frames
DPI = 120


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def _mark_tumbles(ax, times, colour, row: int = 0):
    """A dotted line at each tumble, numbered inside the top of the axes (row: a line of
    numbers per curve, so that the numbers of several curves do not overlap)."""
    for k, tt in enumerate(times, start=1):
        ax.axvline(tt, color=colour, linewidth=0.6, linestyle=":")
        ax.annotate(str(k), (tt, 1), xycoords=("data", "axes fraction"), xytext=(2, -9 - 9 * row),
                    textcoords="offset points", ha="left", fontsize=7, color=colour)


def _width(k: int) -> float:
    """Line width of the k-th filament's curve: each drawn thinner than the one below it, so
    that identical curves (the symmetric pair) stay visible one on the other."""
    return max(0.8, 2.4 - 0.8 * k)


def label(f: dict) -> str:
    """A filament's name with its scene key: 'F1 (filaments.0)'."""
    return f"{f['name']} ({f['key']})" if "key" in f else f["name"]


def _title(f: dict, lines: int = 1) -> str:
    """'F1 (filaments.0): c-shape, 2 tumbles, phi = mu G L^3 / Kb = 432', on two lines (the
    class, then phi) for a narrow panel."""
    phi = f.get("phi")
    ptxt = ("\n" if lines > 1 else ", ") + f"phi = mu G L^3 / Kb = {phi:.3g}" if phi is not None else ""
    return f"{label(f)}: {f['orbit_class']}, {_tumbles(f['tumbles']['count'])}{ptxt}"


def _tumbles(n: int) -> str:
    return f"{n} tumble" + ("" if n == 1 else "s")


def run_figures(t, series: list[dict], analysis: dict, out: Path) -> list[Path]:
    """The per-run figures; series[i] is filament i's :func:`tibm.analysis.run.filament_series`."""
    out = Path(out)
    fils = analysis["filaments"]
    written = []
    fig, axes = plt.subplots(len(fils), 1, figsize=(7, 2.2 * len(fils)), squeeze=False, sharex=True)
    for ax, s, f, c in zip(axes[:, 0], series, fils, FILAMENT_COLOURS):
        ax.plot(t, s["alpha_deg"], color=c)
        _mark_tumbles(ax, f["tumbles"]["times"], c)
        ax.set_ylim(0, 90)
        ax.set_yticks([0, 30, 60, 90])
        ax.set_ylabel("alpha (deg)")
        ax.set_title(_title(f), fontsize=9)
    axes[-1, 0].set_xlabel("t")
    fig.supylabel("alpha: inclination from the vertical (0 across the flow, 90 along it)", fontsize=8)
    written.append(_save(fig, out / "angle.png"))

    fig, ax = plt.subplots(figsize=(5, 3.2))
    for f, c in zip(fils, FILAMENT_COLOURS):
        _time_at_angle_bars(ax, f["time_at_angle"], c, label(f), len(fils), fils.index(f))
    ax.set_xlabel("alpha (deg from the vertical)")
    ax.set_ylabel("share of time")
    ax.legend(fontsize=8)
    written.append(_save(fig, out / "time_at_angle.png"))

    fig, axes = plt.subplots(2, len(fils), figsize=(3.6 * len(fils), 5), squeeze=False)
    for j, (s, f, c) in enumerate(zip(series, fils, FILAMENT_COLOURS)):
        _spectrum_panels(axes[0, j], axes[1, j], t, s, f, c)
        axes[0, j].set_title(_title(f, lines=2), fontsize=8)
    written.append(_save(fig, out / "spectra.png"))

    fig, axes = plt.subplots(3, 1, figsize=(7, 6.4), sharex=True)
    for k, (s, f, c) in enumerate(zip(series, fils, FILAMENT_COLOURS)):
        lw = _width(k)
        axes[0].plot(t, s["total_turning_deg"], color=c, linewidth=lw, label=f"{f['name']} total |b|")
        axes[0].plot(t, np.abs(s["net_turning_deg"]), color=c, linewidth=lw, linestyle="--", label=f"{f['name']} |net|")
        axes[1].plot(t, s["end_to_end"], color=c, linewidth=lw, label=f["name"])
        axes[2].step(t, s["lobes"], color=c, linewidth=lw, where="mid", label=f["name"])
    axes[0].set_ylabel("turning (deg)")
    axes[0].legend(fontsize=7, ncol=2)
    axes[1].set_ylabel("R / L")
    axes[2].set_ylabel("lobes")
    axes[2].set_xlabel("t")
    reasons = [textwrap.fill(f"{label(f)}, {f['orbit_class']}: {f['orbit']['reason']}", 110) for f in fils]
    fig.suptitle("\n".join(reasons), fontsize=7, x=0.01, ha="left")
    written.append(_save(fig, out / "shape.png"))
    return written


def _time_at_angle_bars(ax, hist: dict, colour, label, n, k):
    edges = np.asarray(hist["bin_edges_deg"])
    width = np.diff(edges) / max(n, 1)
    ax.bar(edges[:-1] + k * width, hist["probability"], width=width, align="edge", color=colour, alpha=0.8,
           label=label)


def _spectrum_panels(ax_fft, ax_spec, t, s, f, colour):
    d = deformation(s["end_to_end"])
    freq, amp = amplitude_spectrum(t, d)
    ax_fft.plot(freq[1:], amp[1:], color=colour)
    ax_fft.set_xlabel("frequency (1 / time unit)")
    ax_fft.set_ylabel("|FFT| of 1 - R/L")
    fr, tc, S = deformation_spectrogram(t, d)
    mesh = ax_spec.pcolormesh(tc, fr, 10 * np.log10(S + 1e-16), shading="auto", cmap="magma")
    ax_spec.figure.colorbar(mesh, ax=ax_spec, label="power (dB)", fraction=0.08, pad=0.02)
    for tt in f["spectrum"]["bands"]["times"]:
        ax_spec.axvline(tt, color="cyan", linewidth=0.6, linestyle=":")
    n = f["spectrum"]["bands"]["count"]
    ax_spec.text(0.02, 0.96, f"{n} energy band" + ("" if n == 1 else "s"), transform=ax_spec.transAxes,
                 va="top", fontsize=7, color="white")
    ax_spec.set_xlabel("t")
    ax_spec.set_ylabel("frequency (1 / time unit)")


def _differing_label(analyses: list[dict], i: int) -> str:
    """Label for run i by the parameters that differ across the runs (L, Kb, G)."""
    keys = (("length", "L"), ("bending", "Kb"), ("shear_rate", "G"))
    f0 = [a["filaments"][0] for a in analyses]
    differ = [(k, n) for k, n in keys if len({f.get(k) for f in f0}) > 1] or keys
    return ", ".join(f"{n} = {f0[i].get(k):g}" for k, n in differ if f0[i].get(k) is not None) or analyses[i]["scene"]


def _run_labels(analyses: list[dict]) -> list[str]:
    """Each run's legend label (:func:`_differing_label`), with its folder's name where two
    runs would otherwise share one (the same parameters)."""
    labels = [_differing_label(analyses, i) for i in range(len(analyses))]
    return [f"{text} [{Path(a.get('run', '')).name or i + 1}]" if labels.count(text) > 1 else text
            for i, (text, a) in enumerate(zip(labels, analyses))]


def combined_figures(runs: list[tuple[np.ndarray, list[dict], dict]], out: Path) -> list[Path]:
    """Figures across runs: runs[i] = (t, series per filament, analysis)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    analyses = [a for _, _, a in runs]
    labels = _run_labels(analyses)
    n_fil = min(len(a["filaments"]) for a in analyses)
    colours = plt.get_cmap("tab10").colors
    written = []
    for j in range(n_fil):
        name = analyses[0]["filaments"][j]["name"]
        fig, ax = plt.subplots(figsize=(7, 3.2))
        for i, (t, series, a) in enumerate(runs):
            f = a["filaments"][j]
            ax.plot(t, series[j]["alpha_deg"], color=colours[i % 10],
                    label=f"{labels[i]} ({f['orbit_class']}, {_tumbles(f['tumbles']['count'])})")
            _mark_tumbles(ax, f["tumbles"]["times"], colours[i % 10], row=i)
        ax.set_ylim(0, 90)
        ax.set_ylabel(f"alpha of {name}, from the vertical (deg)")
        ax.set_xlabel("t")
        ax.legend(fontsize=7)
        written.append(_save(fig, out / f"angle_{name}.png"))

        fig, ax = plt.subplots(figsize=(5, 3.2))
        for i, a in enumerate(analyses):
            _time_at_angle_bars(ax, a["filaments"][j]["time_at_angle"], colours[i % 10], labels[i], len(runs), i)
        ax.set_xlabel(f"alpha of {name} (deg from the vertical)")
        ax.set_ylabel("share of time")
        ax.legend(fontsize=7)
        written.append(_save(fig, out / f"time_at_angle_{name}.png"))

        fig, axes = plt.subplots(2, len(runs), figsize=(3.4 * len(runs), 5), squeeze=False)
        for i, (t, series, a) in enumerate(runs):
            _spectrum_panels(axes[0, i], axes[1, i], t, series[j], a["filaments"][j], colours[i % 10])
            axes[0, i].set_title(f"{name}, {labels[i]}", fontsize=8)
        written.append(_save(fig, out / f"spectra_{name}.png"))
    return written
