"""The examples gallery: every scene that ships in ``scenes/``, run as it ships, with the last
frame of its movie, its figures and the commands that made them.

    python -m tibm gallery [--scenes scenes] [--runs renders/examples] [--docs docs]
                           [--only NAME ...] [--set key.path=value ...]

For each run scene (sweep files are listed on the page, not run) it

1. runs the scene into ``RUNS/SLUG`` (``hard/drift.yaml`` -> ``hard-drift``); a folder that holds
   a run of the same resolved scene that ended by itself (finished, or stopped by a guard) is
   kept, so the command picks up where it stopped;
2. for a scene with filaments, analyses the run (``python -m tibm analyze``: angle.png,
   shape.png) and draws the shape strip at a quarter, half and three quarters of t_end
   (``python -m tibm figures``: shapes.png);
3. draws the run's last frame (frame.png: from its last field output, else the movie's last
   frame) and copies those figures into ``DOCS/gallery/SLUG/``, and
   records what the run measured (orbit classes, tumbles, steps, wall time, the machine) in
   ``DOCS/gallery/gallery.json``;
4. writes the page ``DOCS/gallery.md`` from gallery.json (:func:`page`).

``tests/test_gallery.py`` checks that the committed page is :func:`page` of the committed
gallery.json, that it holds every shipped scene, and that each entry was made from the scene
file as it is now (``scene_sha256``) and of the scene as it resolves now, defaults filled in
(``resolved_sha256``): a scene edited, or a default changed, since its gallery entry fails the
suite until ``python -m tibm gallery --only NAME`` is run.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import sys
from pathlib import Path

import yaml

from .api import scene as build_scene

GALLERY_FILE = "gallery.json"
PAGE_FILE = "gallery.md"
IMAGES = "gallery"  # DOCS/IMAGES/SLUG/*.png
STRIP_FRACTIONS = (0.25, 0.5, 0.75)  # of t_end: the shape strip's times
FIGURES = ("angle.png", "shape.png", "shapes.png")
EXIT_BAD_INPUT, EXIT_WRITE_FAILED = 2, 4  # as python -m tibm


def is_sweep_file(data) -> bool:
    """A sweep file (``python -m tibm sweep``) rather than a scene: a ``base`` scene and only the
    sweep keys."""
    from .sweep.spec import SWEEP_KEYS

    return isinstance(data, dict) and "base" in data and set(data) <= set(SWEEP_KEYS)


def shipped(scenes: Path) -> tuple[list[Path], list[Path]]:
    """The run scenes and the sweep files under ``scenes``, each sorted by path."""
    runs, sweeps = [], []
    for path in sorted(scenes.rglob("*.yaml")):
        (sweeps if is_sweep_file(yaml.safe_load(path.read_text())) else runs).append(path)
    return runs, sweeps


def entry_name(path: Path, scenes: Path) -> str:
    """The scene's name in the gallery: its path under ``scenes`` without .yaml (hard/drift)."""
    return path.relative_to(scenes).with_suffix("").as_posix()


def slug(name: str) -> str:
    return name.replace("/", "-")


def description(path: Path) -> str:
    """The scene file's leading comment, its lines joined."""
    lines = []
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.lstrip("#").strip())
    return " ".join(line for line in lines if line)


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def resolved_sha256(sc) -> str:
    """SHA-256 of the resolved scene (every default filled in): it changes with a default, which
    the file's own hash does not see."""
    from .scene_file import scene_to_yaml

    return hashlib.sha256(scene_to_yaml(sc).encode()).hexdigest()


def strip_times(t_end: float) -> list[float]:
    return [round(f * t_end, 6) for f in STRIP_FRACTIONS]


ENDED = ("finished", "diverged", "stopped")  # a run that ended by itself (not interrupted): kept


def _finished_run_of(sc, out: Path) -> bool:
    """``out`` holds a run of exactly this resolved scene that ended by itself (a guard's stop is
    where the scene ends: running it again stops there again)."""
    from .scene_file import load_scene
    from .files import SCENE_FILE, SUMMARY_FILE

    try:
        summary = json.loads((out / SUMMARY_FILE).read_text())
        kept = load_scene(out / SCENE_FILE)
    except (OSError, ValueError):
        return False
    return summary.get("status") in ENDED and kept.model_dump() == sc.model_dump()


def last_frame(movie: Path):
    """The last frame of an mp4 (PyAV): an (height, width, 3) uint8 array."""
    import av

    frame = None
    with av.open(str(movie)) as container:
        for frame in container.decode(video=0):
            pass
    return None if frame is None else frame.to_ndarray(format="rgb24")


