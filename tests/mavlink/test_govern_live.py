"""`auv-energy govern --connect` against a scripted ArduSub vehicle written with pymavlink (the
reference implementation of MAVLink): `scripted_vehicle.py` serves a mission, drains a battery
by P = 20 + 24 u^3 W in a known current and answers DO_CHANGE_SPEED and DO_SET_MODE.

Checked: the governor downloads the mission, estimates the current within 0.05 m/s, commands
the speeds that `auv-energy plan` computes for the true current from where each was sent
(within 2 %), sends nothing without --command, warns when the reserve is not enough to come
back and (with --reserve-action return) switches the vehicle to GUIDED to the launch point
once, resends a command whose ACK was lost, says when the telemetry is lost and resumes
commanding when it is back, follows a reboot and a changed mission; the pymavlink-recorded log
of the run is read by `auv-energy log`.

Run: AUV_ENERGY_BIN=target/release/auv-energy python -m pytest -q tests/mavlink
"""

import json
import math
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

pymavlink = pytest.importorskip("pymavlink")
from pymavlink import mavutil  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
BIN = os.environ.get("AUV_ENERGY_BIN", str(ROOT / "target" / "release" / "auv-energy"))
CURRENT = (0.10, -0.05)
POWER = "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n"
PLANNER = '[planner]\nmode = "optimal"\nobjective = "min_energy"\n'


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def scenario(tmp, battery_j=200000.0, reserve_j=20000.0, extra=""):
    p = tmp / "governed.toml"
    p.write_text(f"{POWER}[battery]\ninitial_energy_j = {battery_j}\n"
                 f"final_energy_j = {reserve_j}\n{PLANNER}{extra}")
    return p


