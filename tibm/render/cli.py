"""``python -m tibm render RUN_DIR`` and ``python -m tibm figures RUN_DIR --times ...``.

render: redraws the run's frames from run.h5 (one per field output) into the run folder (or
--out), as the scene's render section says, with overrides on the command line (ParaView and
VisIt open the run itself: run.xdmf, :mod:`tibm.output.xdmf`).
figures: the shape strip (shapes.png) and the streamline close-ups (streamlines.png).
Exit status 2, with one line naming the problem, for a folder that is not a readable run.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

EXIT_BAD_INPUT = 2


def _load(run_dir: Path):
    from ..io import open_run_folder

    return open_run_folder(run_dir)


def rerender(run_dir, out=None, *, field=None, zoom=None, formats=None, size=None, progress=True, force=False,
             disturbance=False):
    """Redraw the run in ``run_dir`` (one frame per field output) into ``out`` (default: the run
    folder), its scene's render section overridden by field (vorticity | speed | pressure), zoom
    (auto, F1, F2, ... or [x0, x1, y0, y1]), formats (png, mp4, gif) and size ([width, height]),
    as movie-<field>.<format> and frames-<field>/ (the run's own movie.* is never touched);
    disturbance: the flow less the base shear (movie-<field>-disturbance.*).
    Returns the MovieWriter (``count`` frames, ``paths`` per format). ValueError (one line) for a
    folder that is not a readable run, an option it cannot take, or (without ``force``) a movie
    of that name there already."""
    from ..config import Render
    from .live import render_run

    run = _load(Path(run_dir))
    update = {k: v for k, v in dict(field=field, zoom=zoom, formats=formats, size=size).items() if v is not None}
    render = Render.model_validate({**(run.scene.render or Render()).model_dump(), **update})
    n = len(run.scene.filaments)
    if isinstance(render.zoom, str) and render.zoom != "auto" and int(render.zoom[1:]) > n:
        raise ValueError(f"zoom (--zoom): got {render.zoom}; the run has {n} filament(s): allowed are auto, "
                         f"F1 ... F{n} or x0,x1,y0,y1")
    run.scene = run.scene.model_copy(update={"render": render})
    return render_run(run, None if out is None else Path(out), progress=progress, force=force,
                      disturbance=disturbance)


def render_main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="python -m tibm render", description="Redraw a saved run's frames and movie.")
    p.add_argument("run_dir", type=Path)
    p.add_argument("--out", type=Path, help="where to write (default: the run folder)")
    p.add_argument("--field", choices=("vorticity", "speed", "pressure"))
    p.add_argument("--zoom", help="auto (all filaments), F1, F2, ... (one filament), or x0,x1,y0,y1")
    p.add_argument("--formats", help="comma-separated: png,mp4,gif")
    p.add_argument("--size", help="WIDTHxHEIGHT in pixels")
    p.add_argument("--disturbance", action="store_true",
                   help="draw the flow less the base shear u = G (y - ly/2) (movie-<field>-disturbance.*)")
    p.add_argument("--force", action="store_true", help="replace a redrawn movie of the same field there")
    p.add_argument("--quiet", action="store_true")
    args = p.parse_args(argv)
    try:
        zoom = args.zoom if not args.zoom or "," not in args.zoom else [float(v) for v in args.zoom.split(",")]
        size = [int(v) for v in args.size.lower().split("x")] if args.size else None
        writer = rerender(args.run_dir, args.out, field=args.field, zoom=zoom,
                          formats=args.formats.split(",") if args.formats else None, size=size,
                          progress=not args.quiet, force=args.force, disturbance=args.disturbance)
    except ValueError as exc:
        print(f"error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"[tibm render] {writer.count} frames -> " + ", ".join(str(writer.paths[f]) for f in sorted(writer.formats)),
          file=sys.stderr)
    return 0


def paper_figures(run_dir, times, out=None) -> list[Path]:
    """The shape strip (shapes.png) and, where run.h5 holds fields, the streamline close-ups
    (streamlines.png) at the simulation times ``times``, into ``out`` (default: the run folder).
    Returns the paths written; ValueError (one line) for a run it cannot draw."""
    from .figures import shape_strip, streamline_closeups

    run = _load(Path(run_dir))
    if run.points is None:
        raise ValueError(f"{run_dir}: the run has no filaments")
    out = Path(out or run_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = [shape_strip(run, times, out / "shapes.png")]
    if run.field_time is not None and len(run.field_time):
        written.append(streamline_closeups(run, times, out / "streamlines.png"))
    return written


def figures_main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="python -m tibm figures", description="The paper's figures from a saved run.")
    p.add_argument("run_dir", type=Path)
    p.add_argument("--times", required=True, help="comma-separated simulation times, e.g. 0.3,0.5,0.7")
    p.add_argument("--out", type=Path, help="folder (default: the run folder)")
    args = p.parse_args(argv)
    try:
        written = paper_figures(args.run_dir, [float(t) for t in args.times.split(",")], args.out)
    except ValueError as exc:
        print(f"error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print("[tibm figures] " + ", ".join(map(str, written)), file=sys.stderr)
    return 0
