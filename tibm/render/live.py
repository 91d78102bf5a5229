"""Frames drawn during a run, from the live fields, and frames redrawn from a saved run.

Both paths use one :class:`~tibm.render.frames.FrameDrawer` and one
:class:`~tibm.render.movie.MovieWriter`, so a live movie and ``python -m tibm render RUN_DIR``
look the same. This module does not import Taichi: the live renderer only reads the stepper's
NumPy arrays.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..grid import Grid
from .frames import FrameDrawer, colour_range, title_for
from .movie import MovieWriter


def drawer_for(scene, disturbance: bool = False, **options) -> FrameDrawer:
    """The scene's frame drawer (its render section); ``disturbance``: of the flow less the base
    shear; ``options`` go to :class:`FrameDrawer`."""
    d, r = scene.domain, scene.render or type(scene).model_fields["render"].default  # render: off: the defaults
    geom = Grid.from_scene(scene)
    shear = scene.flow.shear_rate if scene.boundary.y == "walls" else 0.0
    options.setdefault("clim", colour_range(r.field, shear, d.ly, scene.fluid.mu, disturbance))
    options.setdefault("filaments", len(scene.filaments))
    options.setdefault("base_shear", shear if disturbance else None)
    return FrameDrawer(geom, size=r.size, field=r.field, zoom=r.zoom, points=r.points, **options)


class LiveRenderer:
    """Called by the simulation every ``render.interval``: draws and appends a frame."""

    def __init__(self, scene, out_dir: Path, keep: int = 0):
        """keep: frames of the folder's movie to go on from (a continued run)."""
        self.scene = scene
        self.drawer = drawer_for(scene)
        self.writer = MovieWriter(out_dir, scene.render.formats, scene.render.fps, keep=keep)

    @property
    def frames(self) -> int:
        """Frames drawn so far, those kept from before a continuation included."""
        return self.writer.count

    def __call__(self, stepper) -> None:
        fields = {"u": stepper.u, "v": stepper.v, "p": stepper.p, "vorticity": stepper.vorticity()}
        points = stepper.layout.padded(stepper.X) if stepper.has_filaments else None
        self.writer.append(self.drawer.draw(fields, points, stepper.t, title_for(self.scene, stepper.t)))

    def close(self) -> None:
        self.writer.close()
        self.drawer.close()


def redrawn_names(field: str) -> tuple[str, str]:
    """(movie stem, frames folder) of a redrawn movie of ``field``: ``movie-<field>`` and
    ``frames-<field>``, beside (never over) the movie the run drew as it went (movie.*, frames/)."""
    return f"movie-{field}", f"frames-{field}"


def draw_output(run, k: int, drawer: FrameDrawer) -> np.ndarray:
    """The frame of a saved run's k-th field output (its filaments at the output time nearest it);
    a run loaded without its fields has that output read alone."""
    from ..io import field_output

    t = float(run.field_time[k])
    if run.fields:
        fields = {name: run.fields[name][k] for name in ("u", "v", "p", "vorticity")}
    else:
        fields = field_output(run.path, k)
    points = None if run.points is None else run.points[int(np.argmin(np.abs(run.time - t)))]
    return drawer.draw(fields, points, t, title_for(run.scene, t))


def render_run(run, out_dir: Path | None = None, progress: bool = True, force: bool = False,
               disturbance: bool = False) -> MovieWriter:
    """Redraw a saved run's frames (one per field output) into ``out_dir`` (default: the run),
    as movie-<field>.<format> and frames-<field>/ (:func:`redrawn_names`). ValueError if those
    exist already, unless ``force`` (then they are replaced). ``disturbance``: the flow less the
    base shear (:class:`~tibm.render.frames.FrameDrawer`), as movie-<field>-disturbance.*."""
    import shutil

    from tqdm import tqdm

    scene = run.scene
    if scene.render is None:
        scene = scene.model_copy(update={"render": type(scene).model_fields["render"].default})
    if run.field_time is None or len(run.field_time) == 0:
        raise ValueError(f"{run.path}: run.h5 holds no flow fields (output.field_interval was 0)")
    out_dir = Path(out_dir or run.path)
    stem, frames_dir = redrawn_names(scene.render.field + ("-disturbance" if disturbance else ""))
    targets = {"mp4": out_dir / f"{stem}.mp4", "gif": out_dir / f"{stem}.gif", "png": out_dir / frames_dir}
    there = [targets[f] for f in sorted(scene.render.formats) if targets[f].exists()]
    if there and not force:
        raise ValueError(f"{out_dir} holds {', '.join(p.name for p in there)} already; pass --force to replace "
                         f"{'it' if len(there) == 1 else 'them'}, or --out for another folder")
    for path in there:
        shutil.rmtree(path) if path.is_dir() else path.unlink()
    drawer = drawer_for(scene, disturbance)
    writer = MovieWriter(out_dir, scene.render.formats, scene.render.fps, stem=stem, frames_dir=frames_dir)
    try:
        for k in tqdm(range(len(run.field_time)), desc="frames", disable=not progress, unit="frame"):
            writer.append(draw_output(run, k, drawer))
    finally:
        writer.close()
        drawer.close()
    return writer
