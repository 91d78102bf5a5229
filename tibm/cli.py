"""Command line.

    python -m tibm SCENE.yaml [--out DIR] [--set key.path=value ...] [--force]     run a scene
    python -m tibm run SCENE.yaml ...                                               the same
    python -m tibm continue RUN_DIR [--t-end T]                                    carry a run on
    python -m tibm scenes [--copy DIR]                                             the shipped scenes
    python -m tibm render RUN_DIR [--field ...] [--zoom ...] [--formats ...]         frames, movie
    python -m tibm figures RUN_DIR --times 0.3,0.5                                 paper figures
    python -m tibm analyze RUN_DIR [RUN_DIR ...]                                    orbit class, tumbles
    python -m tibm sweep SWEEP.yaml [--tier ...] [--workers N | --dask-local N]      parametric study
    python -m tibm ml DATASET.csv [--out DIR]                                       classifiers, Table 2
    python -m tibm predict --length 0.2 --bending 0.01 --shear-rate 16               predicted class
    python -m tibm study SWEEP_DIR                                                  the paper's report
    python -m tibm bench [--arch ...]                                               benchmark
    python -m tibm gallery [--only NAME]                                            examples gallery

Exit status: 0 finished; 2 bad scene or usage (one line per problem, no traceback);
3 diverged (the guard's message names step, time, quantity and a remedy) or stopped (a filament
within the delta kernel's reach of a wall); 4 writing the run folder failed (a full disk);
5 a sweep folder in use by another sweep; 130 interrupted.
Whatever happens, the run folder keeps every output written before the stop.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from pathlib import Path

EXIT_OK, EXIT_SCENE, EXIT_DIVERGED, EXIT_WRITE_FAILED, EXIT_INTERRUPTED = 0, 2, 3, 4, 130
SUBCOMMANDS = {  # name: (module, function taking the remaining arguments)
    "continue": (".cli", "continue_main"),
    "scenes": (".cli", "scenes_main"),
    "render": (".render.cli", "render_main"),
    "figures": (".render.cli", "figures_main"),
    "analyze": (".analysis.cli", "analyze_main"),
    "sweep": (".sweep.cli", "main"),
    "ml": (".ml.cli", "ml_main"),
    "predict": (".ml.cli", "predict_main"),
    "study": (".study", "main"),
    "bench": (".bench.cli", "main"),
    "gallery": (".gallery", "main"),
}
SUMMARIES = {  # one line each, for python -m tibm --help
    "run": "run a scene file (the default: python -m tibm SCENE.yaml)",
    "continue": "carry an interrupted or finished run on from its checkpoint",
    "scenes": "list the scenes that ship with tibm, or copy them where you work (--copy DIR)",
    "render": "frames and a movie of a finished run",
    "figures": "streamline close-ups and the shape strip of a run at chosen times",
    "analyze": "orbit class, tumbles, spectra of runs (analysis.json, figures)",
    "sweep": "a parametric sweep of scenes, resumable, local pool or dask",
    "ml": "the classifiers on a sweep's dataset.csv (Table 2, honest CV, a saved model)",
    "predict": "the orbit class a saved model predicts for L, Kb, G",
    "study": "the paper's report (or the interaction report) from a sweep folder",
    "bench": "benchmarks: step cost, work-precision, stability, hard cases",
    "gallery": "run every shipped scene and write the examples gallery (docs/gallery.md)",
}


def _usage() -> str:
    width = max(map(len, SUMMARIES))
    return ("usage: python -m tibm SCENE.yaml [--out DIR] [--set KEY=VALUE ...]\n"
            "       python -m tibm COMMAND [ARGS]   (python -m tibm COMMAND --help for its arguments)\n"
            "       python -m tibm --version\n\n"
            "Immersed-boundary filaments in shear flow.\n\ncommands:\n"
            + "".join(f"  {name:<{width}}  {line}\n" for name, line in SUMMARIES.items()))


def _unknown_command(word: str) -> int:
    import difflib

    close = difflib.get_close_matches(word, list(SUMMARIES), n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    print(f"error: unknown command {word!r}{hint} (commands: {', '.join(SUMMARIES)}; or a scene file)",
          file=sys.stderr)
    return EXIT_SCENE


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m tibm run",
        description="Run a tibm scene: immersed-boundary filaments in shear flow (python -m tibm SCENE.yaml "
                    "is the same).",
    )
    p.add_argument("scene", help="scene YAML file (see scenes/ and docs/scenes.md)")
    p.add_argument("--out", type=Path, help="run folder (default: renders/<scene name>/)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY.PATH=VALUE",
                   help="override a scene key, e.g. --set flow.shear_rate=32 --set filaments.0.bending=0.01")
    p.add_argument("--arch", choices=("cpu", "cuda", "auto"), help="override backend.arch")
    p.add_argument("--quiet", action="store_true",
                   help="print warnings and errors only (no banner, progress or summary lines)")
    p.add_argument("--force", action="store_true", help="replace a run already in the run folder")
    return p


def _looks_like_a_scene(word: str) -> bool:
    """A path rather than a command: it exists, names a folder, or ends like a YAML file."""
    return Path(word).exists() or "/" in word or word.endswith((".yaml", ".yml"))


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] and argv[0] in SUBCOMMANDS:
        module, function = SUBCOMMANDS[argv[0]]
        # imported on demand: a plain run does not load matplotlib, scikit-learn or dask
        return getattr(importlib.import_module(module, __package__), function)(argv[1:])
    if not argv or argv[0] in ("-h", "--help"):
        print(_usage(), end="")
        return EXIT_OK if argv else EXIT_SCENE
    if argv[0] == "--version":
        from .version import __version__

        print(f"tibm {__version__}")
        return EXIT_OK
    if argv[0] == "run":
        argv = argv[1:]
    elif not argv[0].startswith("-") and not _looks_like_a_scene(argv[0]):
        return _unknown_command(argv[0])
    args = _parser().parse_args(argv)
    if args.quiet:  # warnings and errors only: not even Taichi's banner (printed when it is imported)
        os.environ["ENABLE_TAICHI_HEADER_PRINT"] = "0"
    from .config import SceneError
    from .scene_file import load_scene

    overrides = list(args.overrides)
    if args.arch:
        overrides.append(f"backend.arch={args.arch}")
    try:
        scene = load_scene(args.scene, overrides)
    except SceneError as exc:
        _scene_problems(args.scene, overrides, exc.problems)
        return EXIT_SCENE

    from .api import DEFAULT_ROOT, prepare_folder

    out = args.out or DEFAULT_ROOT / scene.name

    try:
        removed = prepare_folder(out, args.force)
    except SceneError as exc:
        print(f"error: {exc.problems[0]}", file=sys.stderr)
        return EXIT_SCENE
    if removed:  # printed with --quiet too: files went
        print(f"[tibm] --force: removed the old run's {', '.join(removed)} from {out}", file=sys.stderr)
    return _execute(scene, out, args.quiet)


def _scene_problems(path: str, overrides: list[str], problems: list[str]) -> None:
    """Print why a scene did not load, blaming what is at fault: a file that is not there, the
    file itself, or (when the file alone is valid) the --set overrides."""
    from .config import SceneError
    from .scene_file import load_scene

    if not Path(path).is_file():
        print(f"error: {path}: no such scene file" if not Path(path).exists() else
              f"error: {path}: a folder, not a scene file", file=sys.stderr)
        return
    if overrides:
        try:
            load_scene(path)
        except SceneError:
            pass
        else:
            print(f"error: --set {' --set '.join(overrides)}: not valid for scene {path}:", file=sys.stderr)
            for line in problems:
                print(f"  {line}", file=sys.stderr)
            return
    print(f"error: scene file {path} is not valid:", file=sys.stderr)
    for line in problems:
        print(f"  {line}", file=sys.stderr)


def _next_steps(out: Path, status: str) -> str:
    """The end line's second half: what the run folder holds and the command that comes next."""
    from .files import GRID_FILE, RUN_FILE, SUMMARY_FILE, XDMF_FILE

    files = [name for name in (RUN_FILE, SUMMARY_FILE, "checkpoint.npz", XDMF_FILE, GRID_FILE, "movie.mp4", "movie.gif")
             if (out / name).exists()]
    if status in ("finished", "interrupted"):
        then = (f"python -m tibm analyze {out}" if status == "finished"
                else f"python -m tibm continue {out} to go on, python -m tibm analyze {out}")
    else:
        then = f"python -m tibm analyze {out} for the outputs up to the stop"
    return f"{out} holds {', '.join(files)}; next: {then}"


