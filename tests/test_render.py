"""Headless frames, streamlines from the stream function, movies, and the render commands."""


import imageio.v3 as iio
import numpy as np
import pytest

import tibm
from tibm.cli import main
from tibm.scene_file import load_scene
from tibm.grid import Grid
from tibm.render.frames import FrameDrawer, stream_function
from tibm.render.live import LiveRenderer
from tibm.render.movie import MovieWriter
from tibm.simulation import Simulation

GEOM = Grid(2.0, 0.5, 64, 16, True)


def vortex_fields(geom=GEOM, x0=1.0, y0=0.25, sigma=0.06):
    """A discretely divergence-free field from psi = exp(-r^2 / sigma^2) at the corners."""
    x = np.arange(geom.nx)[:, None] * geom.dx
    y = np.arange(geom.ny + 1)[None, :] * geom.dy
    psi = np.exp(-((x - x0) ** 2 + (y - y0) ** 2) / sigma**2)
    psi -= psi[:, :1]  # zero on the bottom wall
    u = np.diff(psi, axis=1) / geom.dy  # u = dpsi/dy on x-faces
    v = -(np.roll(psi, -1, axis=0) - psi) / geom.dx  # v = -dpsi/dx on y-faces
    v[:, [0, -1]] = 0.0
    vort = np.zeros((geom.nx, geom.ny + 1))
    return {"u": u, "v": v, "p": np.zeros((geom.nx, geom.ny)), "vorticity": vort}, psi


def test_frame_has_the_requested_size():
    fields, _ = vortex_fields()
    d = FrameDrawer(GEOM, size=(321, 163))
    img = d.draw(fields, None, 0.0)
    assert img.shape == (163, 321, 3) and img.dtype == np.uint8


def test_filament_pixels_are_where_the_filament_is():
    fields, _ = vortex_fields()
    fields["u"][:] = 0.0
    d = FrameDrawer(GEOM, size=(800, 260))
    xs = np.linspace(0.4, 1.6, 50)
    points = np.stack([np.column_stack([xs, np.full(50, 0.2)])])  # one filament: a horizontal line
    img = d.draw(fields, points, 0.0).astype(int)
    to_px = d.ax.transData.transform
    for x in (0.5, 1.0, 1.5):
        px, py = to_px((x, 0.2))
        row, col = int(round(d.height - py)), int(round(px))
        assert img[row - 1:row + 2, col].min() < 60  # black line (F1)
    px, py = to_px((1.0, 0.4))  # away from the filament: the colour map's light centre
    assert img[int(round(d.height - py)), int(round(px))].min() > 150


def test_stream_function_recovers_psi_and_its_contours_close_around_a_vortex():
    fields, psi = vortex_fields()
    rec = stream_function(fields["u"], GEOM.dy)
    assert np.max(np.abs(rec - psi)) < 1e-12
    import contourpy

    x = np.arange(GEOM.nx) * GEOM.dx
    y = np.arange(GEOM.ny + 1) * GEOM.dy
    lines = contourpy.contour_generator(x, y, rec.T).lines(0.5 * rec.max())
    assert len(lines) == 1
    loop = lines[0]
    assert np.allclose(loop[0], loop[-1])  # a closed contour
    assert np.all(np.hypot(loop[:, 0] - 1.0, loop[:, 1] - 0.25) < 0.1)  # around the vortex


def test_psi_is_constant_on_each_wall_for_a_simulated_flow(scenes_dir):
    sim = Simulation(load_scene(scenes_dir / "demo.yaml", ["time.t_end=0.005", "render=off"]))
    sim.run(None, progress=False)
    s = sim.stepper
    psi = stream_function(s.u, s.grid.dy)
    assert np.all(psi[:, 0] == 0.0)
    top = psi[:, -1]
    assert np.max(np.abs(top - top.mean())) < 1e-10 * np.max(np.abs(psi))


@pytest.mark.parametrize("fmt", ["mp4", "gif"])
def test_movie_reads_back_with_every_frame(tmp_path, fmt):
    w = MovieWriter(tmp_path, [fmt, "png"], fps=10)
    for k in range(7):
        w.append(np.full((101, 151, 3), 30 * k, np.uint8))  # odd sizes: padded for H.264
    w.close()
    frames = iio.imread(w.paths[fmt], index=None, **({"plugin": "pyav"} if fmt == "mp4" else {}))
    assert frames.shape[0] == 7
    assert len(list((tmp_path / "frames").glob("*.png"))) == 7


