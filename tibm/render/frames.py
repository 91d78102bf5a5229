"""Headless frames: a flow field as a colour map, streamlines, the filaments (matplotlib Agg).

Streamlines are contours of the stream function psi (u = dpsi/dy, v = -dpsi/dx), computed on
the MAC grid's corners (i dx, j dy) by summing the x-face velocities up each column:

    psi[i, 0] = 0,   psi[i, j + 1] = psi[i, j] + u[i, j] dy.

Along the bottom wall psi = 0; along the top wall psi[i, ny] = dy sum_j u[i, j] is the flux
through column i, the same for every i when the discrete divergence vanishes and v = 0 on the
walls (D u = 0 summed over a column telescopes to v_top - v_bottom). So each wall is one
streamline and closed contours mark recirculation zones (the paper's Fig. 2e-f). Contour
levels are spaced evenly over the zoom box's range of psi.

One :class:`FrameDrawer` keeps its figure and artists and only updates their data frame
after frame (no streamplot: contours of psi are cheaper at these sizes). Nothing here
imports Taichi or needs a display.
"""

from __future__ import annotations

import math
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import patheffects  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402

from ..grid import Grid  # noqa: E402  (geometry only: no Taichi)

FIELDS = ("vorticity", "speed", "pressure")
FILAMENT_COLOURS = ("black", "tab:green", "tab:orange", "tab:purple")
STREAMLINES = 28  # contour levels of psi per frame
OUTLINE = [patheffects.withStroke(linewidth=3.6, foreground="white")]  # filaments readable on any colour
ZOOM_MARGIN = 0.6  # auto zoom: filament bounding box grown by this fraction of its longest side
# frame layout in pixels (so that labels fit at every size): room for the y tick labels and
# label, the x ones, the title, and the colour bar with its labels
MARGIN_LEFT, MARGIN_BOTTOM, MARGIN_TOP, MARGIN_RIGHT = 62, 46, 24, 84
COLOURBAR_GAP, COLOURBAR_WIDTH = 8, 12


def stream_function(u: np.ndarray, dy: float) -> np.ndarray:
    """psi at the corners (nx, ny + 1) from u on the x-faces (nx, ny)."""
    psi = np.zeros((u.shape[0], u.shape[1] + 1))
    np.cumsum(u * dy, axis=1, out=psi[:, 1:])
    return psi