def fly(tmp, vehicle_args=(), govern_args=(), battery_j=200000.0, reserve_j=20000.0,
        give_up_s=2.0, udp=False, scenario_extra=""):
    """Runs the scripted vehicle and the governor against it; returns (vehicle record, governor
    summary JSON, governor JSON lines, governor stderr)."""
    port = free_port()
    out, tlog, lines = tmp / "vehicle.json", tmp / "run.tlog", tmp / "governor.jsonl"
    vehicle = [sys.executable, str(HERE / "scripted_vehicle.py"), "--port", str(port), "--out",
               str(out), "--tlog", str(tlog), *vehicle_args, *(["--udp"] if udp else [])]
    governor = [BIN, "govern", "--connect",
                f"udpin:127.0.0.1:{port}" if udp else f"tcp:127.0.0.1:{port}", "--scenario",
                str(scenario(tmp, battery_j, reserve_j, scenario_extra)), "--log", str(lines), "--json",
                "--give-up-after", str(give_up_s), *govern_args]
    if udp:
        # The governor listens first; the vehicle sends to it.
        g = subprocess.Popen(governor, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        v = subprocess.Popen(vehicle, stdout=subprocess.PIPE, text=True)
        assert v.stdout.readline().strip() == "listening"
        stdout, stderr = g.communicate(timeout=300)
        g = subprocess.CompletedProcess(governor, g.returncode, stdout, stderr)
    else:
        v = subprocess.Popen(vehicle, stdout=subprocess.PIPE, text=True)
        assert v.stdout.readline().strip() == "listening"
        g = subprocess.run(governor, capture_output=True, text=True, timeout=300)
    v.wait(timeout=60)
    assert g.returncode == 0, g.stderr
    assert v.returncode == 0
    record = json.loads(out.read_text())
    rows = [json.loads(x) for x in lines.read_text().splitlines()]
    return record, json.loads(g.stdout), rows, g.stderr


def planned_speed(tmp, position, waypoints, depth=5.0, power=POWER, over="water"):
    """The speed `auv-energy plan` gives the first stretch from `position` through `waypoints`
    in the true current (on the power curve `power`, by default the scenario's): through the
    water, or (`over="ground"`) over the ground along the path."""
    pts = [[position[0], position[1], depth]] + [[n, e, depth] for n, e in waypoints]
    p = tmp / "truth.toml"
    p.write_text(f"{power}[battery]\ninitial_energy_j = 200000.0\nfinal_energy_j = 20000.0\n"
                 f"[path]\nwaypoints_ned_m = {json.dumps(pts)}\n"
                 f"[current]\nkind = \"uniform\"\nvelocity_ned_mps = [{CURRENT[0]}, {CURRENT[1]}, 0.0]\n"
                 f"{PLANNER}")
    r = subprocess.run([BIN, "plan", str(p), "--json"], capture_output=True, text=True, check=True)
    return json.loads(r.stdout)["segments"][0][f"{over}_speed_mps"]


def events(rows, kind):
    return [r for r in rows if r.get("event") == kind]


@pytest.fixture(scope="module")
def governed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("governed")
    return tmp, fly(tmp, ["--speedup", "50"], ["--command"])


def test_the_mission_is_downloaded_and_the_current_estimated(governed):
    _, (record, summary, rows, _) = governed
    assert record["mission_requests"] >= 1 and record["item_requests"] >= 3
    # It streams: the governor never asks for telemetry.
    assert record["stream_requests"] == 0
    assert summary["waypoints"] == 3 and summary["mission_from"] == "vehicle"
    assert events(rows, "mission")[0]["text"] == "mission read: 3 waypoints"
    est = summary["last"]["current_ned_mps"]
    assert abs(est[0] - CURRENT[0]) < 0.05 and abs(est[1] - CURRENT[1]) < 0.05, est
    # Published for the ground station.
    assert {"AE_CUR_N", "AE_CUR_E", "AE_SPEED", "AE_MARGIN"} <= set(record["named"])
    assert any(s["severity"] == 6 and s["text"].startswith("AE cur") for s in record["statustext"])


def test_the_commanded_speeds_are_the_planners_for_the_true_current(governed):
    tmp, (record, _, _, _) = governed
    speeds = record["speeds"]
    assert len(speeds) >= 2, speeds  # one per leg at least
    legs = {s["seq"] for s in speeds}
    assert legs == {1, 2}, speeds
    for s in speeds:
        # Each accepted speed is the ground speed the plan from where it was sent gives in the
        # true current (the vehicle holds it over the ground, as ArduSub does), which differs
        # from the water speed planned.
        rest = record["mission"][s["seq"]:]
        want = planned_speed(tmp, s["position_ned_m"], rest, over="ground")
        water = planned_speed(tmp, s["position_ned_m"], rest)
        assert abs(s["speed_mps"] - want) <= 0.02 * want, (s, want)
        assert abs(want - water) > 0.02, (want, water)
        assert s["speed_type"] == 1.0, s
    # DO_CHANGE_SPEED: speed type 1 (ground speed), throttle -1 (unchanged).
    c = record["commands"][0]
    assert c["command"] == 178 and c["params"][0] == 1.0 and c["params"][2] == -1.0


def test_the_pymavlink_log_of_the_run_is_read(governed):
    tmp, _ = governed
    tlog = tmp / "run.tlog"
    m = mavutil.mavlink_connection(str(tlog))
    n = 0
    while m.recv_match() is not None:
        n += 1
    r = subprocess.run([BIN, "log", str(tlog), "--json"], capture_output=True, text=True,
                       check=True)
    j = json.loads(r.stdout)
    assert j["packets"] == n and j["bad_crc"] == 0
    assert len(j["legs"]) == 2
    c = j["current_ned_mps"]
    assert abs(c[0] - CURRENT[0]) < 0.05 and abs(c[1] - CURRENT[1]) < 0.05


def test_over_udp_as_a_router_sends(tmp_path):
    record, summary, _, _ = fly(tmp_path, ["--speedup", "50", "--max-time", "300"], ["--command"],
                                udp=True)
    assert summary["waypoints"] == 3 and record["speeds"]
    est = summary["last"]["current_ned_mps"]
    assert abs(est[0] - CURRENT[0]) < 0.05 and abs(est[1] - CURRENT[1]) < 0.05, est


def test_without_command_nothing_is_sent(tmp_path):
    record, summary, _, _ = fly(tmp_path, ["--speedup", "50", "--max-time", "300"])
    assert record["commands"] == [] and record["position_targets"] == []
    assert record["mission_requests"] >= 1
    assert summary["reports"] > 0


def test_the_reserve_warns_and_the_return_is_asked_once(tmp_path):
    # 60 kJ with a 40 kJ reserve: going out ~450 m uses ~16 kJ, so the return is needed.
    record, summary, rows, _ = fly(
        tmp_path, ["--speedup", "50"], ["--command", "--reserve-action", "return"],
        battery_j=60000.0, reserve_j=40000.0)
    warnings = [s for s in record["statustext"] if s["severity"] == 4]
    assert warnings and "RESERVE" in warnings[0]["text"]
    assert summary["first_return_needed_s"] is not None
    assert [m["mode"] for m in record["set_mode"]] == [4]  # GUIDED, once
    t = record["position_targets"]
    assert t and all(abs(p["ned_m"][0]) < 1.0 and abs(p["ned_m"][1]) < 1.0 for p in t)
    assert record["mode"] == 4 and record["done"]
    # Back at the launch point.
    assert abs(record["position_ned_m"][0]) < 3.0 and abs(record["position_ned_m"][1]) < 3.0
    assert events(rows, "return")


def test_warn_only_never_switches_the_mode(tmp_path):
    record, _, rows, _ = fly(tmp_path, ["--speedup", "50", "--max-time", "400"], ["--command"],
                             battery_j=60000.0, reserve_j=40000.0)
    assert any(s["severity"] == 4 for s in record["statustext"])
    assert record["set_mode"] == [] and events(rows, "return_needed")


def test_a_lost_ack_is_sent_again(tmp_path):
    record, _, _, _ = fly(tmp_path, ["--speedup", "20", "--max-time", "200", "--drop-acks", "1"],
                          ["--command"])
    speed = [c for c in record["commands"] if c["command"] == 178]
    assert len(speed) >= 2 and speed[1]["confirmation"] == 1, speed
    assert record["speeds"], "accepted after the resend"


def test_a_cut_link_is_said_held_and_resumed(tmp_path):
    # 30 s of vehicle time without telemetry (3 s of wall clock at 10x).
    record, _, rows, stderr = fly(
        tmp_path, ["--speedup", "10", "--max-time", "160", "--cut-at", "60", "--cut-for", "30"],
        ["--command", "--link-timeout", "1.5"], give_up_s=8.0)
    # (The vehicle's end is a last loss.)
    lost = [e for e in events(rows, "link_lost") if e["t_s"] < record["end_t_s"] - 1.0]
    back = events(rows, "link_back")
    assert len(lost) == 1 and len(back) == 1, rows
    assert 55.0 <= lost[0]["t_s"] <= 62.0
    assert "holds" in lost[0]["text"]
    # Commanding resumes: the speed is sent again after the link came back.
    after = [c for c in record["commands"] if c["t_s"] >= 90.0]
    assert after, record["commands"]
    assert "telemetry lost" in stderr


def test_a_reboot_and_a_changed_mission_are_followed(tmp_path):
    record, summary, rows, _ = fly(
        tmp_path, ["--speedup", "50", "--max-time", "700", "--reboot-at", "100",
                   "--change-mission-at", "200", "--new-waypoints", "450,0;450,-300"],
        ["--command"])
    assert events(rows, "reboot") and events(rows, "mission_changed")
    reports = [r for r in rows if "energy_left_j" in r]
    # The energy count carries on across the reboot: what is left never goes back up.
    left = [r["energy_left_j"] for r in reports]
    assert all(b <= a + 1.0 for a, b in zip(left, left[1:])), left
    # Time carries on too.
    ts = [r["t_s"] for r in reports]
    assert all(b > a for a, b in zip(ts, ts[1:]))
    # After the change the governor flies the new mission: its second leg goes west, with a
    # speed of its own, the planner's for the true current.
    changed = events(rows, "mission_changed")[0]["t_s"]
    assert summary["waypoints"] == 3
    assert record["speeds"][0]["t_s"] < record["reboot_t_s"] <= record["speeds"][1]["t_s"]
    west = [x for x in record["speeds"] if x["t_s"] > changed and x["seq"] == 2]
    assert west, record["speeds"]
    want = planned_speed(tmp_path, west[-1]["position_ned_m"], record["new_mission"][2:],
                         over="ground")
    assert abs(west[-1]["speed_mps"] - want) <= 0.02 * want, (west, want)


def test_a_power_curve_learnt_live_gives_the_speeds_of_the_vehicles_own(tmp_path):
    """The vehicle draws 35 + 18 u^3 W, not the scenario's 20 + 24 u^3: sitting disarmed for
    60 s before the dive shows its hotel load, its steady flight the propulsion; with
    --power-curve live the governor commands the speeds the planner gives on the vehicle's own
    curve, which differ by more than 10 % from those of the scenario's."""
    truth = "[power]\nhotel_w = 35.0\npropulsion_coefficient = 18.0\nmax_speed_mps = 2.0\n"
    record, summary, rows, _ = fly(
        tmp_path, ["--speedup", "50", "--hotel-w", "35", "--coefficient", "18",
                   "--rest-before", "60"],
        ["--command", "--power-curve", "live"])
    last = summary["last"]
    assert abs(last["power_hotel_w"] - 35.0) < 1.0, last
    assert abs(last["power_scale"] - 0.75) < 0.04, last
    assert {"AE_HOTEL", "AE_PSCALE"} <= set(record["named"])
    speeds = record["speeds"]
    assert {1, 2} <= {s["seq"] for s in speeds}, speeds
    for seq in (1, 2):
        s = [x for x in speeds if x["seq"] == seq][-1]
        rest = record["mission"][seq:]
        want = planned_speed(tmp_path, s["position_ned_m"], rest, power=truth, over="ground")
        scenario_curve = planned_speed(tmp_path, s["position_ned_m"], rest, over="ground")
        assert abs(want - scenario_curve) > 0.1 * want, (want, scenario_curve)
        if seq == 1:
            # One heading so far: the hotel load is known from the rest, the propulsion not
            # yet (the current along the heading and the propulsion trade off); nearer the
            # vehicle's own speed than the scenario's curve gives.
            assert abs(s["speed_mps"] - want) < abs(scenario_curve - want), (s, want)
        else:
            # After the turn both are known.
            assert abs(s["speed_mps"] - want) <= 0.03 * want, (s, want)


def test_a_dvl_gives_the_current_when_the_navigation_velocity_drifts(tmp_path):
    """The autopilot's velocity (GLOBAL_POSITION_INT) is biased by (0.15, 0.10) m/s; a DVL
    (VISION_POSITION_DELTA from component 197, as the BlueOS extension sends it) measures the
    velocity over ground: the governor estimates the current from it within 0.03 m/s, where
    without the DVL the bias goes into the estimate."""
    bias = ["--nav-velocity-bias", "0.15,0.10"]
    runs = {}
    for name, dvl in (("dvl", ["--dvl"]), ("nav", [])):
        (tmp_path / name).mkdir()
        runs[name] = fly(tmp_path / name, ["--speedup", "50", *dvl, *bias])[1]
    est = runs["dvl"]["last"]["current_ned_mps"]
    assert abs(est[0] - CURRENT[0]) < 0.03 and abs(est[1] - CURRENT[1]) < 0.03, est
    est = runs["nav"]["last"]["current_ned_mps"]
    assert abs(est[0] - CURRENT[0]) + abs(est[1] - CURRENT[1]) > 0.1, est


def test_a_vehicle_that_streams_only_when_asked_is_asked(tmp_path):
    """ArduPilot on a port whose stream rates are 0 sends its HEARTBEAT only: the governor asks
    for the telemetry it reads (SET_MESSAGE_INTERVAL, REQUEST_DATA_STREAM) and governs."""
    record, summary, rows, _ = fly(tmp_path, ["--speedup", "50", "--stream-on-request"],
                                   ["--command"])
    assert record["stream_requests"] >= 1
    assert len(events(rows, "streams")) == 1
    est = summary["last"]["current_ned_mps"]
    assert abs(est[0] - CURRENT[0]) < 0.05 and abs(est[1] - CURRENT[1]) < 0.05, est
    assert {s["seq"] for s in record["speeds"]} == {1, 2}


def test_the_thrust_estimator_reads_the_motor_outputs(tmp_path):
    """A BlueROV2 Heavy on ArduSub's VECTORED_6DOF frame: the governor asks for its motor
    parameters (PARAM_REQUEST_READ), and from SERVO_OUTPUT_RAW, through the T200's curve and
    the frame's geometry balanced by the preset's damping, reads the water speed within 3 % of
    the vehicle's; so does `govern --replay` of the recorded log."""
    vehicle = '[vehicle]\npreset = "bluerov2-heavy"\n'
    record, summary, rows, _ = fly(tmp_path, ["--speedup", "50", "--servo"], ["--command"],
                                   scenario_extra=vehicle)
    assert record["param_requests"] >= 25
    assert summary["thrust_estimator"].startswith("on"), summary["thrust_estimator"]
    assert events(rows, "thrust")[0]["text"].startswith("thrust estimator on")
    speeds = record["speeds"]
    # Reports on each leg while a speed is held: the thrust's speed is the vehicle's.
    reports = [r for r in rows if "event" not in r]
    # When the target changes (the vehicle stops a step at each waypoint).
    turns = [b["t_s"] for a, b in zip(reports, reports[1:]) if a.get("target") != b.get("target")]
    checked = 0
    for r in reports:
        if r.get("thrust_water_speed_mps") is None or any(abs(r["t_s"] - t) < 5.0 for t in turns):
            continue
        if r["t_s"] >= record["done_t_s"] - 1.0:
            continue  # at the end: stopped
        # The speed the vehicle holds (it takes a new one at once), set 1 s before or more.
        set_ = [s for s in speeds if s["t_s"] <= r["t_s"]]
        if not set_ or r["t_s"] - set_[-1]["t_s"] < 1.0:
            continue
        # It holds that ground speed along the leg to its target: through the water, what is
        # left after the current.
        g = set_[-1]["speed_mps"]
        to = record["mission"][r["target"]]
        dn, de = to[0] - r["position_ned_m"][0], to[1] - r["position_ned_m"][1]
        d = math.hypot(dn, de)
        u = math.hypot(g * dn / d - CURRENT[0], g * de / d - CURRENT[1])
        assert abs(r["thrust_water_speed_mps"] - u) <= 0.03 * u, (r, u)
        checked += 1
    assert checked >= 20, checked
    est = summary["last"]["current_ned_mps"]
    assert abs(est[0] - CURRENT[0]) < 0.05 and abs(est[1] - CURRENT[1]) < 0.05, est
    # The recorded log, replayed: the same parameters and outputs, the same estimator.
    p = tmp_path / "replay.toml"
    p.write_text(f"{POWER}[battery]\ninitial_energy_j = 200000.0\nfinal_energy_j = 20000.0\n"
                 f"{PLANNER}{vehicle}[path]\nstraight_m = 100.0\n")
    r = subprocess.run([BIN, "govern", "--scenario", str(p), "--replay", str(tmp_path / "run.tlog"),
                        "--json"], capture_output=True, text=True, check=True)
    j = json.loads(r.stdout)
    assert j["thrust_estimator"].startswith("on"), j["thrust_estimator"]
    assert j["last"]["thrust_water_speed_mps"] is not None
