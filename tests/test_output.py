"""The output writers (tibm.output): the formats a scene names are the files its run folder
gets, and each writer receives every output row and field output and is closed once, after the
writers before it."""

import h5py
import pytest

import tibm
from tibm.config import SceneError
from tibm.scene_file import load_scene
from tibm.files import RUN_FILE, XDMF_FILE
from tibm.output import WRITERS
from tibm.output.xdmf import XdmfWriter
from tibm.simulation import Simulation

SHORT = ["time.t_end=0.004", "time.dt=5e-4", "output.interval=1e-3", "output.field_interval=2e-3", "render=off"]


def test_the_scenes_formats_are_the_run_folders_files(tmp_path, scenes_dir):
    for formats, xdmf in (("[hdf5, xdmf]", True), ("[hdf5]", False)):
        out = tmp_path / formats.strip("[]").replace(", ", "_")
        scene = load_scene(scenes_dir / "demo.yaml", [*SHORT, f"output.formats={formats}"])
        assert Simulation(scene).run(out, progress=False).status == "finished"
        assert (out / RUN_FILE).exists() and (out / XDMF_FILE).exists() == xdmf
        assert len(tibm.load_run(out).time) == 5  # t = 0 and every 1e-3 to 0.004


def test_hdf5_is_required_and_a_format_is_named_once(scenes_dir):
    for formats in ("[xdmf]", "[hdf5, hdf5]"):
        with pytest.raises(SceneError, match=r"output.formats: got .*hdf5 among them"):
            load_scene(scenes_dir / "demo.yaml", [f"output.formats={formats}"])
    with pytest.raises(SceneError, match="output.formats.1: got 'netcdf'; input should be 'hdf5' or 'xdmf'"):
        load_scene(scenes_dir / "demo.yaml", ["output.formats=[hdf5, netcdf]"])


def test_a_writer_receives_every_row_and_field_output_and_closes_after_the_hdf5_writer(tmp_path, scenes_dir, monkeypatch):
    seen = {"rows": [], "fields": [], "closed": 0, "h5_closed": None}

    class Spy(XdmfWriter):
        def write_output(self, values):
            seen["rows"].append(values)

        def write_fields(self, t, fields):
            seen["fields"].append((t, sorted(fields)))

        def close(self):
            seen["closed"] += 1
            try:  # readable without SWMR only once its writer has closed it
                h5py.File(self.dir / RUN_FILE, "r").close()
                seen["h5_closed"] = True
            except OSError:
                seen["h5_closed"] = False
            super().close()

    monkeypatch.setitem(WRITERS, "xdmf", Spy)
    scene = load_scene(scenes_dir / "demo.yaml", SHORT)
    assert Simulation(scene).run(tmp_path, progress=False).status == "finished"
    run = tibm.load_run(tmp_path)
    assert [r["time"] for r in seen["rows"]] == list(run.time)
    with h5py.File(tmp_path / RUN_FILE, "r") as h5:
        datasets = set()
        h5.visititems(lambda name, obj: datasets.add(name) if isinstance(obj, h5py.Dataset) else None)
    assert set(seen["rows"][0]) == {d for d in datasets if not d.startswith("fields/")}  # run.h5's own names
    assert [t for t, _ in seen["fields"]] == list(run.field_time) and len(run.field_time) == 3
    assert seen["fields"][0][1] == ["p", "u", "v", "vorticity"]
    assert seen["closed"] == 1 and seen["h5_closed"] is True and (tmp_path / XDMF_FILE).exists()