def final_frame(loaded):
    """A loaded run's last frame: drawn now from its last field output where it saved fields
    (exact, and in the current frame style), else the last frame of its movie; None without either."""
    from .render.live import draw_output, drawer_for

    if loaded.field_time is not None and len(loaded.field_time):
        drawer = drawer_for(loaded.scene)
        try:
            return draw_output(loaded, len(loaded.field_time) - 1, drawer)
        finally:
            drawer.close()
    movie = loaded.path / "movie.mp4"
    return last_frame(movie) if movie.exists() else None


def make_entry(path: Path, scenes: Path, runs: Path, images: Path, overrides: list[str], progress: bool) -> dict:
    """Run (or keep) one scene, write its images into ``images/SLUG`` and return its entry."""
    from .api import run
    from .io import load_run

    name = entry_name(path, scenes)
    sc = build_scene(path, overrides)
    out = runs / slug(name)
    if not _finished_run_of(sc, out):
        result = run(sc, out, progress=progress, force=True)
        if result.status != "finished":
            print(f"[tibm gallery] {name}: {result.status}: {result.message}", file=sys.stderr)
    loaded = load_run(out, fields=False)
    target = images / slug(name)
    if target.exists():
        shutil.rmtree(target)
    target.mkdir(parents=True)
    written, analysis = _images(loaded, out, target)
    summary = loaded.summary
    entry = {
        "name": name, "file": path.as_posix(), "scene_sha256": sha256(path), "resolved_sha256": resolved_sha256(sc),
        "description": description(path),
        "overrides": list(overrides), "run": out.as_posix(), "images": written,
        "status": summary.get("status"), "message": summary.get("message", ""),
        "grid": summary.get("grid"), "steps": summary.get("steps"), "final_time": summary.get("final_time"),
        "dt": summary.get("dt"), "wall_time_s": summary.get("wall_time_s"),
        "arch": summary.get("arch"), "precision": summary.get("precision"),
        "max_length_change": summary.get("max_length_change", []),
        "filaments": [{"name": f["name"], "orbit_class": f["orbit_class"], "tumbles": f["tumbles"]["count"]}
                      for f in (analysis or {}).get("filaments", [])],
        "strip_times": strip_times(sc.time.t_end) if sc.filaments else [],
    }
    return entry


def _images(loaded, out: Path, target: Path) -> tuple[list[str], dict | None]:
    """frame.png (the run's last frame, :func:`final_frame`) and, for a run with filaments, its
    figures, copied into ``target``: the file names written and the run's analysis (None without
    filaments)."""
    import imageio.v3 as iio

    from .analysis.cli import analyze_loaded
    from .render.figures import shape_strip

    written = []
    frame = final_frame(loaded)
    if frame is not None:
        iio.imwrite(target / "frame.png", frame)
        written.append("frame.png")
    analysis = None
    if loaded.points is not None and loaded.points.shape[1] > 0 and loaded.time.size >= 4:
        analysis = analyze_loaded(loaded, figures=True)[1]  # analysis.json and the per-run figures
        shape_strip(loaded, strip_times(loaded.scene.time.t_end), out / "shapes.png")
        for figure in FIGURES:
            shutil.copyfile(out / figure, target / figure)
            written.append(figure)
    return written, analysis


def _fmt_run(e: dict) -> str:
    grid = "x".join(str(n) for n in e["grid"]) if e.get("grid") else "?"
    wall = f"{e['wall_time_s']:.0f} s" if e.get("wall_time_s") is not None else "?"
    text = (f"{grid} grid, dt = {e['dt']:g}, {e['steps']} steps to t = {e['final_time']:.4g} in {wall} "
            f"({e['arch']}, {e['precision']}); status {e['status']}")
    if e.get("message"):
        text += f": {e['message']}"
    if e.get("max_length_change"):
        text += f"; largest length change {max(e['max_length_change']):.2%}"
    return text + "."


def commands(e: dict) -> list[str]:
    """The commands that made the entry's run and figures."""
    sets = "".join(f" --set {o}" for o in e["overrides"])
    lines = [f"python -m tibm {e['file']} --out {e['run']}{sets}"]
    if e["filaments"]:
        lines += [f"python -m tibm analyze {e['run']}",
                  f"python -m tibm figures {e['run']} --times {','.join(f'{t:g}' for t in e['strip_times'])}"]
    return lines


