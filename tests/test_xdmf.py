"""run.xdmf: every array it points to exists with the shape it says, and read through it a run
gives the same arrays as load_run, on the places of the staggered grid."""

import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

import tibm
from tibm.cli import main
from tibm.files import GRID_FILE, XDMF_FILE
from tibm.grid import Grid
from tibm.output.xdmf import write_xdmf


def dims(item) -> tuple[int, ...]:
    return tuple(int(d) for d in item.get("Dimensions").split())


def read_item(item, folder: Path) -> np.ndarray:
    """An XDMF DataItem's values: inline XML, an HDF5 dataset (whose shape must be the declared
    one) or a hyperslab (start, stride, count rows) of one, reshaped to the declared dimensions."""
    if item.get("ItemType") == "HyperSlab":
        rows, source = list(item)
        start, stride, count = np.array(rows.text.split(), dtype=int).reshape(3, -1)
        whole = read_item(source, folder)
        values = whole[tuple(slice(a, a + s * c, s) for a, s, c in zip(start, stride, count))]
        assert values.size == np.prod(dims(item))
        return values.reshape(dims(item))
    if item.get("Format") == "XML":
        return np.array(item.text.split(), dtype=float).reshape(dims(item))
    assert item.get("Format") == "HDF"
    file, path = item.text.strip().split(":")
    with h5py.File(folder / file, "r") as h5:
        assert path in h5, f"{file}:{path} is not in the file"
        data = h5[path][...]
    assert data.shape == dims(item), f"{file}:{path} is {data.shape}, the XDMF says {dims(item)}"
    return data


def series(folder: Path) -> dict[str, list]:
    """Temporal collection name -> [(time, {mesh name: (topology, geometry, attributes)})]."""
    root = ET.parse(folder / XDMF_FILE).getroot()
    assert root.tag == "Xdmf" and root.get("Version") == "3.0"
    out = {}
    for temporal in root.find("Domain"):
        assert temporal.get("CollectionType") == "Temporal"
        steps = []
        for spatial in temporal:
            meshes = {}
            for grid in spatial.findall("Grid"):
                topology, geometry = grid.find("Topology"), grid.find("Geometry")
                xy = read_item(geometry.find("DataItem"), folder)
                attributes = {a.get("Name"): read_item(a.find("DataItem"), folder) for a in grid.findall("Attribute")}
                meshes[grid.get("Name")] = (topology, xy, attributes)
            steps.append((float(spatial.find("Time").get("Value")), meshes))
        out[temporal.get("Name")] = steps
    return out


def test_a_run_read_through_its_xdmf_is_the_run(tmp_path, scenes_dir):
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(tmp_path), "--quiet", "--set", "domain.nx=64",
                 "--set", "domain.ny=16", "--set", "filaments.1.points=25", "--set", "time.t_end=0.004",
                 "--set", "time.dt=5e-4", "--set", "output.interval=0.001", "--set", "output.field_interval=0.002",
                 "--set", "render=off"]) == 0
    run = tibm.load_run(tmp_path)
    grid = Grid.from_scene(run.scene)
    found = series(tmp_path)
    assert set(found) == {"filaments", "fields"}
    # the filaments: every output, each filament its own points without the NaN padding
    assert [t for t, _ in found["filaments"]] == pytest.approx(run.time, abs=0)
    counts = [40, 25]
    assert run.points.shape[2] == 40 and np.isnan(run.points[:, 1, 25:]).all()
    for k, (_, meshes) in enumerate(found["filaments"]):
        assert list(meshes) == ["F1", "F2"]
        for f, (name, (topology, xy, _)) in enumerate(meshes.items()):
            assert topology.get("TopologyType") == "Polyline" and int(topology.get("NodesPerElement")) == counts[f]
            np.testing.assert_array_equal(read_item(topology.find("DataItem"), tmp_path).ravel(), np.arange(counts[f]))
            np.testing.assert_array_equal(xy, run.points[k, f, :counts[f]])
    # the fields: every field output, each on the nodes of its place of the staggered grid
    assert [t for t, _ in found["fields"]] == pytest.approx(run.field_time, abs=0) and len(run.field_time) == 3
    places = {"u": grid.u_coords(), "v": grid.v_coords(), "p": grid.p_coords(),
              "vorticity": np.meshgrid(grid.x_faces(), grid.y_faces(), indexing="ij")}
    for k, (_, meshes) in enumerate(found["fields"]):
        assert set(meshes) == set(places)
        for name, (topology, xy, attributes) in meshes.items():
            assert topology.get("TopologyType") == "2DSMesh" and dims(topology) == run.fields[name].shape[1:]
            np.testing.assert_array_equal(xy, np.stack(places[name], axis=-1))
            np.testing.assert_array_equal(attributes[name], run.fields[name][k])
    assert run.fields["v"].shape[1:] == (64, 17) and run.fields["u"].shape[1:] == (64, 16)
    # written again from the folder alone, the same file
    text = (tmp_path / XDMF_FILE).read_text()
    (tmp_path / XDMF_FILE).unlink()
    write_xdmf(tmp_path)
    assert (tmp_path / XDMF_FILE).read_text() == text


def test_a_run_without_fields_describes_its_filaments_only(tmp_path, scenes_dir):
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(tmp_path), "--quiet", "--set", "domain.nx=64",
                 "--set", "domain.ny=16", "--set", "time.t_end=0.002", "--set", "time.dt=5e-4",
                 "--set", "output.interval=0.001", "--set", "output.field_interval=0", "--set", "render=off"]) == 0
    found = series(tmp_path)
    assert set(found) == {"filaments"} and len(found["filaments"]) == 3
    assert not (tmp_path / GRID_FILE).exists()
