"""ParaView export: VTK XML files written by hand (no VTK library needed).

* ``fields_NNNNN.vti``: ImageData of nx x ny cells (origin 0, spacing dx, dy) with cell data
  u, v (averaged from the faces to the centres), velocity (u, v, 0), pressure and vorticity
  (averaged from the corners);
* ``filaments_NNNNN.vtp``: PolyData, one polyline per filament (positions as stored, not
  wrapped in x), with point data ``filament`` (its index);
* ``fields.pvd`` and ``filaments.pvd``: the time series, one entry per field output.

ASCII data keeps the files readable and the writer short; sizes stay modest at these grids.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np


def _array(name: str, values: np.ndarray, components: int = 1) -> str:
    flat = " ".join(f"{v:.9g}" for v in np.asarray(values, dtype=np.float64).ravel())
    return (f'<DataArray type="Float64" Name={quoteattr(name)} NumberOfComponents="{components}" '
            f'format="ascii">{flat}</DataArray>')


def centred(fields: dict, walls: bool) -> dict[str, np.ndarray]:
    """Cell-centre values (nx, ny) of u, v, p and vorticity from their MAC locations."""
    from .frames import centred_velocity

    p, w = fields["p"], fields["vorticity"]
    uc, vc = centred_velocity(fields["u"], fields["v"], walls)
    wy = 0.5 * (w[:, :-1] + w[:, 1:]) if walls else 0.5 * (w + np.roll(w, -1, axis=1))
    wc = 0.5 * (wy + np.roll(wy, -1, axis=0))
    return {"u": uc, "v": vc, "pressure": p, "vorticity": wc}


def write_vti(path: Path, fields: dict, lx: float, ly: float, walls: bool) -> None:
    c = centred(fields, walls)
    nx, ny = c["u"].shape
    order = lambda a: a.T  # VTK runs x fastest  # noqa: E731
    vel = np.stack([order(c["u"]), order(c["v"]), np.zeros((ny, nx))], axis=-1)
    arrays = [_array("velocity", vel, 3)] + [_array(k, order(c[k])) for k in ("u", "v", "pressure", "vorticity")]
    extent = f"0 {nx} 0 {ny} 0 0"
    path.write_text(
        '<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian">\n'
        f'<ImageData WholeExtent="{extent}" Origin="0 0 0" Spacing="{lx / nx:.12g} {ly / ny:.12g} 1">\n'
        f'<Piece Extent="{extent}"><CellData Vectors="velocity">\n' + "\n".join(arrays)
        + "\n</CellData></Piece>\n</ImageData>\n</VTKFile>\n")


def write_vtp(path: Path, points: np.ndarray) -> None:
    """points: (F, N, 2), NaN-padded."""
    xyz, owner, lines = [], [], []
    start = 0
    for f, P in enumerate(points):
        P = P[np.all(np.isfinite(P), axis=1)]
        xyz.append(np.column_stack([P, np.zeros(len(P))]))
        owner.append(np.full(len(P), f, dtype=np.float64))
        lines.append((start, len(P)))
        start += len(P)
    xyz = np.concatenate(xyz) if xyz else np.zeros((0, 3))
    conn = " ".join(str(i) for s, n in lines for i in range(s, s + n))
    offsets = " ".join(str(s + n) for s, n in lines)
    path.write_text(
        '<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">\n<PolyData>\n'
        f'<Piece NumberOfPoints="{len(xyz)}" NumberOfLines="{len(lines)}">\n'
        f"<Points>{_array('points', xyz, 3)}</Points>\n"
        f'<PointData>{_array("filament", np.concatenate(owner) if owner else [])}</PointData>\n'
        f'<Lines><DataArray type="Int64" Name="connectivity" format="ascii">{conn}</DataArray>'
        f'<DataArray type="Int64" Name="offsets" format="ascii">{offsets}</DataArray></Lines>\n'
        "</Piece>\n</PolyData>\n</VTKFile>\n")


def write_pvd(path: Path, entries: list[tuple[float, str]]) -> None:
    rows = "\n".join(f'<DataSet timestep="{t:.9g}" part="0" file={quoteattr(f)}/>' for t, f in entries)
    path.write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="1.0">\n<Collection>\n'
                    f"{rows}\n</Collection>\n</VTKFile>\n")


def export_run(run, out_dir: Path) -> list[Path]:
    """Write the run's field outputs (and the filaments at those times) for ParaView."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    d = run.scene.domain
    walls = run.scene.boundary.y == "walls"
    field_entries, fil_entries = [], []
    for k, t in enumerate(run.field_time):
        name = f"fields_{k:05d}.vti"
        write_vti(out_dir / name, {n: run.fields[n][k] for n in ("u", "v", "p", "vorticity")}, d.lx, d.ly, walls)
        field_entries.append((float(t), name))
        if run.points is not None:
            name = f"filaments_{k:05d}.vtp"
            write_vtp(out_dir / name, run.points[int(np.argmin(np.abs(run.time - t)))])
            fil_entries.append((float(t), name))
    written = [out_dir / "fields.pvd"]
    write_pvd(written[0], field_entries)
    if fil_entries:
        written.append(out_dir / "filaments.pvd")
        write_pvd(written[1], fil_entries)
    return written