def _entry_section(e: dict) -> list[str]:
    name, folder = e["name"], f"{IMAGES}/{slug(e['name'])}"
    out = [f"## {name}", "", e["description"], "", _fmt_run(e), ""]
    if e["filaments"]:
        out += ["| filament | orbit class | tumbles |", "|---|---|---|"]
        out += [f"| {f['name']} | {f['orbit_class']} | {f['tumbles']} |" for f in e["filaments"]] + [""]
    out += ["```", *commands(e), "```", ""]
    captions = {"frame.png": "the run's last frame", "angle.png": "inclination over time, tumbles marked",
                "shape.png": "turning, end-to-end length and lobes over time",
                "shapes.png": "the shapes at " + ", ".join(f"t = {t:g}" for t in e["strip_times"])}
    for image in e["images"]:
        out += [f"![{name}: {captions[image]}]({folder}/{image})", "", f"*{captions[image]}*", ""]
    return out


def page(gallery: dict) -> str:
    """docs/gallery.md from gallery.json's content."""
    lines = [
        "# Examples gallery", "",
        "Every scene that ships in `scenes/`, run as it ships, with its last frame, "
        "its figures and the commands that made them. Run on " + gallery["machine"] + ", beside other "
        "work: the wall times say what a run costs, not how fast it can go ([performance.md](performance.md) "
        "has the timings).", "",
        "`python -m tibm gallery` remakes the whole page (it keeps the runs it finds finished in "
        f"`{gallery['runs']}/`); `--only NAME` remakes one entry.", "",
        "The sweep files run many scenes each and are not shown here: " +
        ", ".join(f"`{s}`" for s in gallery["sweeps"]) + " ([sweeps.md](sweeps.md)).", "",
    ]
    for e in gallery["entries"]:
        lines += _entry_section(e)
    return "\n".join(lines).rstrip() + "\n"


def build(scenes: Path, runs: Path, docs: Path, only: list[str] = (), overrides: list[str] = (),
          progress: bool = True) -> dict:
    """Run the gallery and write DOCS/gallery/gallery.json and DOCS/gallery.md; returns gallery.json's content."""
    from .resources import machine

    scene_files, sweeps = shipped(scenes)
    names = {entry_name(p, scenes): p for p in scene_files}
    unknown = sorted(set(only) - set(names))
    if unknown:
        raise ValueError(f"--only: got {', '.join(unknown)}; allowed: {', '.join(names)}")
    images = docs / IMAGES
    kept = {}
    if (images / GALLERY_FILE).exists():
        try:
            kept = {e["name"]: e for e in json.loads((images / GALLERY_FILE).read_text())["entries"]}
        except (ValueError, KeyError, TypeError) as exc:
            raise ValueError(f"{images / GALLERY_FILE}: unreadable ({exc!r}); delete it and run the whole "
                             "gallery again") from None
    entries = []
    for name, path in names.items():
        if only and name not in only and name in kept:
            entries.append(kept[name])
            continue
        print(f"[tibm gallery] {name}", file=sys.stderr)
        entries.append(make_entry(path, scenes, runs, images, list(overrides), progress))
    gallery = {"machine": machine(), "runs": runs.as_posix(), "sweeps": [p.as_posix() for p in sweeps],
               "entries": entries}
    images.mkdir(parents=True, exist_ok=True)
    (images / GALLERY_FILE).write_text(json.dumps(gallery, indent=1) + "\n")
    (docs / PAGE_FILE).write_text(page(gallery))
    return gallery


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="python -m tibm gallery",
                                description="Run every shipped scene and write the examples gallery.")
    p.add_argument("--scenes", type=Path, default=Path("scenes"), help="the scene folder (default scenes)")
    p.add_argument("--runs", type=Path, default=Path("renders/examples"), help="the run folders (default renders/examples)")
    p.add_argument("--docs", type=Path, default=Path("docs"), help="where gallery.md and gallery/ go (default docs)")
    p.add_argument("--only", action="append", default=[], metavar="NAME", help="remake this entry only (repeatable)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="an override for every scene (a small grid for a quick look)")
    p.add_argument("--quiet", action="store_true")
    args = p.parse_args(argv)
    from .config import SceneError

    if not args.scenes.is_dir():
        print(f"error: --scenes: got {args.scenes}; not a folder", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        gallery = build(args.scenes, args.runs, args.docs, args.only, args.overrides, progress=not args.quiet)
    except (ValueError, SceneError) as exc:
        print(f"error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:  # a full disk, a folder it may not write: what was written stays
        print(f"error: writing the gallery failed: {exc}", file=sys.stderr)
        return EXIT_WRITE_FAILED
    print(f"[tibm gallery] {len(gallery['entries'])} scenes -> {args.docs / PAGE_FILE}", file=sys.stderr)
    return 0
