"""`auv-energy govern --connect --command` against ArduSub itself, built for SITL (software in
the loop: the real autopilot code, its mission protocol, EKF, waypoint controller and battery
monitor flying a simulated vectored ROV). pymavlink is the ground station: it uploads a
mission (home and three waypoints at 5 m depth), arms, and switches to AUTO once the EKF uses
GPS; the governor connects on ArduSub's second MAVLink port.

Checked: the governor reads the mission (item 0 is home: 4 waypoints), every DO_CHANGE_SPEED
it sends is acknowledged, ArduSub's ground speed follows the speed commanded (ArduSub holds it
over the ground), and `--duration` governs that much vehicle time from the first sample, not
from the vehicle's boot (the vehicle has been up for about a minute when the governor starts).

Not yet checked, because it is not yet right (issue #36): the current's estimate in still
water, which is 0.2 m/s off with a power curve that is not SITL's.

ArduSub SITL is found in `$AUV_ARDUSUB_SITL` or `../shared/sitl` beside the repository; without
it the test is skipped (saying so), except in CI (`CI=true`), where it fails.

Run: AUV_ENERGY_BIN=target/release/auv-energy python -m pytest -q tests/sitl
"""

import json
import math
import os
import socket
import subprocess
import time
from pathlib import Path

import pytest

pymavlink = pytest.importorskip("pymavlink")
from pymavlink import mavutil  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
BIN = os.environ.get("AUV_ENERGY_BIN", str(ROOT / "target" / "release" / "auv-energy"))
SITL = Path(os.environ.get("AUV_ARDUSUB_SITL", str(ROOT.parent / "shared" / "sitl")))
SPEEDUP = 5
SCENARIO = """name = "ArduSub SITL"
[power]
hotel_w = 78.0
propulsion_coefficient = 212.0
max_speed_mps = 1.5
[battery]
initial_energy_j = 5.0e5
final_energy_j = 5.0e4
[planner]
mode = "optimal"
objective = "min_energy"
"""


def sitl_or_skip():
    start = SITL / "start-ardusub.sh"
    if not (start.exists() and (SITL / "ardusub").exists()):
        why = f"ArduSub SITL not found at {SITL} (set AUV_ARDUSUB_SITL)"
        if os.environ.get("CI") == "true":
            pytest.fail(f"{why}: CI requires it")
        pytest.skip(why)
    return start


def free_instance():
    """An ArduSub instance whose three TCP ports (5760 + 10 i, + 2, + 3) are free."""
    for i in range(20, 60):
        ok = True
        for p in (5760 + 10 * i, 5762 + 10 * i, 5763 + 10 * i):
            s = socket.socket()
            try:
                s.bind(("127.0.0.1", p))
            except OSError:
                ok = False
            finally:
                s.close()
        if ok:
            return i
    pytest.skip("no free ArduSub SITL ports")


def wait_text(m, needle, timeout_s):
    end = time.time() + timeout_s
    while time.time() < end:
        msg = m.recv_match(type="STATUSTEXT", blocking=True, timeout=2)
        if msg is not None and needle in msg.text:
            return True
    return False


def upload(m, lat0, lon0, items):
    def ll(n, e):
        return lat0 + n / 111320.0, lon0 + e / (111320.0 * math.cos(math.radians(lat0)))

    m.mav.mission_count_send(m.target_system, m.target_component, len(items))
    sent = 0
    while sent < len(items):
        req = m.recv_match(type=["MISSION_REQUEST_INT", "MISSION_REQUEST"], blocking=True,
                           timeout=10)
        assert req is not None, "ArduSub asked for no mission item"
        la, lo = ll(items[req.seq][0], items[req.seq][1])
        m.mav.mission_item_int_send(
            m.target_system, m.target_component, req.seq,
            mavutil.mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            mavutil.mavlink.MAV_CMD_NAV_WAYPOINT, 0, 1, 0, 0, 0, 0,
            int(la * 1e7), int(lo * 1e7), items[req.seq][2])
        sent = req.seq + 1
    ack = m.recv_match(type="MISSION_ACK", blocking=True, timeout=10)
    assert ack is not None and ack.type == 0, ack