def _execute(scene, out: Path, quiet: bool, run_dir: Path | None = None) -> int:
    """Run ``scene`` into ``out``; with ``run_dir``, continue that run from its checkpoint
    (:func:`tibm.api.start`), printing what the run does and how it ended."""
    from .api import RunRefused, start
    from .checkpoint import CheckpointError

    try:
        sim, arch, renderer = start(scene, out, progress=not quiet, continue_from=run_dir)
    except RunRefused as exc:
        for line in exc.problems:
            print(f"error: {line}", file=sys.stderr)
        return EXIT_SCENE
    except CheckpointError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_SCENE
    if not quiet:
        what = f"from t = {sim.stepper.t:.6g} (step {sim.stepper.step_count}) " if run_dir is not None else ""
        print(f"[tibm] {scene.name}: {sim.stepper.grid.nx}x{sim.stepper.grid.ny}, {len(scene.filaments)} filament(s), "
              f"{sim.n_steps - sim.stepper.step_count} steps of dt = {sim.dt:g} {what}on {arch}/"
              f"{scene.backend.precision} -> {out}", file=sys.stderr)
    for line in scene.model_warnings():  # printed with --quiet too: they qualify the results
        print(f"[tibm] warning: {line}", file=sys.stderr)
    # Ctrl-C and SIGTERM stop the run after the step in progress (Simulation.run catches them)
    start_step = sim.stepper.step_count
    result = sim.run(out, progress=not quiet, renderer=renderer)
    s = result.summary
    if result.status == "finished":
        if quiet:
            return EXIT_OK
        lc = s["max_length_change"]
        lc_txt = f", max length change {max(lc) * 100:.3g} %" if lc else ""
        cost = s.get("coupling") or {}
        solves = f", {cost['fluid_solves_per_step']:.2f} fluid solves a step" if "fluid_solves_per_step" in cost else ""
        part = (f"{s['steps']} steps in {s['wall_time_s']:.1f} s" if run_dir is None else
                f"{s['steps']} steps, {s['steps'] - start_step} of them in this continuation")
        print(f"[tibm] finished: {part} ({s['steps_per_second']:.1f} steps/s{solves}), "
              f"max div {s['max_divergence']:.2e}{lc_txt}", file=sys.stderr)
        print(f"[tibm] {_next_steps(out, result.status)}", file=sys.stderr)
        return EXIT_OK
    print(f"[tibm] {result.message}", file=sys.stderr)  # it names what happened, where and what is kept
    print(f"[tibm] {_next_steps(out, result.status)}", file=sys.stderr)
    if result.status == "write-failed":
        from .output.hdf5 import ABANDONED

        if ABANDONED:  # an HDF5 file whose write failed crashes the process when it is released
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(EXIT_WRITE_FAILED)
        return EXIT_WRITE_FAILED
    return EXIT_DIVERGED if result.status in ("diverged", "stopped") else EXIT_INTERRUPTED


