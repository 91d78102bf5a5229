"""The examples gallery (tibm.gallery): the committed page is made from the committed
gallery.json, holds every shipped scene as its file is now, and the command makes it end to end."""

import json
import shutil
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

import tibm

from tibm.gallery import (GALLERY_FILE, IMAGES, PAGE_FILE, entry_name, last_frame, main, page, resolved_sha256, sha256,
                          shipped, slug)
from tibm.render.live import draw_output, drawer_for

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SMALL = ["--set", "domain.nx=64", "--set", "domain.ny=16", "--set", "time.t_end=0.05"]


def committed() -> dict:
    return json.loads((DOCS / IMAGES / GALLERY_FILE).read_text())


def test_the_committed_page_is_made_from_the_committed_gallery_json():
    assert (DOCS / PAGE_FILE).read_text() == page(committed())


def test_the_gallery_holds_every_shipped_scene_as_its_file_is_now():
    gallery = committed()
    runs, sweeps = shipped(ROOT / "scenes")
    assert [e["name"] for e in gallery["entries"]] == [entry_name(p, ROOT / "scenes") for p in runs]
    assert gallery["sweeps"] == [p.relative_to(ROOT).as_posix() for p in sweeps]
    for e, path in zip(gallery["entries"], runs):
        rebuild = f"the gallery entry of {e['name']} predates its scene file: python -m tibm gallery --only {e['name']}"
        assert e["scene_sha256"] == sha256(path), rebuild
        changed = f"a default changed since the gallery entry of {e['name']}: python -m tibm gallery --only {e['name']}"
        assert e.get("resolved_sha256") == resolved_sha256(tibm.scene(path)), changed
        assert e["overrides"] == [], e["name"]
        # a run the guard stopped (near_wall) is shown with where and why: the page says so
        assert e["status"] == "finished" or (e["status"] == "stopped" and e["message"] in page(gallery)), e["name"]
        assert "frame.png" in e["images"], e["name"]
        for image in e["images"]:
            assert (DOCS / IMAGES / slug(e["name"]) / image).is_file(), (e["name"], image)
        assert len(e["filaments"]) == len(tibm.scene(path).filaments), e["name"]
        if e["filaments"]:
            assert {"angle.png", "shape.png", "shapes.png"} <= set(e["images"]), e["name"]


def test_the_gallery_command_runs_shows_and_keeps_its_runs(tmp_path, monkeypatch):
    scenes = tmp_path / "scenes"
    (scenes / "verify").mkdir(parents=True)
    shutil.copy(ROOT / "scenes/demo.yaml", scenes)
    shutil.copy(ROOT / "scenes/verify/couette.yaml", scenes / "verify")
    shutil.copy(ROOT / "scenes/paper_sweep.yaml", scenes)  # a sweep file: listed, not run
    monkeypatch.chdir(tmp_path)
    assert main(["--scenes", "scenes", "--runs", "runs", "--docs", "docs", "--quiet", *SMALL]) == 0
    gallery = json.loads((tmp_path / "docs" / IMAGES / GALLERY_FILE).read_text())
    assert [e["name"] for e in gallery["entries"]] == ["demo", "verify/couette"]
    assert gallery["sweeps"] == ["scenes/paper_sweep.yaml"]
    demo, couette = gallery["entries"]
    analysis = json.loads((tmp_path / "runs/demo/analysis.json").read_text())
    assert [(f["orbit_class"], f["tumbles"]) for f in demo["filaments"]] == \
        [(f["orbit_class"], f["tumbles"]["count"]) for f in analysis["filaments"]]
    assert demo["images"] == ["frame.png", "angle.png", "shape.png", "shapes.png"]
    assert couette["images"] == ["frame.png"] and couette["filaments"] == []  # no filaments: no figures

    # the frame is the run's last, drawn from its last field output (exact, not the movie's
    # lossy frame), not its first: the flow has developed since t = 0
    frame = iio.imread(tmp_path / "docs" / IMAGES / "demo/frame.png")
    run = tibm.load_run(tmp_path / "runs/demo")
    assert run.field_time[-1] == pytest.approx(0.05)
    drawer = drawer_for(run.scene)
    try:
        assert np.array_equal(frame, draw_output(run, len(run.field_time) - 1, drawer))
    finally:
        drawer.close()
    assert np.abs(frame.astype(int) - last_frame(tmp_path / "runs/demo/movie.mp4")).mean() < 3  # the same picture
    # a run that saved no fields (output.field_interval: 0): the movie's last frame
    assert tibm.load_run(tmp_path / "runs/verify-couette").field_time is None
    assert np.array_equal(iio.imread(tmp_path / "docs" / IMAGES / "verify-couette/frame.png"),
                          last_frame(tmp_path / "runs/verify-couette/movie.mp4"))
    import av

    with av.open(str(tmp_path / "runs/demo/movie.mp4")) as movie:
        first = next(movie.decode(video=0)).to_ndarray(format="rgb24")
    assert frame.shape == first.shape and np.abs(frame.astype(int) - first).mean() > 1.0

    text = (tmp_path / "docs" / PAGE_FILE).read_text()
    assert text == page(gallery)
    assert "python -m tibm scenes/demo.yaml --out runs/demo --set domain.nx=64" in text
    assert "python -m tibm figures runs/demo --times 0.0125,0.025,0.0375" in text

    # a second call keeps the finished runs (the same scene): it only redraws
    stamp = (tmp_path / "runs/demo/summary.json").stat().st_mtime_ns
    assert main(["--scenes", "scenes", "--runs", "runs", "--docs", "docs", "--quiet", "--only", "demo", *SMALL]) == 0
    assert (tmp_path / "runs/demo/summary.json").stat().st_mtime_ns == stamp


def test_an_unknown_entry_is_refused_with_the_names_allowed(tmp_path, capsys):
    assert main(["--scenes", str(ROOT / "scenes"), "--docs", str(tmp_path), "--only", "paper_cshapee"]) == 2
    err = capsys.readouterr().err
    assert "--only: got paper_cshapee; allowed:" in err and "paper_cshape" in err and "Traceback" not in err


def test_a_damaged_gallery_json_is_refused_before_anything_runs(tmp_path, capsys):
    (tmp_path / IMAGES).mkdir()
    (tmp_path / IMAGES / GALLERY_FILE).write_text('{"entries": [')
    assert main(["--scenes", str(ROOT / "scenes"), "--docs", str(tmp_path), "--runs", str(tmp_path / "runs"),
                 "--only", "demo"]) == 2
    err = capsys.readouterr().err
    assert f"{GALLERY_FILE}: unreadable" in err and "delete it" in err and "Traceback" not in err
    assert not (tmp_path / "runs").exists()

