"""The paper's figures from a saved run: filament shape strips (Fig. 2a-d) and streamline
close-ups (Fig. 2e-f), as PNG."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .frames import FILAMENT_COLOURS  # noqa: E402


CLOSEUP_MARGIN = 0.2


def _nearest(times: np.ndarray, t: float) -> int:
    return int(np.argmin(np.abs(np.asarray(times) - t)))


def shape_strip(run, times, path: Path) -> Path:
    """One row per filament (F1 on top), one column per time; each shape about its centroid,
    all panels on one scale (a bar of a tenth of the longest filament's length in the first
    panel), with the time above each column; a grey dot marks each filament's first point, so
    that its rotation can be followed from panel to panel (the note below the strip says so)."""
    n_fil = run.points.shape[1]
    fig, axes = plt.subplots(n_fil, len(times), figsize=(1.6 * len(times), 1.6 * n_fil), squeeze=False)
    half = 0.55 * max(f.length for f in run.scene.filaments)
    for c, t in enumerate(times):
        k = _nearest(run.time, t)
        for f in range(n_fil):
            ax = axes[f, c]
            P = run.points[k, f]
            P = P[np.all(np.isfinite(P), axis=1)]
            P = P - P.mean(axis=0)
            ax.plot(P[:, 0], P[:, 1], color=FILAMENT_COLOURS[f % len(FILAMENT_COLOURS)], linewidth=2)
            ax.plot(P[0, 0], P[0, 1], "o", color="0.4", markersize=3)  # the first point, to follow rotation
            ax.set_xlim(-half, half)
            ax.set_ylim(-half, half)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            if f == 0:
                ax.set_title(f"t = {run.time[k]:.2f}", fontsize=8)
            if c == 0:
                ax.set_ylabel(f"F{f + 1}\n(filaments.{f})", fontsize=8)
    bar = max(f.length for f in run.scene.filaments) / 10  # a tenth of the longest filament
    ax0 = axes[0, 0]
    x0, y0 = -0.9 * half, -0.85 * half
    ax0.plot([x0, x0 + bar], [y0, y0], color="0.2", linewidth=1.5)
    ax0.text(x0, y0 + 0.05 * half, f"{bar:.3g} (L / 10)", fontsize=6, color="0.2", va="bottom")
    fig.text(0.01, 0.005, "about each centroid, one scale; grey dot: the first point", fontsize=6, color="0.3",
             va="bottom")
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def streamline_closeups(run, times, path: Path, size=(640, 320)) -> Path:
    """Streamlines and vorticity around the filaments at the field outputs nearest ``times``,
    stacked top to bottom in one PNG."""
    import imageio.v3 as iio

    from .frames import title_for
    from .live import drawer_for

    scene = run.scene
    render = (scene.render or type(scene).model_fields["render"].default).model_copy(
        update={"zoom": "auto", "size": list(size), "field": "vorticity"})
    shown = [_nearest(run.field_time, t) for t in times]
    # the colour range of the frames shown, about the base shear's vorticity -G: nothing clipped
    # (the movie's fixed range, -G +- 2|G|, clips the peaks at the filaments of some runs)
    base = -scene.flow.shear_rate if scene.boundary.y == "walls" else 0.0
    reach = max(float(np.max(np.abs(run.fields["vorticity"][k] - base))) for k in shown) or 1.0
    # close-ups: the filaments' box grown by a fifth of its length (the movie's auto zoom
    # keeps more of the channel in view)
    drawer = drawer_for(scene.model_copy(update={"render": render}), zoom_margin=CLOSEUP_MARGIN,
                        clim=(base - reach, base + reach), extend="neither")
    images = []
    try:
        for k in shown:
            tf = float(run.field_time[k])
            fields = {name: run.fields[name][k] for name in ("u", "v", "p", "vorticity")}
            points = run.points[_nearest(run.time, tf)] if run.points is not None else None
            images.append(drawer.draw(fields, points, tf, title_for(scene, tf)))
    finally:
        drawer.close()
    iio.imwrite(path, np.concatenate(images, axis=0))
    return path