def test_the_movie_keeps_the_streamlines_where_they_are_drawn(tmp_path, scenes_dir, monkeypatch):
    """Thin streamlines that move a little between frames survive the H.264 encoding: the pixels
    of the axes drawn light that come back darker by more than 25 in luminance (streamlines kept
    where they were, or a stray partial one at t = 0), over the demo's first five frames, are
    fewer than half of those at x264's defaults (a third of them, when measured)."""
    from tibm.render import movie
    from tibm.render.live import drawer_for

    run = tmp_path / "run"
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(run), "--quiet", "--set", "time.t_end=0.2",
                 "--set", "render.interval=0.05", "--set", "render.formats=[mp4,png]"]) == 0
    drawn = [iio.imread(f)[..., :3] for f in sorted((run / "frames").glob("frame_*.png"))]
    assert len(drawn) == 5
    scene = load_scene(run / "scene.yaml")
    drawer = drawer_for(scene)  # where the streamlines are: inside its axes (zoom: none)
    try:
        drawer.draw(vortex_fields(Grid.from_scene(scene))[0], None, 0.0)
        box = drawer.ax.get_window_extent()
    finally:
        drawer.close()
    height = drawn[0].shape[0]
    axes = (slice(int(height - box.y1) + 2, int(height - box.y0) - 2), slice(int(box.x0) + 2, int(box.x1) - 2))
    luminance = np.array([0.299, 0.587, 0.114])

    def ghosts(path):
        decoded = list(iio.imiter(path, plugin="pyav"))
        assert len(decoded) == len(drawn)
        count = 0
        for frame, back in zip(drawn, decoded):
            lo, lb = (a[: frame.shape[0], : frame.shape[1]][axes].astype(float) @ luminance for a in (frame, back))
            count += int(((lo - lb > 25) & (lo > 200)).sum())
        return count

    monkeypatch.setattr(movie, "MP4_OPTIONS", {})
    writer = MovieWriter(tmp_path / "default", ["mp4"], fps=scene.render.fps)
    for frame in drawn:
        writer.append(frame)
    writer.close()
    ours, default = ghosts(run / "movie.mp4"), ghosts(tmp_path / "default" / "movie.mp4")
    assert ours < 0.5 * default, (ours, default)


def test_interrupted_run_still_leaves_a_playable_movie(tmp_path, scenes_dir, interrupt_after):
    scene = load_scene(scenes_dir / "demo.yaml", ["time.t_end=0.01", "time.dt=1e-4", "render.interval=1e-3"])
    sim = Simulation(scene)
    interrupt_after(sim, 36)
    result = sim.run(tmp_path, progress=False, renderer=LiveRenderer(scene, tmp_path))
    assert result.status == "interrupted"
    frames = iio.imread(tmp_path / "movie.mp4", index=None, plugin="pyav")
    assert frames.shape[0] == 4  # t = 0, 0.001, 0.002, 0.003
    assert frames.shape[1:3] == (scene.render.size[1], scene.render.size[0])


def test_run_then_render_and_figures_from_the_saved_run(tmp_path, scenes_dir, capsys):
    run_dir = tmp_path / "run"
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(run_dir), "--quiet", "--set", "time.t_end=0.02",
                 "--set", "output.field_interval=0.005", "--set", "render.formats=[mp4,png]"]) == 0
    live = len(list((run_dir / "frames").glob("*.png")))
    assert live == 2 and (run_dir / "movie.mp4").exists()  # t = 0 and t = 0.02 at render.interval 0.02
    out = tmp_path / "redrawn"
    assert main(["render", str(run_dir), "--out", str(out), "--formats", "gif", "--zoom", "auto", "--quiet"]) == 0
    n_fields = len(tibm.load_run(run_dir).field_time)
    assert iio.imread(out / "movie-vorticity.gif", index=None).shape[0] == n_fields == 5
    # into the run folder: beside the run's own movie, never over it, and never over itself without --force
    live_movie = (run_dir / "movie.mp4").read_bytes()
    assert main(["render", str(run_dir), "--field", "speed", "--formats", "mp4", "--quiet"]) == 0
    assert (run_dir / "movie-speed.mp4").exists() and (run_dir / "movie.mp4").read_bytes() == live_movie
    capsys.readouterr()
    assert main(["render", str(run_dir), "--field", "speed", "--formats", "mp4", "--quiet"]) == 2
    assert f"error: {run_dir} holds movie-speed.mp4 already; pass --force to replace it" in capsys.readouterr().err
    assert main(["render", str(run_dir), "--field", "speed", "--formats", "mp4", "--quiet", "--force"]) == 0
    assert main(["figures", str(run_dir), "--times", "0,0.01,0.02", "--out", str(out)]) == 0
    assert (out / "shapes.png").exists() and (out / "streamlines.png").exists()
    assert iio.imread(out / "streamlines.png").shape[0] == 3 * 320  # three close-ups stacked


