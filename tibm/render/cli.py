"""``python -m tibm render RUN_DIR`` and ``python -m tibm figures RUN_DIR --times ...``.

render: redraws the run's frames from run.h5 (one per field output) into the run folder (or
--out), as the scene's render section says, with overrides on the command line (ParaView and
VisIt open the run itself: run.xdmf, :mod:`tibm.xdmf`).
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


def render_main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="python -m tibm render", description="Redraw a saved run's frames and movie.")
    p.add_argument("run_dir", type=Path)
    p.add_argument("--out", type=Path, help="where to write (default: the run folder)")
    p.add_argument("--field", choices=("vorticity", "speed", "pressure"))
    p.add_argument("--zoom", help="auto (all filaments), F1, F2, ... (one filament), or x0,x1,y0,y1")
    p.add_argument("--formats", help="comma-separated: png,mp4,gif")
    p.add_argument("--size", help="WIDTHxHEIGHT in pixels")
    p.add_argument("--quiet", action="store_true")
    args = p.parse_args(argv)
    from ..config import Render
    from .live import render_run

    try:
        run = _load(args.run_dir)
        r = run.scene.render or Render()
        update = {}
        if args.field:
            update["field"] = args.field
        if args.zoom:
            update["zoom"] = args.zoom if "," not in args.zoom else [float(v) for v in args.zoom.split(",")]
        if args.formats:
            update["formats"] = args.formats.split(",")
        if args.size:
            update["size"] = [int(v) for v in args.size.lower().split("x")]
        render = Render.model_validate({**r.model_dump(), **update})
        n = len(run.scene.filaments)
        if isinstance(render.zoom, str) and render.zoom != "auto" and int(render.zoom[1:]) > n:
            raise ValueError(f"--zoom: got {render.zoom}; the run has {n} filament(s): allowed are auto, "
                             f"F1 ... F{n} or x0,x1,y0,y1")
        run.scene = run.scene.model_copy(update={"render": render})
        writer = render_run(run, args.out, progress=not args.quiet)
    except ValueError as exc:
        print(f"error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"[tibm render] {writer.count} frames -> " + ", ".join(str(writer.paths[f]) for f in sorted(render.formats)),
          file=sys.stderr)
    return 0


def figures_main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="python -m tibm figures", description="The paper's figures from a saved run.")
    p.add_argument("run_dir", type=Path)
    p.add_argument("--times", required=True, help="comma-separated simulation times, e.g. 0.3,0.5,0.7")
    p.add_argument("--out", type=Path, help="folder (default: the run folder)")
    args = p.parse_args(argv)
    from .figures import shape_strip, streamline_closeups

    try:
        times = [float(t) for t in args.times.split(",")]
        run = _load(args.run_dir)
        if run.points is None:
            raise ValueError(f"{args.run_dir}: the run has no filaments")
        out = args.out or args.run_dir
        out.mkdir(parents=True, exist_ok=True)
        written = [shape_strip(run, times, out / "shapes.png")]
        if run.field_time is not None and len(run.field_time):
            written.append(streamline_closeups(run, times, out / "streamlines.png"))
    except ValueError as exc:
        print(f"error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print("[tibm figures] " + ", ".join(map(str, written)), file=sys.stderr)
    return 0
