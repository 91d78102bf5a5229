"""An xarray view of a run: named dimensions, coordinates, the scene as attributes.

``run_dataset(run)`` (``tibm.load_run(DIR).to_xarray()``) gives an ``xarray.Dataset`` with

* dimensions ``time`` (the outputs), ``filament`` (F1, F2, ...: index f is the scene's
  ``filaments.f``), ``point``, and for the fields ``field_time`` and the staggered grid's
  ``x_face``, ``x_centre``, ``y_face``, ``y_centre`` (:mod:`tibm.grid`);
* ``x``, ``y`` (time, filament, point): the filament points (NaN beyond a filament's own count),
  and with a cross-section ``orientation`` (radians);
* each filament's geometry (time, filament), as :class:`tibm.io.Run` gives it: ``theta`` (its
  orientation, unwrapped), ``alpha`` (the paper's inclination from the vertical), ``link_spread``
  and ``point_curvature`` (:mod:`tibm.geometry`);
* the diagnostics: ``max_divergence``, ``max_speed``, ``kinetic_energy`` (time) and
  ``elastic_energy``, ``length_change`` (time, filament);
* the fields ``u`` (field_time, x_face, y_centre), ``v`` (field_time, x_centre, y_face), ``p``
  (field_time, x_centre, y_centre) and ``vorticity`` (field_time, x_face, y_face), each on the
  coordinates of its place;
* attributes: ``scene`` (the resolved scene as YAML, what ``tibm.scene`` or ``load_scene``
  reads back), ``name``, the run's ``status``, ``tibm_version`` and the grid's ``lx ly nx ny``.

Every variable and coordinate carries CF-style ``long_name`` and ``units`` (:data:`ATTRS`). A
scene has no absolute units: its numbers are in one consistent system, the length of
``domain.lx``, the time of ``1 / flow.shear_rate`` and the mass of ``fluid.rho`` (per unit
depth: the flow is 2-D). ``units`` names the dimension in that system ("length", "length/time",
"1/time", "mass/time^2" for the 2-D pressure, a force per length) and ``rad`` or ``1``
where there is no dimension; the dataset's ``units_system`` attribute says so.

Every attribute is a string or a number, so ``to_netcdf`` writes the dataset as it is.

A sweep folder's view is :func:`tibm.analysis.dataset.sweep_xarray` (``tibm.open_sweep``).

xarray is an optional dependency (``pip install 'tibm[xarray]'``); NumPy, h5py and xarray
only (no Taichi).
"""

from __future__ import annotations


import numpy as np

from .grid import Grid

UNITS_SYSTEM = ("the scene's: length as domain.lx, time as 1/flow.shear_rate, mass as fluid.rho "
                "(per unit depth, the flow being 2-D)")
ATTRS = {  # name: (long_name, units)
    "time": ("simulation time", "time"),
    "step": ("time step number", "1"),
    "point": ("point index along the filament, from its first end", "1"),
    "field_time": ("simulation time of the field output", "time"),
    "x_face": ("x of the cell faces (u nodes, corners)", "length"),
    "x_centre": ("x of the cell centres (v, p nodes)", "length"),
    "y_face": ("y of the cell faces (v nodes, corners; walls at the ends)", "length"),
    "y_centre": ("y of the cell centres (u, p nodes)", "length"),
    "x": ("filament point x (not wrapped in x)", "length"),
    "y": ("filament point y", "length"),
    "orientation": ("cross-section angle psi from x, unwrapped", "rad"),
    "theta": ("filament orientation (principal axis) from x, unwrapped in time", "rad"),
    "alpha": ("alpha, from the vertical", "degree"),  # the paper's tumbling angle; short: xarray wraps labels at 30
    "link_spread": ("largest |link length / mean link length - 1|", "1"),
    "point_curvature": ("largest point curvature times the filament length", "1"),
    "max_divergence": ("largest |divergence of u| over the cells", "1/time"),
    "max_speed": ("largest |u|, |v| over the grid", "length/time"),
    "kinetic_energy": ("kinetic energy of the fluid, rho/2 sum (u^2 + v^2) dx dy", "mass*length^2/time^2"),
    "elastic_energy": ("elastic energy of the filament's force terms", "mass*length^2/time^2"),
    "length_change": ("relative length change L(t)/L0 - 1", "1"),
    "u": ("x velocity", "length/time"),
    "v": ("y velocity", "length/time"),
    "p": ("pressure (2-D: force per length)", "mass/time^2"),
    "vorticity": ("vorticity dv/dx - du/dy", "1/time"),
}

DIAGNOSTICS_BY_TIME = ("max_divergence", "max_speed", "kinetic_energy")
DIAGNOSTICS_BY_FILAMENT = ("elastic_energy", "length_change")
FIELD_DIMS = {"u": ("x_face", "y_centre"), "v": ("x_centre", "y_face"), "p": ("x_centre", "y_centre"),
              "vorticity": ("x_face", "y_face")}


def xarray_module():
    try:
        import xarray
    except ImportError:
        raise ImportError("the xarray views need xarray: pip install 'tibm[xarray]'") from None
    return xarray


def run_dataset(run):
    """The run (:class:`tibm.io.Run`) as an ``xarray.Dataset`` (see the module docstring)."""
    from .scene_file import scene_to_yaml

    xr = xarray_module()
    scene = run.scene
    grid = Grid.from_scene(scene)
    n_fil = 0 if run.points is None else run.points.shape[1]
    coords = {"time": ("time", run.time), "step": ("time", run.step),
              "filament": ("filament", [f"F{i + 1}" for i in range(n_fil)])}
    data = {}
    if run.points is not None:
        coords["point"] = ("point", np.arange(run.points.shape[2]))
        data["x"] = (("time", "filament", "point"), run.points[..., 0])
        data["y"] = (("time", "filament", "point"), run.points[..., 1])
        for name in ("theta", "alpha", "link_spread", "point_curvature"):
            data[name] = (("time", "filament"), getattr(run, name))
    if run.orientation is not None:
        data["orientation"] = (("time", "filament", "point"), run.orientation)
    for name, values in run.diagnostics.items():
        dims = ("time",) if name in DIAGNOSTICS_BY_TIME else ("time", "filament")
        data[name] = (dims, values)
    if run.fields:
        coords.update(field_time=("field_time", run.field_time), x_face=("x_face", grid.x_faces()),
                      x_centre=("x_centre", grid.x_centres()), y_face=("y_face", grid.y_faces()),
                      y_centre=("y_centre", grid.y_centres()))
        for name, values in run.fields.items():
            data[name] = (("field_time", *FIELD_DIMS[name]), values)
    attrs = {"name": scene.name, "scene": scene_to_yaml(scene), "status": run.summary.get("status", "unknown"),
             "lx": grid.lx, "ly": grid.ly, "nx": grid.nx, "ny": grid.ny, "walls": int(grid.walls)}
    from .version import __version__

    attrs["tibm_version"] = __version__
    attrs["units_system"] = UNITS_SYSTEM
    ds = xr.Dataset(data, coords=coords, attrs=attrs)
    for name in (*ds.data_vars, *ds.coords):
        if name in ATTRS:
            ds[name].attrs.update(long_name=ATTRS[name][0], units=ATTRS[name][1])
    ds["filament"].attrs.update(long_name="filament (F1 is the scene's filaments.0)")
    return ds
