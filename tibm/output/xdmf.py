"""run.xdmf: a description of run.h5 that ParaView and VisIt open directly (XDMF 3).

XDMF is XML that says where the arrays in HDF5 files are and on which mesh they live; the
arrays are not copied. ``write_xdmf(RUN_DIR)`` writes, beside run.h5,

* ``run.xdmf`` with two time series (temporal collections):

  - ``filaments``: at every output time, each filament as a polyline whose points are the
    hyperslab ``filaments/points[k, f, :n_f, :]`` of run.h5 (n_f its own point count: shorter
    filaments are NaN-padded in run.h5, and the padding is left out);
  - ``fields`` (a run with field outputs): at every field output time, four meshes, one per
    place of the staggered grid (:mod:`tibm.grid`): ``u`` on the x-faces, ``v`` on the y-faces,
    ``p`` at the cell centres and ``vorticity`` at the corners, each the hyperslab
    ``fields/NAME[k]``;

* ``grid.h5`` (a run with field outputs): the (x, y) of each place's nodes, ``u_xy``, ``v_xy``,
  ``p_xy``, ``corner_xy``, each (nx, ny or ny + 1, 2). run.h5 stores a field as [i, j] with i
  along x, so y varies fastest; XDMF maps the fastest index of a rectilinear mesh to x, so a
  rectilinear mesh would show the channel transposed. A curvilinear mesh (2DSMesh) with every
  node's coordinates places each value where it is. The coordinates are a field output's size,
  written once.

``output.formats: xdmf`` (a default) writes it when the run closes (:class:`XdmfWriter`), so a
finished, interrupted or diverged run has one; for a run folder without one (made by a killed
process, by an older version, or by a run without the format), call it directly. Only complete rows are described (those within ``time`` and
``fields/time``, written last of each row).

NumPy and h5py only (no Taichi).
"""

from __future__ import annotations

import os
from pathlib import Path
from xml.sax.saxutils import quoteattr

import h5py
import numpy as np

from ..files import GRID_FILE, RUN_FILE, XDMF_FILE, open_h5, output_failure
from ..grid import Grid
from .base import OutputWriter, register
from .hdf5 import abandoned

FIELD_PLACES = {"u": "u_xy", "v": "v_xy", "p": "p_xy", "vorticity": "corner_xy"}  # field -> its nodes in grid.h5


def node_coordinates(grid: Grid) -> dict[str, np.ndarray]:
    """The (x, y) of every node of each place of the staggered grid: name -> (n1, n2, 2)."""
    corners = np.meshgrid(grid.x_faces(), grid.y_faces(), indexing="ij")
    return {name: np.stack(xy, axis=-1) for name, xy in
            (("u_xy", grid.u_coords()), ("v_xy", grid.v_coords()), ("p_xy", grid.p_coords()), ("corner_xy", corners))}


def _item(path: str, shape: tuple[int, ...], precision: int = 8) -> str:
    dims = " ".join(map(str, shape))
    return (f'<DataItem Dimensions="{dims}" NumberType="Float" Precision="{precision}" Format="HDF">'
            f"{path}</DataItem>")


def _slab(path: str, shape: tuple[int, ...], start: tuple[int, ...], count: tuple[int, ...]) -> str:
    """A hyperslab of an HDF5 dataset: start, stride 1, count; its dimensions are count without
    the leading ones."""
    kept = list(count)
    while len(kept) > 1 and kept[0] == 1:
        kept.pop(0)
    rows = " ".join(map(str, start)), " ".join("1" for _ in start), " ".join(map(str, count))
    return (f'<DataItem ItemType="HyperSlab" Dimensions="{" ".join(map(str, kept))}" Type="HyperSlab">'
            f'<DataItem Dimensions="3 {len(start)}" Format="XML">{"  ".join(rows)}</DataItem>'
            f"{_item(path, shape)}</DataItem>")


