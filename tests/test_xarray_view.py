"""xarray views: a run's and a sweep's arrays under named dimensions and coordinates, the same
values as load_run and dataset.csv give, and a file xarray writes and reads back."""

import csv

import numpy as np
import pytest
import xarray as xr
import yaml

import tibm
from tibm.grid import Grid

from test_study import symmetric_sweep



def test_a_run_as_a_dataset(scenes_dir, tmp_path):
    result = tibm.run(tibm.scene(scenes_dir / "demo.yaml", {
        "domain.nx": 64, "domain.ny": 16, "time.dt": 5e-4, "time.t_end": 0.004, "output.interval": 0.001,
        "output.field_interval": 0.002, "render": None, "filaments.1.points": 25}), tmp_path / "run", progress=False)
    run = result.load()
    ds = run.to_xarray()
    assert dict(ds.sizes) == {"time": 5, "filament": 2, "point": 40, "field_time": 3, "x_face": 64, "x_centre": 64,
                              "y_face": 17, "y_centre": 16}
    assert list(ds.filament.values) == ["F1", "F2"]
    np.testing.assert_array_equal(ds.x.values, run.points[..., 0])
    np.testing.assert_array_equal(ds.y.sel(filament="F2").values, run.points[:, 1, :, 1])
    assert np.isnan(ds.x.sel(filament="F2", point=slice(25, None))).all()  # beyond F2's own 25 points
    np.testing.assert_array_equal(ds.length_change.values, run.diagnostics["length_change"])
    # each filament's angle and point noise, as the analysis measures them (analysis.json's series)
    from tibm.analysis.run import run_series

    series = run_series(run)
    for f, s in zip(("F1", "F2"), series):
        np.testing.assert_allclose(np.degrees(ds.theta.sel(filament=f).values), s["theta_deg"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(ds.alpha.sel(filament=f).values, s["alpha_deg"], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(ds.link_spread.sel(filament=f).values, s["link_spread"])
        np.testing.assert_array_equal(ds.point_curvature.sel(filament=f).values, s["point_curvature"])
    np.testing.assert_array_equal(run.alpha, ds.alpha.values)
    assert ds.alpha.dims == ("time", "filament") and ds.alpha.attrs["units"] == "degree"
    assert 80 < float(ds.alpha.isel(time=0, filament=0)) < 90  # started 5 deg off the flow: 85 deg from the vertical
    assert ds.kinetic_energy.dims == ("time",) and ds.elastic_energy.dims == ("time", "filament")
    grid = Grid.from_scene(run.scene)
    assert ds.u.dims == ("field_time", "x_face", "y_centre") and ds.vorticity.dims == ("field_time", "x_face", "y_face")
    np.testing.assert_array_equal(ds.x_centre.values, grid.x_centres())
    np.testing.assert_array_equal(ds.y_face.values, grid.y_faces())
    np.testing.assert_array_equal(ds.v.values, run.fields["v"])
    np.testing.assert_array_equal(ds.p.isel(field_time=-1).values, run.fields["p"][-1])
    # the scene as an attribute: it reads back as the run's scene
    assert tibm.scene(yaml.safe_load(ds.attrs["scene"])) == run.scene
    assert ds.attrs["status"] == "finished" and ds.attrs["nx"] == 64
    # every variable and coordinate says what it is and in which units
    for name in (*ds.data_vars, *ds.coords):
        assert ds[name].attrs.get("long_name"), name
        assert name == "filament" or ds[name].attrs.get("units"), name
    assert ds.u.attrs["units"] == "length/time" and ds.time.attrs["units"] == "time"
    assert ds.p.attrs["units"] == "mass/time^2" and "fluid.rho" in ds.attrs["units_system"]
    # a file xarray writes (netCDF 3, through scipy) and reads back
    ds.to_netcdf(tmp_path / "run.nc", engine="scipy")
    with xr.open_dataset(tmp_path / "run.nc", engine="scipy") as back:
        np.testing.assert_array_equal(back.u.values, ds.u.values)
        assert back.attrs["scene"] == ds.attrs["scene"]


def test_a_sweep_as_a_dataset(tmp_path):
    entries = symmetric_sweep(tmp_path)
    ds = tibm.open_sweep(tmp_path)
    with open(tmp_path / "dataset.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert ds.sizes["case"] == 14 and list(ds.filament.values) == ["F1", "F2"]
    r = rows[3]
    cell = ds.sel(case=r["case_id"], filament=r["filament"])
    assert cell.orbit_class.item() == r["orbit_class"] and cell.tumbles.item() == float(r["tumbles"])
    assert cell.peak_turning_deg.item() == pytest.approx(float(r["peak_turning_deg"]))
    # the archived series over (case, filament, time)
    t, series, _ = entries["case00"]
    np.testing.assert_allclose(ds.time.values, t)
    np.testing.assert_allclose(ds.alpha_deg.sel(case="case00", filament="F2").values, series[1]["alpha_deg"], rtol=1e-6)


def test_without_xarray_the_view_says_what_to_install(tmp_path, monkeypatch):
    import sys

    symmetric_sweep(tmp_path)
    monkeypatch.setitem(sys.modules, "xarray", None)  # as if it were not installed
    with pytest.raises(ImportError, match=r"pip install 'tibm\[xarray\]'"):
        tibm.open_sweep(tmp_path)


def test_output_times_are_the_decimals_one_types(scenes_dir, tmp_path):
    # 48 steps of 6.25e-4 sum to 0.030000000000000002; written, the time is 0.03
    result = tibm.run(tibm.scene(scenes_dir / "demo.yaml", {
        "domain.nx": 64, "domain.ny": 16, "time.dt": 6.25e-4, "time.t_end": 0.06, "output.interval": 0.01,
        "output.field_interval": 0.03, "render": None}), tmp_path / "run", progress=False)
    run = result.load()
    assert sum([6.25e-4] * 48) != 0.03
    assert run.time.tolist() == [0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06]
    assert run.field_time.tolist() == [0.0, 0.03, 0.06]
    ds = run.to_xarray()
    assert float(ds.x.sel(time=0.03, filament="F1", point=0)) == run.points[3, 0, 0, 0]
    assert ds.u.sel(field_time=0.03).shape == (64, 16)
    xdmf = (tmp_path / "run" / "run.xdmf").read_text()
    assert '<Time Value="0.03"/>' in xdmf and "0.030000000000000002" not in xdmf