def continue_main(argv: list[str]) -> int:
    """python -m tibm continue RUN_DIR [--t-end T]: carry a run on from its checkpoint."""
    p = argparse.ArgumentParser(
        prog="python -m tibm continue",
        description="Carry an interrupted or finished run on from its checkpoint (RUN_DIR/checkpoint.npz), "
                    "appending to its run.h5 and movie. The result equals the run made in one go.")
    p.add_argument("run_dir", type=Path, help="a run folder written by python -m tibm")
    p.add_argument("--t-end", type=float, help="the new final time (default: the scene's time.t_end)")
    p.add_argument("--quiet", action="store_true", help="print warnings and errors only")
    args = p.parse_args(argv)
    if args.quiet:
        os.environ["ENABLE_TAICHI_HEADER_PRINT"] = "0"
    from .config import SceneError
    from .scene_file import load_scene
    from .files import SCENE_FILE

    scene_path = args.run_dir / SCENE_FILE
    if not scene_path.exists():
        print(f"error: {args.run_dir}: not a run folder (no {SCENE_FILE})", file=sys.stderr)
        return EXIT_SCENE
    try:
        scene = load_scene(scene_path, [f"time.t_end={args.t_end!r}"] if args.t_end is not None else [])
    except SceneError as exc:
        print(f"error: {scene_path} is not valid:", file=sys.stderr)
        for line in exc.problems:
            print(f"  {line}", file=sys.stderr)
        return EXIT_SCENE
    return _execute(scene, args.run_dir, args.quiet, run_dir=args.run_dir)


def scenes_main(argv: list[str]) -> int:
    """python -m tibm scenes [--copy DIR]: the scenes that ship in the package, listed or copied."""
    import shutil

    from .api import scenes_dir

    p = argparse.ArgumentParser(
        prog="python -m tibm scenes",
        description="List the scenes that ship with tibm (the package's own copy, present in a wheel install), or "
                    "copy them into a folder to run and edit: python -m tibm DIR/demo.yaml.")
    p.add_argument("--copy", type=Path, metavar="DIR", help="copy every shipped scene (and sweep file) into DIR")
    p.add_argument("--force", action="store_true", help="with --copy: replace files of the same name in DIR")
    args = p.parse_args(argv)
    root = scenes_dir()
    files = sorted(path.relative_to(root) for path in root.rglob("*.yaml"))
    if args.copy is None:
        for rel in files:
            first = (root / rel).read_text().splitlines()[0].lstrip("# ").strip()
            print(f"{rel.as_posix():<28} {first}")
        print(f"({len(files)} files in {root}; python -m tibm scenes --copy DIR puts them where you work)")
        return EXIT_OK
    there = [rel.as_posix() for rel in files if (args.copy / rel).exists()]
    if there and not args.force:
        print(f"error: --copy {args.copy}: holds {', '.join(there[:3])}{' ...' if len(there) > 3 else ''} already; "
              "pass --force to replace them, or name another folder", file=sys.stderr)
        return EXIT_SCENE
    try:
        for rel in files:
            (args.copy / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(root / rel, args.copy / rel)
    except OSError as exc:  # a file where the folder should be, no permission, a full disk
        print(f"error: --copy {args.copy}: cannot write there ({exc.strerror or exc}); name another folder",
              file=sys.stderr)
        return EXIT_SCENE
    print(f"[tibm] {len(files)} scenes -> {args.copy}; run one with: python -m tibm {args.copy / 'demo.yaml'}")
    return EXIT_OK