def _filament_grids(h5: h5py.File, rows: int) -> list[str]:
    points = h5["filaments/points"]
    shape = points.shape
    counts = [int(np.count_nonzero(np.isfinite(points[0, f, :, 0]))) if rows else 0 for f in range(shape[1])]
    out = []
    for k, t in enumerate(h5["time"][:rows].tolist()):
        parts = [f'<Grid Name="filaments" GridType="Collection" CollectionType="Spatial"><Time Value="{t!r}"/>']
        for f, n in enumerate(counts):
            connectivity = " ".join(map(str, range(n)))
            parts.append(f'<Grid Name="F{f + 1}" GridType="Uniform">'
                         f'<Topology TopologyType="Polyline" NumberOfElements="1" NodesPerElement="{n}">'
                         f'<DataItem Dimensions="1 {n}" NumberType="Int" Format="XML">{connectivity}</DataItem></Topology>'
                         f'<Geometry GeometryType="XY">{_slab("run.h5:/filaments/points", shape, (k, f, 0, 0), (1, 1, n, 2))}'
                         "</Geometry></Grid>")
        parts.append("</Grid>")
        out.append("".join(parts))
    return out


def _field_grids(h5: h5py.File, coords: dict[str, np.ndarray]) -> list[str]:
    out = []
    for k, t in enumerate(h5["fields/time"][...].tolist()):
        parts = [f'<Grid Name="fields" GridType="Collection" CollectionType="Spatial"><Time Value="{t!r}"/>']
        for name, place in FIELD_PLACES.items():
            if f"fields/{name}" not in h5:
                continue
            ds = h5[f"fields/{name}"]
            nodes = coords[place].shape[:2]
            parts.append(f'<Grid Name={quoteattr(name)} GridType="Uniform">'
                         f'<Topology TopologyType="2DSMesh" Dimensions="{nodes[0]} {nodes[1]}"/>'
                         f'<Geometry GeometryType="XY">{_item(f"{GRID_FILE}:/{place}", coords[place].shape)}</Geometry>'
                         f'<Attribute Name={quoteattr(name)} AttributeType="Scalar" Center="Node">'
                         f'{_slab(f"run.h5:/fields/{name}", ds.shape, (k, 0, 0), (1, *ds.shape[1:]))}</Attribute></Grid>')
        parts.append("</Grid>")
        out.append("".join(parts))
    return out


def write_xdmf(run_dir, grid: Grid | None = None) -> Path:
    """Write run.xdmf (and grid.h5 for a run with fields) beside the run folder's run.h5; the
    grid is read from run.h5's attributes unless given. Files are written to a temporary name
    and renamed. Returns the path of run.xdmf."""
    run_dir = Path(run_dir)
    with open_h5(run_dir / RUN_FILE) as h5:
        a = h5.attrs
        grid = grid or Grid(float(a["lx"]), float(a["ly"]), int(a["nx"]), int(a["ny"]), bool(a["walls"]))
        rows = h5["time"].shape[0]
        series = []
        if "filaments/points" in h5:
            series.append(("filaments", _filament_grids(h5, rows)))
        if "fields/time" in h5:
            coords = node_coordinates(grid)
            _write_grid(run_dir / GRID_FILE, coords)
            series.append(("fields", _field_grids(h5, coords)))
    body = "".join(f'<Grid Name="{name}" GridType="Collection" CollectionType="Temporal">{"".join(grids)}</Grid>'
                   for name, grids in series)
    text = ('<?xml version="1.0" ?>\n<Xdmf Version="3.0">'
            f"<Domain>{body}</Domain></Xdmf>\n")
    path = run_dir / XDMF_FILE
    tmp = path.with_name(f"{XDMF_FILE}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
    return path


def _write_grid(path: Path, coords: dict[str, np.ndarray]) -> None:
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    with h5py.File(tmp, "w") as h5:
        for name, xy in coords.items():
            h5.create_dataset(name, data=xy)
    os.replace(tmp, path)


@register
class XdmfWriter(OutputWriter):
    """``output.formats: xdmf``: run.xdmf (and grid.h5) written from run.h5 when the run closes."""

    name = "xdmf"

    def close(self) -> None:
        if abandoned(self.dir / RUN_FILE):  # a write of run.h5 failed in this process: left as it is
            return
        try:
            write_xdmf(self.dir)
        except OSError as exc:
            raise output_failure(self.dir / XDMF_FILE, exc) from None