def centred_velocity(u: np.ndarray, v: np.ndarray, walls: bool) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) at cell centres, each the mean of the two faces around the centre."""
    uc = 0.5 * (u + np.roll(u, -1, axis=0))
    vc = 0.5 * (v[:, :-1] + v[:, 1:]) if walls else 0.5 * (v + np.roll(v, -1, axis=1))
    return uc, vc


def title_for(scene, t: float) -> str:
    """Time and the key parameters (L, G, Kb, phi = mu G L^3 / Kb) of the filaments."""
    parts = [f"t = {t:.3f}", f"G = {scene.flow.shear_rate:g}"]
    fils = scene.filaments
    if fils:
        specs = sorted({(f.length, f.bending) for f in fils})
        for length, kb in specs:
            phi = scene.fluid.mu * scene.flow.shear_rate * length**3 / kb if kb > 0 else math.inf
            parts.append(f"L = {length:g}, Kb = {kb:g}, phi = mu G L^3/Kb = {phi:.3g}")
    return "   ".join(parts)


def wrap_filaments(points: np.ndarray, lx: float) -> np.ndarray:
    """Shift each filament by whole periods so that its centroid lies in [0, lx)."""
    out = points.copy()
    for f in range(len(out)):
        cx = np.nanmean(out[f, :, 0])
        out[f, :, 0] -= math.floor(cx / lx) * lx
    return out


def auto_zoom(points: np.ndarray, geom: Grid, aspect: float | None = None,
              margin: float = ZOOM_MARGIN) -> tuple[float, float, float, float]:
    """A box around all (wrapped) filaments (points (F, N, 2), NaN-padded), inside the channel.

    The filaments' bounding box grows by ``margin`` times its longest side on every side; with
    ``aspect`` (the axes' width / height) its shorter direction then grows to that aspect, so
    that the picture fills the axes (as far as the channel allows)."""
    P = points.reshape(-1, 2)
    P = P[np.all(np.isfinite(P), axis=1)]
    lo, hi = P.min(axis=0), P.max(axis=0)
    span = max(hi - lo) if len(P) else geom.ly
    m = margin * span
    lo, hi = lo - m, hi + m
    if aspect:
        w, h = hi - lo
        grow = np.array([max(0.0, aspect * h - w), max(0.0, w / aspect - h)])
        lo, hi = lo - 0.5 * grow, hi + 0.5 * grow
    extent = np.array([geom.lx, geom.ly])
    for d in range(2):  # slide the box back into the channel before clipping it
        shift = max(0.0, -lo[d]) - max(0.0, hi[d] - extent[d])
        lo[d], hi[d] = lo[d] + shift, hi[d] + shift
    return max(0.0, lo[0]), min(geom.lx, hi[0]), max(0.0, lo[1]), min(geom.ly, hi[1])


def streamline_levels(psi: np.ndarray, ys: np.ndarray, y0: float, y1: float) -> np.ndarray:
    """Contour levels of psi that the undisturbed flow would space evenly in y.

    Even steps in psi crowd where the flow is fast (near the moving walls) and leave the slow
    centre, where the filaments are, nearly empty. So the levels are the column-mean psi at
    STREAMLINES evenly spaced heights of the box: evenly spaced lines for plain shear, and the
    disturbance (closed recirculation contours) shows against them.
    """
    heights = np.linspace(y0, y1, STREAMLINES + 2)[1:-1]
    levels = np.unique(np.round(np.interp(heights, ys, psi.mean(axis=0)), 12))
    return levels if np.ptp(levels) > 0 else np.array([])


# colour-bar labels, in the scene's units (length, time and mass units of its keys)
FIELD_LABELS = {"vorticity": "vorticity (1 / time)", "speed": "speed (length / time)",
                "pressure": "pressure (mass / time^2)"}
DISTURBANCE_LABELS = {"vorticity": "vorticity less the base shear's -G (1 / time)",
                      "speed": "speed of the flow less the base shear (length / time)"}


def colour_range(field: str, shear_rate: float, ly: float, mu: float, disturbance: bool = False) -> tuple[float, float]:
    """Fixed colour limits for a run, from its scales, so that colours mean the same in every frame.

    vorticity: the base shear's -G +- 2|G|; speed: 0 to 1.2 x the wall speed; pressure:
    +- 5 mu |G| (the viscous stress scale). Without shear (verification flows): +- 1. The
    disturbance (the flow less the base shear): vorticity +- 2|G|, speed 0 to 0.16 x the wall speed
    (a buckling pair of the paper's disturbs the flow by up to about 0.14 of it).
    """
    g = abs(shear_rate)
    if g == 0:
        return (0.0, 1.0) if field == "speed" else (-1.0, 1.0)
    if field == "vorticity":
        base = 0.0 if disturbance else -shear_rate
        return (base - 2 * g, base + 2 * g)
    if field == "speed":
        return (0.0, (0.08 if disturbance else 0.6) * g * ly)
    return (-5 * mu * g, 5 * mu * g)


class FrameDrawer:
    """Draws frames of one size and field; ``draw`` returns an (height, width, 3) uint8 image.

    The axes, ticks, labels and colour bar do not change between frames (fixed colour limits;
    a fixed zoom box), so they are drawn once and restored from a saved background; only the
    field, the streamlines, the filaments and the title are drawn per frame (blitting). With
    ``zoom: auto`` the box moves and every frame is drawn whole.
    """

    def __init__(self, geom: Grid, size=(960, 320), field="vorticity", zoom=None, points=False,
                 clim: tuple[float, float] = (-1.0, 1.0), zoom_margin: float = ZOOM_MARGIN, extend: str | None = None,
                 filaments: int = 0, base_shear: float | None = None):
        """extend: the colour bar's arrows for values outside clim (matplotlib's neither, min, max,
        both); default both, and max for speed (>= 0, its range starts at 0). filaments: how many
        the key in the top margin names (F1, F2, ... in their colours). base_shear: G, to draw
        the disturbance (the flow less u = G (y - ly/2): its speed, streamlines and vorticity)."""
        if field not in FIELDS:
            raise ValueError(f"render.field: got {field!r}; allowed: {', '.join(FIELDS)}")
        self.geom, self.field, self.zoom, self.show_points, self.clim = geom, field, zoom, points, clim
        self.base_shear = base_shear
        self.zoom_margin = zoom_margin
        self.extend = extend or ("max" if field == "speed" else "both")
        self.width, self.height = int(size[0]), int(size[1])
        dpi = 100
        self.fig = plt.Figure(figsize=(self.width / dpi, self.height / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        W, H = self.width, self.height
        # the margins in pixels, but at most these fractions of a small frame
        left, right = min(MARGIN_LEFT, 0.15 * W), min(MARGIN_RIGHT, 0.2 * W)
        bottom, top = min(MARGIN_BOTTOM, 0.2 * H), min(MARGIN_TOP, 0.12 * H)
        ax_w, ax_h = W - left - right, H - bottom - top
        self.aspect = ax_w / ax_h  # of the axes, for the auto zoom box
        self.ax = self.fig.add_axes((left / W, bottom / H, ax_w / W, ax_h / H))
        self.cax = self.fig.add_axes(((W - right + COLOURBAR_GAP) / W, bottom / H, COLOURBAR_WIDTH / W, ax_h / H))
        self._image = None
        self._title = None
        self._background = None
        self._dynamic: list = []
        self._key = []
        for f in range(filaments):  # the key: each filament's name in its colour, top left, outside the axes
            self._key.append(self.fig.text((left + 28 * f) / W, 1 - 0.5 * top / H, f"F{f + 1}",
                                           color=FILAMENT_COLOURS[f % len(FILAMENT_COLOURS)], fontsize=8,
                                           fontweight="bold", va="center", ha="left"))

    def _field(self, fields: dict) -> tuple[np.ndarray, tuple]:
        g = self.geom
        if self.field == "vorticity":  # corners x = i dx, y = j dy; append the periodic column x = lx
            data = np.concatenate([fields["vorticity"], fields["vorticity"][:1]], axis=0)
            extent = (-0.5 * g.dx, g.lx + 0.5 * g.dx, -0.5 * g.dy, (data.shape[1] - 0.5) * g.dy)
        elif self.field == "pressure":
            data = fields["p"]
            extent = (0.0, g.lx, 0.0, g.ly)
        else:
            data = np.hypot(*centred_velocity(fields["u"], fields["v"], g.walls))
            extent = (0.0, g.lx, 0.0, g.ly)
        return data, extent

    def _box(self, points):
        g = self.geom
        box = self.zoom
        if isinstance(box, str):  # auto: all filaments; F1, F2, ...: that one
            chosen = points if box == "auto" or points is None else points[int(box[1:]) - 1:int(box[1:])]
            box = auto_zoom(chosen, g, self.aspect, self.zoom_margin) if points is not None else None
        return tuple(box) if box is not None else (0.0, g.lx, 0.0, g.ly)

    def _place_colourbar(self) -> None:
        """The colour bar beside the axes as drawn (equal aspect can leave them narrower than
        their slot), the same gap away at any zoom."""
        self.ax.apply_aspect()
        pos = self.ax.get_position()
        W = self.width
        self.cax.set_position((pos.x1 + COLOURBAR_GAP / W, pos.y0, COLOURBAR_WIDTH / W, pos.height))

    def _setup(self, data, extent):
        # speed: a map light at rest, so that the filaments (which move with the slow fluid
        # near the centre line) stand out against it
        cmap = "YlGnBu" if self.field == "speed" else "RdBu_r"
        self._image = self.ax.imshow(data.T, origin="lower", extent=extent, cmap=cmap, aspect="equal",
                                     interpolation="bilinear", vmin=self.clim[0], vmax=self.clim[1])
        label = FIELD_LABELS[self.field]
        if self.base_shear is not None and self.field != "pressure":
            label = DISTURBANCE_LABELS[self.field]
        if self.field == "vorticity":  # a diverging map: say where its white is
            label += f", white at {0.5 * (self.clim[0] + self.clim[1]):.3g}"
        self.colourbar = self.fig.colorbar(self._image, cax=self.cax, label=label, extend=self.extend)
        self.ax.set_xlabel("x (the scene's length unit)")
        self.ax.set_ylabel("y")
        # with the key at the top left, the title goes to the right, clear of it on narrow frames
        self._title = self.ax.set_title(" ", fontsize=9, loc="right" if self._key else "center")
        self._image.set_animated(True)
        self._title.set_animated(True)

    def draw(self, fields: dict, points: np.ndarray | None, t: float, title: str = "") -> np.ndarray:
        """fields: u, v, p, vorticity arrays on the MAC grid (io layout); points: (F, N, 2)."""
        g, ax = self.geom, self.ax
        if self.base_shear is not None:  # the disturbance: u less G (y - ly/2) (u nodes at (j + 1/2) dy), omega less -G
            G = self.base_shear
            y_u = (np.arange(fields["u"].shape[1]) + 0.5) * g.dy
            fields = {**fields, "u": fields["u"] - G * (y_u - 0.5 * g.ly)[None, :], "vorticity": fields["vorticity"] + G}
        data, extent = self._field(fields)
        if points is not None:
            points = wrap_filaments(points, g.lx)
        if self._image is None:
            self._setup(data, extent)
        self._image.set_data(data.T)
        box = self._box(points)
        moving = self.zoom == "auto"
        if moving or self._background is None:
            ax.set_xlim(box[0], box[1])
            ax.set_ylim(box[2], box[3])
            self._place_colourbar()
            self.canvas.draw()  # the static parts (animated artists are skipped)
            self._background = self.canvas.copy_from_bbox(self.fig.bbox)
        else:
            self.canvas.restore_region(self._background)

        for artist in self._dynamic:
            artist.remove()
        self._dynamic = []
        # streamlines: contours of psi over the visible part (x wrapped across the period)
        psi = stream_function(fields["u"], g.dy)
        ys = np.arange(psi.shape[1]) * g.dy
        cols = np.arange(int(math.floor(box[0] / g.dx)) - 1, int(math.ceil(box[1] / g.dx)) + 2)
        pw = psi[cols % g.nx]
        levels = streamline_levels(pw, ys, box[2], box[3])
        if len(levels) > 1:
            self._dynamic.append(ax.contour(cols * g.dx, ys, pw.T, levels=levels, colors="0.15",
                                            linewidths=0.6, linestyles="solid"))
        if points is not None:
            for f, P in enumerate(points):
                P = P[np.all(np.isfinite(P), axis=1)]
                style = dict(color=FILAMENT_COLOURS[f % len(FILAMENT_COLOURS)], linewidth=2.0,
                             path_effects=OUTLINE)
                if self.show_points:
                    style.update(marker="o", markersize=2.5)
                for shift in (-g.lx, 0.0, g.lx):  # the periodic images that can be in view
                    self._dynamic.extend(ax.plot(P[:, 0] + shift, P[:, 1], **style))
        self._title.set_text(title or f"t = {t:.3f}")
        for artist in (self._image, *self._dynamic, self._title):
            artist.set_animated(True)
            ax.draw_artist(artist)
        return np.asarray(self.canvas.buffer_rgba())[:, :, :3].copy()

    def close(self):
        plt.close(self.fig)