def test_governed_on_ardusub_sitl(tmp_path):
    start = sitl_or_skip()
    inst = free_instance()
    pid = subprocess.check_output(
        [str(start), str(tmp_path / "sitl"), str(inst), str(SPEEDUP)], text=True).strip()
    governor = None
    try:
        m = None
        for _ in range(30):
            try:
                m = mavutil.mavlink_connection(f"tcp:127.0.0.1:{5760 + 10 * inst}",
                                               source_system=255)
                break
            except OSError:
                time.sleep(0.5)
        assert m is not None, "cannot connect to ArduSub SITL"
        assert m.wait_heartbeat(timeout=60) is not None, "no HEARTBEAT from ArduSub SITL"
        m.mav.request_data_stream_send(m.target_system, m.target_component,
                                       mavutil.mavlink.MAV_DATA_STREAM_ALL, 4, 1)
        assert wait_text(m, "using GPS", 120), "the EKF never used GPS"
        pos = m.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=10)
        upload(m, pos.lat / 1e7, pos.lon / 1e7,
               [(0, 0, 0), (150, 0, -5), (150, 150, -5), (0, 0, -5)])
        m.arducopter_arm()
        m.motors_armed_wait()
        mode = None
        for _ in range(60):
            m.set_mode(3)  # AUTO
            hb = m.recv_match(type="HEARTBEAT", blocking=True, timeout=3)
            mode = hb.custom_mode if hb is not None else None
            if mode == 3:
                break
            time.sleep(1)
        assert mode == 3, "ArduSub did not enter AUTO"
        scenario = tmp_path / "sitl.toml"
        scenario.write_text(SCENARIO)
        log = tmp_path / "governor.jsonl"
        duration_s = 100.0
        governor = subprocess.Popen(
            [BIN, "govern", "--connect", f"tcp:127.0.0.1:{5762 + 10 * inst}", "--scenario",
             str(scenario), "--command", "--duration", str(duration_s), "--json", "--log",
             str(log)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # The ground station watches the ground speed meanwhile.
        ground = []
        end = time.time() + 1.5 * duration_s / SPEEDUP + 30
        while governor.poll() is None and time.time() < end:
            msg = m.recv_match(type=["VFR_HUD", "GLOBAL_POSITION_INT"], blocking=True, timeout=2)
            if msg is not None and msg.get_type() == "GLOBAL_POSITION_INT":
                ground.append((msg.time_boot_ms / 1e3, math.hypot(msg.vx, msg.vy) / 100.0))
        out, err = governor.communicate(timeout=60)
        assert governor.returncode == 0, err
        summary = json.loads(out)
        rows = [json.loads(x) for x in log.read_text().splitlines()]
    finally:
        if governor is not None and governor.poll() is None:
            governor.kill()
        subprocess.call(["kill", pid])
    assert summary["waypoints"] == 4 and summary["mission_from"] == "vehicle", summary
    events = [r for r in rows if "event" in r]
    reports = [r for r in rows if "current_ned_mps" in r]
    assert any(e["event"] == "mission" for e in events), events
    commands = [e for e in events if e["event"] == "command"]
    assert commands and all("accepted" in e["text"] for e in commands), commands
    # --duration: that much vehicle time governed, from the first sample (the vehicle had
    # been up for about a minute of its own time before).
    span = reports[-1]["t_s"] - reports[0]["t_s"]
    assert reports[0]["t_s"] > 30.0, reports[0]
    assert 0.9 * duration_s <= span <= duration_s + 10.0, span
    # ArduSub flies each speed commanded over the ground, and the governor sends it the ground
    # speed the plan implies: its ground speed from 15 s after a command until the next is that
    # speed within 10 % (on the first leg, which the governed 100 s do not leave).
    times = [c["t_s"] for c in commands] + [float("inf")]
    checked = 0
    for k, c in enumerate(commands):
        # "ground speed 0.661 m/s accepted (the plan's ... through the water ...)".
        assert c["text"].startswith("ground speed "), c
        u = float(c["text"].split()[2])
        settled = [g for t, g in ground if c["t_s"] + 15.0 < t < times[k + 1]]
        if len(settled) >= 5:
            mean = sum(settled) / len(settled)
            assert abs(mean - u) <= 0.1 * u, (c, mean)
            checked += 1
    assert checked >= 1, (commands, ground[-5:])
