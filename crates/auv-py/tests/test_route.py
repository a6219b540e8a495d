"""auv_energy.route: the CLI's `route --json`, its tables, its errors."""

import json

import pytest

import auv_energy as ae
from conftest import REPO, run_cli

ROUTES = REPO / "examples" / "route"


def test_route_equals_the_cli_and_gives_tables(cli):
    path = ROUTES / "shear-min-time.toml"
    r = ae.route(path)
    assert r.to_dict() == json.loads(run_cli(cli, "route", path, "--json").stdout)
    assert r.objective == "min_time" and r.reached_end and not r.straight_line_chosen
    w = r.waypoints
    assert list(w.columns) == ["north_m", "east_m", "down_m"]
    assert w["east_m"].iloc[-1] == 10000.0 and (w["north_m"] > 500.0).any()
    assert len(r.segments) == len(r.to_dict()["segments"])
    assert r.method["relative_error"] < 1e-3
    assert "Route(" in repr(r)


def test_a_geographic_route_has_latitudes_and_longitudes():
    r = ae.route(ROUTES / "monterey-grid.toml")
    w = r.waypoints
    assert list(w.columns) == ["lat_deg", "lon_deg", "depth_m"]
    assert abs(w["lat_deg"].iloc[0] - 35.93) < 1e-12
    assert r.straight_line is None


def test_errors_name_the_key(tmp_path):
    power = "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n"
    f = tmp_path / "p.toml"
    f.write_text(power + "[battery]\ninitial_energy_j = 1e6\n[path]\nstraight_m = 1000.0\n")
    with pytest.raises(ValueError, match="route"):
        ae.route(f)
    g = tmp_path / "r.toml"
    g.write_text(
        power
        + "[battery]\ninitial_energy_j = 1e6\n[route]\nfrom_ned_m = [0.0, 0.0]\nto_ned_m = [0.0, 0.2]\n"
    )
    with pytest.raises(ValueError, match=r"route\.to_ned_m"):
        ae.route(g)
    with pytest.raises(ValueError, match="cannot read"):
        ae.route(tmp_path / "missing.toml")
    # A route scenario is refused by Scenario.from_toml, saying what to run.
    with pytest.raises(ValueError, match="auv-energy route"):
        ae.Scenario.from_toml(ROUTES / "shear-min-time.toml")
