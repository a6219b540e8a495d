"""The API gives what the CLI prints: `plan --json`, `choose --json`, `simulate`'s
summary.json and time series, `case-study`'s case_study.json and `sweep`'s sweep.csv, for
every example scenario."""

import json
import re

import numpy as np
import pandas as pd
import pytest

import auv_energy as ae
from conftest import EXAMPLES, REPO, run_cli

VEHICLE_EXAMPLES = [p for p in EXAMPLES if re.search(r"^\[vehicle\]", p.read_text(), re.M)]


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_plan_equals_cli_json(cli, path):
    expected = json.loads(run_cli(cli, "plan", "--json", path).stdout)
    p = ae.plan(ae.Scenario.from_toml(path))
    assert p.to_dict() == expected
    assert (p.range_m, p.energy_used_j, p.stop_reason) == (
        expected["range_m"],
        expected["energy_used_j"],
        expected["stop_reason"],
    )
    seg = p.segments
    assert isinstance(seg, pd.DataFrame) and len(seg) == len(expected["segments"])
    assert seg["end_m"].tolist() == [s["end_m"] for s in expected["segments"]]


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_choose_equals_cli_json(cli, path):
    expected = json.loads(run_cli(cli, "choose", "--json", path).stdout)
    c = ae.choose(ae.Scenario.from_toml(path))
    assert c.to_dict() == expected
    t = c.table
    assert len(t) == sum(len(g["options"]) for g in expected["comparisons"])
    assert t["best"].sum() >= len(expected["comparisons"])


def test_choose_launch_window_equals_cli(cli):
    path = REPO / "examples" / "launch-window.toml"
    expected = json.loads(
        run_cli(cli, "choose", "--json", "--launch-window", "0,21600,3600", path).stdout
    )
    c = ae.choose(ae.Scenario.from_toml(path), launch_window=(0, 21600, 3600))
    assert c.to_dict() == expected
    assert c.best("launch_time") == expected["comparisons"][0]["best"]


@pytest.mark.parametrize("path", VEHICLE_EXAMPLES, ids=lambda p: p.stem)
def test_simulate_equals_cli(cli, path, tmp_path):
    run_cli(cli, "simulate", path, "--out", tmp_path)
    expected = json.loads((tmp_path / "summary.json").read_text())
    s = ae.simulate(ae.Scenario.from_toml(path))
    assert s.to_dict() == expected
    csv = pd.read_csv(tmp_path / "timeseries.csv")
    ts = s.timeseries
    assert list(ts.columns) == list(csv.columns) == s.columns
    assert len(ts) == len(csv)
    # The CSV rounds (times to 1 ms, the rest to 7 or 10 significant digits).
    np.testing.assert_allclose(ts["t_s"], csv["t_s"], atol=5e-4, rtol=0)
    for c in csv.columns:
        np.testing.assert_allclose(
            ts[c].to_numpy(), csv[c].to_numpy(), rtol=1e-6, atol=1e-12, err_msg=c
        )


def test_simulate_without_series_keeps_the_summary(cli, tmp_path):
    path = VEHICLE_EXAMPLES[0]
    full = ae.simulate(ae.Scenario.from_toml(path))
    short = ae.simulate(ae.Scenario.from_toml(path), timeseries=False)
    assert short.to_dict() == full.to_dict()
    assert short.values.shape == (0, len(full.columns))


def test_case_study_equals_cli(cli, tmp_path):
    run_cli(cli, "case-study", "--out", tmp_path, "--period-h", "4")
    expected = json.loads((tmp_path / "case_study.json").read_text())
    cs = ae.case_study(period_h=4)
    assert cs.to_dict() == expected
    assert len(cs.cases) == 9 and cs.period_h == 4


