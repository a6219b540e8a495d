"""Bad input raises ValueError naming the file (or `<dict>`), the key and the reason, with
the CLI's message where the CLI has one."""

import pytest

import auv_energy as ae
from conftest import REPO, run_cli

GOOD = {
    "power": {"hotel_w": 20.0, "propulsion_coefficient": 24.0, "max_speed_mps": 2.0},
    "battery": {"initial_energy_j": 1.728e6},
    "path": {"straight_m": 5000.0},
    "planner": {"mode": "optimal"},
}


def with_(path, value):
    d = {k: dict(v) for k, v in GOOD.items()}
    table, key = path.split(".")
    d.setdefault(table, {})[key] = value
    return d


@pytest.mark.parametrize(
    "path, value, words",
    [
        ("power.hotel_w", -20.0, ["key `power.hotel_w`"]),
        ("battery.initial_energy_j", "lots", ["key `battery.initial_energy_j`"]),
        ("path.straight_m", None, ["key `path.straight_m`", "None"]),
        ("planner.mode", "fastest", ["key `planner.mode`", "fastest"]),
        ("planner.colour", "red", ["planner", "colour"]),
        ("power.max_speed_mps", object(), ["key `power.max_speed_mps`", "object"]),
        ("path.straight_m", float("nan"), ["key `path.straight_m`"]),
    ],
)
def test_bad_dicts_name_the_key(path, value, words):
    with pytest.raises(ValueError) as e:
        ae.Scenario.from_dict(with_(path, value))
    msg = str(e.value)
    assert msg.startswith("<dict>: "), msg
    for w in words:
        assert w in msg, msg


def test_a_bad_file_gives_the_cli_message(cli, tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(
        "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n"
        "[battery]\ninitial_energy_j = 1.0e6\n[path]\nstraight_m = 100.0\n"
        "[current]\nkind = \"tidal\"\nconstituents = [{ period_s = 10.0, amplitude_ned_mps = [0.1, 0.0, 0.0] }]\n"
    )
    r = run_cli(cli, "plan", f, check=False)
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        ae.Scenario.from_toml(f)
    assert str(e.value) == r.stderr.strip().removeprefix("error: ")
    assert "key `current.constituents[0].period_s`" in str(e.value)


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        ae.Scenario.from_toml(tmp_path / "missing.toml")
    f = tmp_path / "broken.toml"
    f.write_text("[battery\ninitial_energy_j = 1")
    with pytest.raises(ValueError, match="broken.toml"):
        ae.Scenario.from_toml(f)
    with pytest.raises(ValueError, match="a dict of tables"):
        ae.Scenario.from_dict([1, 2])  # type: ignore[arg-type]


def test_requests_that_do_not_fit():
    sc = ae.Scenario.from_dict(GOOD)
    with pytest.raises(ValueError, match="key `vehicle`"):
        ae.simulate(sc)
    with pytest.raises(ValueError, match="members: `3` is not a member number"):
        ae.sweep(sc, members=[3])
    with pytest.raises(ValueError, match="launch_window: need FROM <= TO"):
        ae.sweep(sc, launch_window=(10, 0, 1))
    with pytest.raises(ValueError, match="hotel_w: must be"):
        ae.sweep(sc, hotel_w=[-1])
    with pytest.raises(ValueError, match="starts: .*neither a closed loop"):
        ae.choose(sc, starts=True)
    with pytest.raises(ValueError, match="launch_window: expected"):
        ae.choose(sc, launch_window=(0, 1))
    with pytest.raises(ValueError, match="period_h"):
        ae.case_study(period_h=0.001)
    with pytest.raises(TypeError, match="expected a Scenario"):
        ae.plan("examples/tidal-out-and-back.toml")  # type: ignore[arg-type]


def test_a_grid_current_that_does_not_fit(tmp_path):
    xr = pytest.importorskip("xarray")
    from conftest import FIXTURES

    ds = xr.open_dataset(FIXTURES / "hycom_like.nc")
    with pytest.raises(ValueError, match="no variable 'uo'"):
        ae.GridCurrent.from_xarray(ds)
    g = ae.GridCurrent.from_xarray(ds, u="water_u", v="water_v")
    d = {k: dict(v) for k, v in GOOD.items()}
    d["path"] = {"waypoints_geo": [[10.0, 10.0, 0.0], [10.1, 10.0, 0.0]]}  # off the grid
    d["current"] = g
    with pytest.raises(ValueError, match="latitude 10.0000 outside"):
        ae.plan(ae.Scenario.from_dict(d))
    d["current"] = {"kind": "grid", "file": g, "variables": ["nope", "water_v"]}
    with pytest.raises(ValueError, match=r"current.variables.*<xarray dataset \d+>.*`nope`"):
        ae.Scenario.from_dict(d)
    without_time = ds.isel(time=0, drop=True)
    with pytest.raises(ValueError, match="start_time"):
        ae.GridCurrent.from_xarray(without_time, u="water_u", v="water_v")


def test_an_impossible_plan_is_a_value_error_like_the_cli(cli, tmp_path):
    f = tmp_path / "fast.toml"
    f.write_text(
        "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n"
        "[battery]\ninitial_energy_j = 1.0e6\n[path]\nstraight_m = 100.0\n"
        "[planner]\nmode = \"constant\"\nspeed_mps = 3.0\n"
    )
    r = run_cli(cli, "plan", f, check=False)
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        ae.plan(ae.Scenario.from_toml(f))
    assert str(e.value) == r.stderr.strip().removeprefix("error: ")