def test_render_of_a_folder_that_is_not_a_run_exits_2(tmp_path, capsys):
    assert main(["render", str(tmp_path)]) == 2
    assert "not a run folder" in capsys.readouterr().err
    (tmp_path / "scene.yaml").write_text("domain: {lx: 1}\n")
    (tmp_path / "run.h5").write_text("not hdf5")
    assert main(["figures", str(tmp_path), "--times", "0.1"]) == 2
    err = capsys.readouterr().err
    assert "error:" in err and "Traceback" not in err


def test_rendering_analysis_and_io_do_not_import_taichi():
    import subprocess
    import sys

    code = ("import sys, tibm, tibm.io, tibm.render.live, tibm.render.figures, tibm.output.xdmf, "
            "tibm.analysis, tibm.analysis.cli, tibm.analysis.figures; "
            "tibm.load_run; print('taichi' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("field, extend", [("vorticity", "both"), ("speed", "max"), ("pressure", "both")])
def test_colour_bars_name_their_units_and_speed_is_not_extended_below_zero(field, extend):
    fields, _ = vortex_fields()
    d = FrameDrawer(GEOM, size=(321, 163), field=field, clim=(0.0, 1.0) if field == "speed" else (-1.0, 1.0))
    d.draw(fields, None, 0.0)
    assert d.colourbar.extend == extend
    assert d.cax.get_ylabel() == {"vorticity": "vorticity (1 / time), white at 0", "speed": "speed (length / time)",
                                  "pressure": "pressure (mass / time^2)"}[field]
    assert d.ax.get_xlabel() == "x (the scene's length unit)"


def test_a_frame_names_its_filaments_and_what_phi_and_the_colours_mean(scenes_dir):
    from tibm.render.frames import title_for
    from tibm.render.live import drawer_for

    scene = load_scene(scenes_dir / "demo.yaml")
    drawer = drawer_for(scene)
    nx, ny = scene.domain.nx, scene.domain.ny
    drawer.draw({"u": np.zeros((nx, ny)), "v": np.zeros((nx, ny + 1)), "p": np.zeros((nx, ny)),
                 "vorticity": np.zeros((nx, ny + 1))}, None, 0.0)
    assert [(t.get_text(), t.get_color()) for t in drawer.fig.texts] == [("F1", "black"), ("F2", "tab:green")]
    assert drawer.cax.get_ylabel() == "vorticity (1 / time), white at -16"  # -G: the base shear's
    assert "phi = mu G L^3/Kb = 432" in title_for(scene, 0.0)


def test_zoom_on_one_filament_boxes_that_filament_alone():
    xs = np.linspace(0.0, 0.3, 20)
    points = np.stack([np.column_stack([0.7 + xs, np.full(20, 0.25)]), np.column_stack([1.5 + xs, np.full(20, 0.25)])])
    both = FrameDrawer(GEOM, size=(640, 320), zoom="auto")._box(points)
    first = FrameDrawer(GEOM, size=(640, 320), zoom="F1")._box(points)
    second = FrameDrawer(GEOM, size=(640, 320), zoom="F2")._box(points)
    assert both[0] < 0.7 and both[1] > 1.8
    assert first[0] < 0.7 < 1.0 < first[1] < 1.5  # F1 inside, F2 outside
    assert 1.0 < second[0] < 1.5 and second[1] > 1.8


@pytest.mark.parametrize("zoom", [None, "auto", "F1"])
def test_the_axis_labels_lie_inside_the_frame_at_any_zoom(zoom):
    """A zoom box of the axes' aspect fills their slot, down to the bottom margin: the x label
    (below the tick labels) must still fit above the frame's bottom edge."""
    xs = np.linspace(0.0, 0.3, 20)
    points = np.stack([np.column_stack([0.7 + xs, 0.25 - 0.1 * xs]), np.column_stack([1.0 + xs, 0.25 - 0.1 * xs])])
    drawer = FrameDrawer(GEOM, size=(960, 320), zoom=zoom, filaments=2)
    try:
        drawer.draw(vortex_fields()[0], points, 0.0, "t = 0.000")
        renderer = drawer.canvas.get_renderer()
        for label in (drawer.ax.xaxis.label, drawer.ax.yaxis.label):
            box = label.get_window_extent(renderer)
            assert box.y0 >= 0 and box.x0 >= 0 and box.y1 <= 320, (label.get_text(), box)
    finally:
        drawer.close()


@pytest.mark.parametrize("size", [(640, 320), (960, 320)])
def test_the_title_keeps_clear_of_the_filament_key(size, scenes_dir):
    """The close-ups' 640-pixel frames: a centred title ran over the F1 F2 key."""
    from tibm.render.frames import title_for
    from tibm.render.live import drawer_for

    scene = load_scene(scenes_dir / "demo.yaml", [f"render.size=[{size[0]}, {size[1]}]"])
    drawer = drawer_for(scene)
    try:
        drawer.draw(vortex_fields(Grid.from_scene(scene))[0], None, 0.3, title_for(scene, 0.3))
        renderer = drawer.canvas.get_renderer()
        title = drawer._title.get_window_extent(renderer)
        assert len(drawer._key) == 2
        for key in drawer._key:
            box = key.get_window_extent(renderer)
            assert box.x1 < title.x0 or box.y1 < title.y0 or box.y0 > title.y1, (key.get_text(), box, title)
        assert title.x1 <= size[0]
    finally:
        drawer.close()


def test_zoom_on_a_filament_the_scene_lacks_is_refused(scenes_dir):
    from tibm.config import SceneError

    with pytest.raises(SceneError, match=r"render.zoom: got 'F3'; the scene has 2 filament\(s\): allowed are auto, F1 ... F2"):
        load_scene(scenes_dir / "demo.yaml", ["render.zoom=F3"])
    assert load_scene(scenes_dir / "demo.yaml", ["render.zoom=F2"]).render.zoom == "F2"


def test_streamline_closeups_clip_no_vorticity(tmp_path, scenes_dir, monkeypatch):
    from tibm.render import figures, frames

    run_dir = tmp_path / "run"
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(run_dir), "--quiet", "--set", "time.t_end=0.01",
                 "--set", "output.field_interval=0.005", "--set", "render=off"]) == 0
    run = tibm.load_run(run_dir)
    made = []
    real = frames.FrameDrawer.__init__

    def spy(self, *args, **kwargs):
        real(self, *args, **kwargs)
        made.append(self)

    monkeypatch.setattr(frames.FrameDrawer, "__init__", spy)
    figures.streamline_closeups(run, [0.005, 0.01], tmp_path / "streamlines.png")
    (drawer,) = made
    lo, hi = drawer.clim
    w = run.fields["vorticity"][1:]
    assert lo <= w.min() and w.max() <= hi and drawer.extend == "neither"
    assert (lo + hi) / 2 == pytest.approx(-run.scene.flow.shear_rate)


