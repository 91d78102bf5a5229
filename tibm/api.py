"""The Python interface: what the command line does, callable from a script or a notebook.

    import tibm
    scene = tibm.scene("scenes/demo.yaml", {"time.t_end": 0.1})
    result = tibm.run(scene, "renders/demo-small")        # the run folder, as python -m tibm writes
    result.status, result.summary["steps"]
    run = result.load()                                   # the arrays (tibm.load_run)
    result = tibm.continue_run("renders/demo-small", t_end=0.2)
    analysis = tibm.analyze("renders/demo-small")         # analysis.json's content
    tibm.render_movie("renders/demo-small", field="speed", formats=["gif"])   # python -m tibm render
    tibm.figures("renders/demo-small", [0.05, 0.1])        # python -m tibm figures

* :func:`scene` builds a scene from a YAML file, a mapping or another scene, with overrides given
  as ``{"key.path": value}`` (Python values) or as the command line's ``"key.path=value"``
  strings (values read as YAML). ``"*"`` in place of a list index sets every element, as
  ``--set`` does.
* :func:`run` runs it into a folder (default ``renders/<scene name>``), or with ``out=None``
  into a temporary folder whose arrays it loads and returns (``result.run``) before deleting
  it. :func:`continue_run` carries a run folder on from its checkpoint.
* :func:`analyze` writes and returns a run folder's analysis; :func:`render_movie` redraws its movie,
  :func:`figures` draws the paper's figures.

Errors are the command line's, as exceptions with the same messages: :class:`tibm.config.SceneError`
(``problems``: one line each) for a scene, an override or a folder that cannot take the run,
:class:`RunRefused` for a run the machine cannot take (memory, the backend), :class:`tibm.checkpoint.CheckpointError`
for a checkpoint that does not fit, :class:`tibm.io.RunFolderError` for a folder that is not a
run. A run that diverges, hits a wall or is interrupted is not an error: ``result.status`` says
so, ``result.message`` says where it stopped, and the folder keeps every output written.
"""

from __future__ import annotations

import copy
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

from .config import Scene, SceneError
from .scene_file import apply_overrides, load_scene, read_scene_data, set_path, validate_scene

DEFAULT_ROOT = Path("renders")
_DEFAULT_FOLDER = Path("renders/<scene name>")  # run()'s default out: DEFAULT_ROOT / the scene's name


class RunRefused(RuntimeError):
    """The machine cannot take the run (the memory it needs, the backend asked for); ``problems``
    holds one line each, as the command line prints them."""

    def __init__(self, problems: Sequence[str]):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


@dataclass
class RunResult:
    """How a run ended: ``status`` finished | interrupted | diverged | stopped | write-failed
    (``failed``, an unexpected error, is raised instead; summary.json records it),
    ``message`` (where and why it stopped; empty when finished), ``summary`` (summary.json),
    ``path`` (the run folder; None for a run in memory) and, for a run in memory, ``run``."""

    status: str
    message: str
    summary: dict
    path: Path | None
    run: Any = None

    def load(self, fields: bool = True):
        """The run's arrays and scene (:func:`tibm.load_run`)."""
        if self.run is not None:
            return self.run
        from .io import load_run

        return load_run(self.path, fields=fields)


def scene(source: str | Path | Mapping | Scene, overrides: Mapping[str, Any] | Sequence[str] | None = None) -> Scene:
    """A validated scene from a YAML file, a scene mapping or a scene, with ``overrides``.

    On a file or a mapping the overrides apply before defaults and ``auto`` values are resolved
    (``points: auto`` follows a new length); on a Scene, to its resolved values.

    SceneError (one line per problem, as the command line prints them) if it is not valid."""
    overrides = overrides or {}
    if isinstance(source, (str, Path)):  # overrides apply to the file as written (``auto`` re-resolved), as --set does
        data, name = read_scene_data(source), Path(source).stem
        if not isinstance(data, dict):
            return validate_scene(data, name=name)
    elif isinstance(source, Scene):
        data, name = source.model_dump(mode="json"), source.name
    elif isinstance(source, Mapping):
        data, name = copy.deepcopy(dict(source)), str(source.get("name", "scene"))
    else:
        raise SceneError([f"scene: got {type(source).__name__}; a scene file, a mapping or a Scene is required"])
    if isinstance(overrides, Mapping):
        for key, value in overrides.items():
            set_path(data, key, copy.deepcopy(value))
    else:
        apply_overrides(data, list(overrides))
    return validate_scene(data, name=name)