@pytest.mark.parametrize(
    "example, flags, kwargs",
    [
        ("ensemble-phase-tidal", [], {}),
        (
            "ensemble-phase-tidal",
            ["--launch-window", "0,7200,7200", "--hotel-w", "10,40", "--directions"],
            {"launch_window": (0, 7200, 7200), "hotel_w": [10, 40], "directions": True},
        ),
        ("ensemble-tidal", ["--members", "1,3"], {"members": [1, 3]}),
    ],
)
def test_sweep_equals_cli(cli, tmp_path, example, flags, kwargs):
    path = REPO / "examples" / f"{example}.toml"
    run_cli(cli, "sweep", path, "--out", tmp_path, *flags)
    expected = pd.read_csv(tmp_path / "sweep.csv")
    sc = ae.Scenario.from_toml(path)
    got = ae.sweep(sc, **kwargs)
    pd.testing.assert_frame_equal(got, expected)
    # Whatever the number of threads.
    pd.testing.assert_frame_equal(ae.sweep(sc, jobs=1, **kwargs), expected)
    # The summary by the CLI's code, from the table handed back.
    summary = ae.sweep_summary(got, name=sc.name)
    pd.testing.assert_frame_equal(summary.table, pd.read_csv(tmp_path / "summary.csv"))
    assert summary.to_dict() == json.loads((tmp_path / "summary.json").read_text())


def test_robust_plan_equals_cli(cli):
    path = REPO / "examples" / "ensemble-phase-tidal.toml"
    for flag in ["range_quantile:0.1", "off"]:
        expected = json.loads(run_cli(cli, "plan", "--json", "--robust", flag, path).stdout)
        p = ae.plan(ae.Scenario.from_toml(path), robust=flag)
        assert p.to_dict() == expected
        assert (p.robust is None) == (flag == "off")
    with pytest.raises(ValueError, match="robust: `best`"):
        ae.plan(ae.Scenario.from_toml(path), robust="best")


def test_sweep_over_vehicles_equals_cli(cli, tmp_path):
    f = tmp_path / "two.toml"
    f.write_text(
        'name = "two vehicles"\n[power]\nhotel_w = 20.0\n[battery]\ninitial_energy_j = 5.0e5\n'
        "[path]\nwaypoints_ned_m = [[0.0, 0.0, 5.0], [2000.0, 0.0, 5.0]]\n"
        '[current]\nkind = "uniform"\nvelocity_ned_mps = [-0.2, 0.0, 0.0]\n'
    )
    out = tmp_path / "out"
    run_cli(cli, "sweep", f, "--vehicles", "bluerov2-heavy,remus100", "--hotel-w", "10,30", "--out", out)
    expected = pd.read_csv(out / "sweep.csv")
    # A scenario is whole (here with the ROV); `vehicles` flies it with each vehicle in turn.
    sc = ae.Scenario.from_dict(
        {
            "name": "two vehicles",
            "vehicle": {"preset": "bluerov2-heavy"},
            "power": {"hotel_w": 20.0},
            "battery": {"initial_energy_j": 5.0e5},
            "path": {"waypoints_ned_m": [[0.0, 0.0, 5.0], [2000.0, 0.0, 5.0]]},
            "current": {"kind": "uniform", "velocity_ned_mps": [-0.2, 0.0, 0.0]},
        }
    )
    got = ae.sweep(sc, vehicles=["bluerov2-heavy", "remus100"], hotel_w=[10, 30])
    pd.testing.assert_frame_equal(got, expected)
    summary = ae.sweep_summary(got, name="two vehicles")
    pd.testing.assert_frame_equal(summary.table, pd.read_csv(out / "summary.csv"))
    assert summary.to_dict() == json.loads((out / "summary.json").read_text())


def test_sweep_parquet_is_the_csv(cli, tmp_path):
    """`sweep.parquet`, read by Apache Arrow (pyarrow), holds the CSV's rows exactly."""
    pytest.importorskip("pyarrow")
    path = REPO / "examples" / "ensemble-tidal.toml"
    run_cli(cli, "sweep", path, "--members", "0,5", "--hotel-w", "15,30", "--out", tmp_path)
    pq = pd.read_parquet(tmp_path / "sweep.parquet")
    csv = pd.read_csv(tmp_path / "sweep.csv", keep_default_na=False, na_values={"range_m": [""]})
    assert list(pq.columns) == list(csv.columns) and len(pq) == len(csv) == 4
    for c in csv.columns:
        if pd.api.types.is_numeric_dtype(pq[c]) and not pd.api.types.is_bool_dtype(pq[c]):
            np.testing.assert_array_equal(pq[c].to_numpy(float), csv[c].to_numpy(float), err_msg=c)
        else:
            assert pq[c].fillna("").astype(str).str.lower().tolist() == csv[c].astype(str).str.lower().tolist(), c
