"""The package's behaviour as a Python citizen: the GIL is released while Rust works,
Ctrl-C stops a long simulation, scenarios pickle, and without pandas tables are dicts of
numpy arrays."""

import os
import pickle
import signal
import threading
import time

import numpy as np
import pytest

import auv_energy as ae
from auv_energy import _results
from conftest import EXAMPLES, REPO

LONG = {
    "name": "a long survey",
    "vehicle": {"preset": "bluerov2-heavy"},
    "power": {"hotel_w": 20.0},
    "battery": {"initial_energy_j": 9.0e5},
    "path": {"waypoints_ned_m": [[0.0, 0.0, 2.0], [5000.0, 0.0, 2.0]]},
    "current": {"kind": "uniform", "velocity_ned_mps": [0.1, 0.0, 0.0]},
    "planner": {"mode": "constant", "speed_mps": 0.5},
    "simulation": {"dt_s": 0.0002},
}


def test_ctrl_c_stops_a_long_simulation():
    sc = ae.Scenario.from_dict(LONG)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            ae.simulate(sc)  # 5 km at 0.5 m/s: hours of simulated time, many seconds
    finally:
        timer.cancel()


def test_the_gil_is_released_while_rust_works():
    sc = ae.Scenario.from_dict(
        dict(LONG, path={"waypoints_ned_m": [[0.0, 0.0, 2.0], [300.0, 0.0, 2.0]]})
    )
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    try:
        start = time.perf_counter()
        s = ae.simulate(sc, timeseries=False)
        end = time.perf_counter()
    finally:
        done.set()
        t.join()
    assert s.stop_reason == "end_of_path"
    during = [x for x in ticks if start < x < end]
    # Holding the GIL, the other thread could not run at all during the call.
    assert len(during) >= 10, (len(during), end - start)


def test_scenarios_pickle():
    path = REPO / "examples" / "tidal-out-and-back.toml"
    sc = ae.Scenario.from_toml(path)
    back = pickle.loads(pickle.dumps(sc))
    assert back.name == sc.name and back.path_length_m == sc.path_length_m
    assert ae.plan(back).to_dict() == ae.plan(sc).to_dict()


def test_without_pandas_tables_are_dicts_of_arrays(monkeypatch):
    monkeypatch.setattr(_results, "_pandas", lambda: None)
    p = ae.plan(ae.Scenario.from_toml(EXAMPLES[0]))
    seg = p.segments
    assert isinstance(seg, dict) and isinstance(seg["end_m"], np.ndarray)
    assert seg["end_m"][-1] == p.to_dict()["segments"][-1]["end_m"]


def test_dicts_take_numpy_values():
    d = dict(LONG)
    d.pop("vehicle")
    d.pop("simulation")
    d["power"] = {"hotel_w": 20.0, "propulsion_coefficient": 24.0, "max_speed_mps": 1.0}
    d["current"] = {"kind": "uniform", "velocity_ned_mps": np.array([0.1, 0.0, 0.0])}
    d["battery"] = {"initial_energy_j": np.float64(5.0e6)}
    d["path"] = {"straight_m": np.int64(2000)}
    p = ae.plan(ae.Scenario.from_dict(d))
    assert p.reached_end and p.path_length_m == 2000.0
