"""`GridCurrent.from_xarray` gives what the same data read from a file gives: regular grids
(times decoded or not), ROMS/CROCO output, a CF curvilinear grid on a projection, a member
dimension, and a dataset made in memory that never was a file."""

import numpy as np
import pandas as pd
import pytest
import xarray as xr

import auv_energy as ae
from conftest import FIXTURES, REPO


def scenario(file, path, **current):
    return {
        "power": {"hotel_w": 20.0, "propulsion_coefficient": 24.0, "max_speed_mps": 2.0},
        "battery": {"initial_energy_j": 1.728e6},
        "path": {"waypoints_geo": path},
        "current": dict({"kind": "grid", "file": file}, **current),
        "planner": {"mode": "optimal"},
    }


def plan_dict(d, **kw):
    return ae.plan(ae.Scenario.from_dict(d, **kw)).to_dict()


@pytest.mark.parametrize("decode_times", [True, False])
def test_regular_grid_in_a_scenario_file(decode_times):
    path = REPO / "examples" / "monterey-grid.toml"
    expected = ae.plan(ae.Scenario.from_toml(path)).to_dict()
    ds = xr.open_dataset(FIXTURES / "hycom_like.nc", decode_times=decode_times)
    g = ae.GridCurrent.from_xarray(
        ds, u="water_u", v="water_v", start_time="2000-01-01T00:00:00Z"
    )
    # The file's transient_energy_j (1000 J) is kept.
    assert ae.plan(ae.Scenario.from_toml(path, current=g)).to_dict() == expected


@pytest.mark.parametrize("file", ["roms_v1.nc", "roms_v2.nc"])
def test_roms(file):
    path = [[35.985, -122.02, 10.0], [36.02, -121.985, 15.0]]
    start = "2020-01-01T00:00:00Z"
    expected = plan_dict(scenario(file, path, start_time=start), base_dir=FIXTURES)
    g = ae.GridCurrent.from_xarray(xr.open_dataset(FIXTURES / file), u="u", v="v")
    assert g.start_time == start
    assert plan_dict(scenario(g, path, start_time=start)) == expected
    # The whole table from the grid itself.
    d = scenario("unused", path)
    d["current"] = g
    assert plan_dict(d) == expected


def test_croco_with_its_grid_merged():
    path = [[35.985, -122.02, 10.0], [36.02, -121.985, 15.0]]
    start = "2020-01-01T00:00:00Z"
    expected = plan_dict(
        scenario("croco_his.nc", path, start_time=start, grid_file="croco_grd.nc"),
        base_dir=FIXTURES,
    )
    his = xr.open_dataset(FIXTURES / "croco_his.nc")
    grd = xr.open_dataset(FIXTURES / "croco_grd.nc")
    g = ae.GridCurrent.from_xarray(xr.merge([his, grd], combine_attrs="override"), u="u", v="v")
    assert plan_dict(scenario(g, path, start_time=start)) == expected


def test_cf_curvilinear_projected_grid():
    ds = xr.open_dataset(FIXTURES / "polar_stereo.nc")
    lat = float(ds["latitude"].mean())
    lon = float(ds["longitude"].mean())
    path = [[lat - 0.02, lon - 0.05, 5.0], [lat + 0.02, lon + 0.05, 5.0]]
    start = pd.Timestamp(ds["time"].values[0]).strftime("%Y-%m-%dT%H:%M:%SZ")
    expected = plan_dict(scenario("polar_stereo.nc", path, start_time=start), base_dir=FIXTURES)
    g = ae.GridCurrent.from_xarray(ds, u="u", v="v")
    assert plan_dict(scenario(g, path, start_time=start)) == expected


def test_member_dimension_and_ensemble():
    path = [[35.95, -122.1, 0.0], [36.1, -122.05, 0.0]]
    start = "2000-01-01T00:00:00Z"
    ds = xr.open_dataset(FIXTURES / "ensemble_members.nc")
    g = ae.GridCurrent.from_xarray(ds, start_time=start, member=2)
    file_d = scenario("ensemble_members.nc", path, start_time=start, member=2)
    assert plan_dict(scenario(g, path)) == plan_dict(file_d, base_dir=FIXTURES)
    # Every member as an ensemble: the sweep is the file's.
    file_d["ensemble"] = {"members": "all"}
    mem_d = scenario(g, path)
    mem_d["ensemble"] = {"members": "all"}
    from_file = ae.sweep(ae.Scenario.from_dict(file_d, base_dir=FIXTURES))
    from_memory = ae.sweep(ae.Scenario.from_dict(mem_d))
    assert len(from_file) == 4
    pd.testing.assert_frame_equal(from_memory, from_file)


def test_a_dataset_made_in_memory_equals_it_written_to_a_file(tmp_path):
    # A rotating, strengthening current on a small grid, 0-360 longitudes, depth positive
    # down, times as datetimes: never read from a file.
    t = pd.date_range("2026-03-01", periods=9, freq="3h")
    lat = np.linspace(35.8, 36.3, 11)
    lon = np.linspace(237.7, 238.3, 13)
    depth = np.array([0.0, 20.0, 50.0])
    T, Z, Y, X = np.meshgrid(np.arange(9), depth, lat, lon, indexing="ij")
    speed = 0.2 + 0.02 * T - 0.002 * Z
    u = speed * np.cos(0.3 * T + 2 * (Y - 36.0))
    v = speed * np.sin(0.3 * T + 3 * (X - 238.0))
    ds = xr.Dataset(
        {
            "uo": (("time", "depth", "lat", "lon"), u, {"units": "m s-1"}),
            "vo": (("time", "depth", "lat", "lon"), v, {"units": "m s-1"}),
            "thetao": (("time", "depth", "lat", "lon"), 10 + 0 * u),
        },
        coords={
            "time": t,
            "depth": ("depth", depth, {"units": "m", "positive": "down"}),
            "lat": ("lat", lat, {"units": "degrees_north"}),
            "lon": ("lon", lon, {"units": "degrees_east"}),
        },
    )
    file = tmp_path / "made.nc"
    ds.to_netcdf(file)
    path = [[35.9, -122.2, 10.0], [36.0, -122.05, 30.0], [35.95, -121.95, 5.0]]
    start = "2026-03-01T03:00:00Z"
    expected = plan_dict(scenario(str(file), path, start_time=start))
    g = ae.GridCurrent.from_xarray(ds, start_time=start)
    import netCDF4

    encoded = netCDF4.Dataset("in-memory", memory=g.data).variables
    assert "uo" in encoded and "thetao" not in encoded  # other fields are left out
    assert plan_dict(scenario(g, path)) == expected
    assert expected["reached_end"] and len(expected["segments"]) > 1