def test_the_disturbance_of_the_base_shear_is_the_flow_less_it(scenes_dir, tmp_path):
    from tibm.render.live import drawer_for

    scene = load_scene(scenes_dir / "demo.yaml", ["render.field=speed"])
    g, G = Grid.from_scene(scene), scene.flow.shear_rate
    y_u = (np.arange(g.ny) + 0.5) * g.dy
    shear = {"u": np.tile(G * (y_u - 0.5 * g.ly), (g.nx, 1)), "v": np.zeros((g.nx, g.ny + 1)),
             "p": np.zeros((g.nx, g.ny)), "vorticity": np.full((g.nx, g.ny + 1), -G)}
    for field in ("speed", "vorticity"):
        drawer = drawer_for(scene.model_copy(update={"render": scene.render.model_copy(update={"field": field})}),
                            disturbance=True)
        drawer.draw(shear, None, 0.0)
        assert np.abs(drawer._image.get_array()).max() < 1e-12, field  # the base shear alone disturbs nothing
        assert "less the base shear" in drawer.cax.get_ylabel()
    plain = drawer_for(load_scene(scenes_dir / "demo.yaml", ["render.field=speed"]))
    plain.draw(shear, None, 0.0)
    assert np.abs(plain._image.get_array()).max() == pytest.approx(0.5 * G * g.ly * (1 - 1 / g.ny), rel=1e-9)