def scenes_dir() -> Path:
    """The folder of the scenes that ship in the package (demo.yaml, the paper scenes, the sweep
    files; the repository's scenes/ is the same folder): a wheel install has it too."""
    return Path(__file__).resolve().parent / "scenes"


def _as_scene(source) -> Scene:
    return source if isinstance(source, Scene) else scene(source)


def held_run(out: Path) -> list[str]:
    """The files that say ``out`` holds a run already."""
    from .files import RUN_FILE, SUMMARY_FILE

    return [name for name in (RUN_FILE, SUMMARY_FILE) if (out / name).exists()]


def prepare_folder(out: Path, force: bool = False) -> list[str]:
    """Make ``out`` ready for a new run; SceneError if it cannot be made, or (without ``force``)
    if it holds a run already: a run is never replaced silently. With ``force`` everything the
    old run, its analysis and its drawings wrote is removed (:func:`tibm.files.run_folder_files`),
    so that no result of it survives beside the new run's; returns the names removed."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SceneError([f"--out {out}: cannot make the run folder there ({exc.strerror or exc}); "
                          "name a folder that can be created"]) from None
    held = held_run(out)
    if held and not force:
        raise SceneError([f"{out} holds a run already ({', '.join(held)}); pass --force to replace it, --out for "
                          f"another folder, or carry it on with: python -m tibm continue {out} --t-end T"])
    if not force:
        return []
    import shutil

    from .files import run_folder_files

    removed = []
    for path in run_folder_files(out):
        folder = path.is_dir() and not path.is_symlink()
        try:
            shutil.rmtree(path) if folder else path.unlink()
        except OSError as exc:  # held read-only, or by another user
            raise SceneError([f"--force: cannot remove {path} of the old run ({exc.strerror or exc}); "
                              f"removed so far: {', '.join(removed) or 'nothing'}; free it or use --out"]) from None
        removed.append(path.name + ("/" if folder else ""))
    return removed


def start(scene: Scene, out: Path, progress: bool, continue_from: Path | None = None, warn=None):
    """The simulation of ``scene`` ready to run into ``out`` (restored from ``continue_from``'s
    checkpoint), its renderer and the step it starts at. Raises RunRefused (backend, memory)
    and CheckpointError; ``warn(line)`` gets each warning (default: printed to stderr)."""
    from . import backend, resources, stability
    from .simulation import Simulation

    warn = warn or (lambda line: print(f"[tibm] warning: {line}", file=sys.stderr))
    try:
        arch = backend.init(scene.backend.arch, scene.backend.precision, quiet=not progress)
    except backend.BackendError as exc:
        raise RunRefused([str(exc)]) from None
    dt = stability.choose_dt(scene)[0]
    refusals, warnings = resources.problems(scene, dt)
    if refusals:
        raise RunRefused(refusals)
    for line in warnings + stability.dt_warnings(scene, dt):
        warn(line)
    if progress:
        for line in scene.choices:  # what an auto value became, where it changes the model
            print(f"[tibm] {line}", file=sys.stderr)
    sim = Simulation(scene, arch=arch)
    frames = 0
    if continue_from is not None:
        from . import checkpoint

        meta, state = checkpoint.read(continue_from)
        checkpoint.check_matches(meta, state, scene, sim.stepper.state(), continue_from / checkpoint.CHECKPOINT_FILE)
        if not float(state["t"]) < scene.time.t_end - 0.5 * sim.dt:
            raise checkpoint.CheckpointError(
                f"{continue_from}: the run is at t = {float(state['t']):.6g}, time.t_end is {scene.time.t_end:g}; "
                "pass --t-end with a later time")
        sim.restore(meta, state)
        frames = int(meta.get("frames", 0))
    renderer = None
    if scene.render is not None:
        from .render.live import LiveRenderer

        renderer = LiveRenderer(scene, out, keep=frames)
        for line in renderer.writer.warnings:
            warn(line)
    return sim, arch, renderer


def run(source, out: str | Path | None = _DEFAULT_FOLDER, *, progress: bool = True, force: bool = False) -> RunResult:
    """Run a scene (a Scene, a scene file or a mapping) into the folder ``out`` (default
    ``renders/<scene name>``; a folder that holds a run already needs ``force``). With
    ``out=None`` the run goes into a temporary folder, its arrays are loaded into
    ``result.run`` and the folder is deleted. Ctrl-C stops it after the step in progress."""
    sc = _as_scene(source)
    if out is None:
        with tempfile.TemporaryDirectory(prefix="tibm-") as tmp:
            result = run(sc, Path(tmp), progress=progress, force=True)
            result.run = result.load()
            result.path = None
            return result
    out = DEFAULT_ROOT / sc.name if out is _DEFAULT_FOLDER else Path(out)
    prepare_folder(out, force)
    sim, _, renderer = start(sc, out, progress)
    result = sim.run(out, progress=progress, renderer=renderer)
    return RunResult(result.status, result.message, result.summary, out)


def continue_run(run_dir: str | Path, t_end: float | None = None, *, progress: bool = True) -> RunResult:
    """Carry the run in ``run_dir`` on from its checkpoint to ``t_end`` (default: its scene's),
    appending to its run.h5 and movie; the result equals the run made in one go."""
    from .files import SCENE_FILE

    run_dir = Path(run_dir)
    if not (run_dir / SCENE_FILE).exists():
        raise SceneError([f"{run_dir}: not a run folder (no {SCENE_FILE})"])
    sc = load_scene(run_dir / SCENE_FILE, [f"time.t_end={t_end!r}"] if t_end is not None else [])
    sim, _, renderer = start(sc, run_dir, progress, continue_from=run_dir)
    result = sim.run(run_dir, progress=progress, renderer=renderer)
    return RunResult(result.status, result.message, result.summary, run_dir)


def analyze(run_dir: str | Path, *, partial: bool = False, figures: bool = False) -> dict:
    """Analyse a finished run folder (``partial``: an unfinished one too): writes analysis.json
    (and with ``figures`` the per-run figures) into it and returns the analysis. RunFolderError
    for a folder that is not a finished run with filaments."""
    from .analysis.cli import analyze_loaded, load_for_analysis

    return analyze_loaded(load_for_analysis(Path(run_dir), partial), figures)[1]


def render_movie(run_dir: str | Path, out: str | Path | None = None, *, field: str | None = None, zoom=None,
                 formats: Sequence[str] | None = None, size: Sequence[int] | None = None,
                 progress: bool = True, force: bool = False, disturbance: bool = False) -> dict:
    """Redraw a run folder's frames and movie (``python -m tibm render``), one frame per field
    output, into ``out`` (default: the run folder) as movie-<field>.<format> (frames-<field>/
    for PNGs); ``field``, ``zoom`` (auto, F1, F2, ... or [x0, x1, y0, y1]), ``formats`` and
    ``size`` override the scene's render section. Returns the path written per format.
    ValueError (one line, the command line's) for a folder it cannot draw, or (without
    ``force``) one that holds that movie already."""
    from .render.cli import rerender

    writer = rerender(run_dir, out, field=field, zoom=zoom, formats=formats, size=size, progress=progress,
                      force=force, disturbance=disturbance)
    return {f: path for f, path in writer.paths.items() if f in writer.formats}


def figures(run_dir: str | Path, times: Sequence[float], out: str | Path | None = None) -> list[Path]:
    """The paper's figures of a run folder at the simulation times ``times`` (``python -m tibm
    figures``): shapes.png and, where run.h5 holds fields, streamlines.png, into ``out``
    (default: the run folder). Returns the paths written."""
    from .render.cli import paper_figures

    return paper_figures(run_dir, list(times), out)
