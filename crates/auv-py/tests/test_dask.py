"""A sweep on a Dask cluster (`dask.distributed.LocalCluster`, two worker processes) equals
the CLI's `sweep.csv`, whatever the batch size."""

import pandas as pd
import pytest

import auv_energy as ae
from conftest import REPO, run_cli

distributed = pytest.importorskip("dask.distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.mark.parametrize("batch_size", [None, 7])
def test_dask_sweep_equals_cli(cli, tmp_path, client, batch_size):
    path = REPO / "examples" / "ensemble-phase-tidal.toml"
    flags = ["--launch-window", "0,3600,3600", "--hotel-w", "15,30", "--directions"]
    run_cli(cli, "sweep", path, "--out", tmp_path, *flags)
    expected = pd.read_csv(tmp_path / "sweep.csv")
    got = ae.sweep(
        ae.Scenario.from_toml(path),
        launch_window=(0, 3600, 3600),
        hotel_w=[15, 30],
        directions=True,
        client=client,
        batch_size=batch_size,
    )
    assert len(got) == 2 * 30 * 2 * 2
    pd.testing.assert_frame_equal(got, expected)


def test_dask_sweep_of_data_held_in_memory(client):
    """The scenario travels to the workers with its in-memory current."""
    xr = pytest.importorskip("xarray")
    from conftest import FIXTURES

    ds = xr.open_dataset(FIXTURES / "ensemble_members.nc")
    g = ae.GridCurrent.from_xarray(ds, start_time="2000-01-01T00:00:00Z", member=0)
    d = {
        "power": {"hotel_w": 20.0, "propulsion_coefficient": 24.0, "max_speed_mps": 2.0},
        "battery": {"initial_energy_j": 1.728e6},
        "path": {"waypoints_geo": [[35.95, -122.1, 0.0], [36.1, -122.05, 0.0]]},
        "current": g,
        "ensemble": {"members": "all"},
    }
    sc = ae.Scenario.from_dict(d)
    local = ae.sweep(sc, directions=True)
    remote = ae.sweep(sc, directions=True, client=client, batch_size=3)
    pd.testing.assert_frame_equal(remote, local)
    assert len(local) == 8
