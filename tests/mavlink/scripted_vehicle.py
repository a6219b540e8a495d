"""A scripted ArduSub vehicle on a live MAVLink 2 link, written with pymavlink (the reference
implementation of MAVLink), for testing `auv-energy govern --connect` end to end.

It listens on TCP (`tcpin`; with --udp it sends to a UDP port, `udpout`, as BlueOS's router
sends to a ground station), and, as ArduSub does:
- sends HEARTBEAT at 1 Hz (MAV_TYPE_SUBMARINE, MAV_AUTOPILOT_ARDUPILOTMEGA, armed, AUTO = custom
  mode 3; GUIDED = 4 after a DO_SET_MODE), and at 2 Hz SYS_STATUS and BATTERY_STATUS (a 16 V
  battery drained by P = 20 + 24 u^3 W at water speed u), GLOBAL_POSITION_INT, ATTITUDE,
  VFR_HUD (airspeed 0, as ArduSub reports it) and MISSION_CURRENT, all timed by its own boot
  clock (`time_boot_ms`);
- serves its mission (MISSION_REQUEST_LIST -> MISSION_COUNT, MISSION_REQUEST_INT ->
  MISSION_ITEM_INT; item 0 is home, at the launch point);
- flies it holding a speed g over the ground along each leg in a known uniform current,
  crabbing, at whatever water speed u that takes (ArduSub's waypoint controller holds a
  horizontal ground speed);
- answers COMMAND_LONG DO_CHANGE_SPEED (sets g whatever the speed type, as ArduSub: "airspeed
  is treated as ground speed"; COMMAND_ACK accepted) and DO_SET_MODE (GUIDED: then flies to the
  SET_POSITION_TARGET_GLOBAL_INT it is given);
- records what it was sent (commands, STATUSTEXT, NAMED_VALUE_FLOAT) in a JSON file, and every
  packet both ways in a telemetry log (.tlog, each packet after its 8-byte time).

With --dvl a Water Linked DVL (component 197, as the BlueOS extension) sends its bottom track
as VISION_POSITION_DELTA (the position change over 0.5 s in the body frame, confidence 100);
--nav-velocity-bias N,E adds a bias to the velocity of GLOBAL_POSITION_INT (an autopilot whose
navigation filter drifts).

With --servo it is a BlueROV2 Heavy on ArduSub's VECTORED_6DOF frame to the thrust estimator:
SERVO_OUTPUT_RAW at 2 Hz carries the pulses ArduSub's mixer would send its eight T200s to hold
the water speed u (the surge damping of the `bluerov2-heavy` preset balanced by the four
horizontal thrusters, each on the T200's published curve at 16 V; MOT_n_DIRECTION as a
BlueROV2 Heavy's), and PARAM_REQUEST_READ is answered with PARAM_VALUE (FRAME_CONFIG,
MOT_n_DIRECTION, SERVOk_FUNCTION, SERVOk_REVERSED).

With --stream-on-request it sends only its HEARTBEAT until asked for telemetry
(REQUEST_DATA_STREAM or MAV_CMD_SET_MESSAGE_INTERVAL), as ArduPilot does on a port whose SRn_
stream rates are 0.

With --rest-before S it first sits disarmed at the launch point for S seconds (the thrusters
off: the battery feeds the hotel load only), as a vehicle does at the surface before a dive.

Its clock runs SPEEDUP times faster than the wall clock. Options can cut the link for a while
(nothing sent, nothing read: the vehicle holds its speed), reboot it (boot clock and energy
count restart at zero, the commanded speed is forgotten), or change its mission while it runs.

Run: python scripted_vehicle.py --port P --out RESULT.json --tlog RUN.tlog [options]
"""

import argparse
import json
import math
import struct
import sys
import time
from pathlib import Path

from pymavlink import mavutil
from pymavlink.dialects.v20 import ardupilotmega as mavlink

# The launch point and its metres per degree, as the fixture's log writer has them.
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "fixtures"))
from make_tlog import LAT0, LON0, m_per_deg  # noqa: E402

VOLTAGE = 16.0
T0_US = 1_765_000_000_000_000
DT_S = 0.5


MLAT, MLON = m_per_deg()
ROOT = Path(__file__).resolve().parent.parent.parent
# ArduSub's VECTORED_6DOF forward factors (motors 1-8) and a BlueROV2 Heavy's motor directions.
FORWARD_FACTOR = [-1, -1, 1, 1, 0, 0, 0, 0]
MOT_DIRECTION = [-1, -1, 1, 1, -1, 1, 1, -1]


def t200_at_16v():
    """(pwm_us, thrust_n) of the published T200 data at 16 V, by pulse width."""
    rows = []
    for line in (ROOT / "crates/auv-core/data/t200_performance_2019.csv").read_text().splitlines()[1:]:
        f = line.split(",")
        if float(f[0]) == 16.0:
            rows.append((float(f[1]), float(f[6]) * 9.80665))
    rows.sort()
    return rows


def interp(rows, x):
    if x <= rows[0][0]:
        return rows[0][1]
    for (x0, y0), (x1, y1) in zip(rows, rows[1:]):
        if x <= x1:
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    return rows[-1][1]


def surge_damping():
    import tomllib
    p = tomllib.loads((ROOT / "crates/auv-io/presets/bluerov2-heavy.toml").read_text())
    return p["linear_damping"][0], p["quadratic_damping"][0]


def servo_pulses(u, t200, damping):
    """The mixer's pulses for steady surge at water speed u: a common forward demand c, each
    horizontal motor's output f_n c pushing along its factor direction (forward part f_n/sqrt 2)
    on the T200 at the pulse 1500 + 400 f_n c, the sum balancing the damping; the pulse sent
    is 1500 + MOT_n_DIRECTION 400 f_n c."""
    dl, dq = damping
    x = dl * u + dq * u * abs(u)

    def force(c):
        return sum(f / math.sqrt(2.0) * interp(t200, 1500.0 + 400.0 * f * c) for f in FORWARD_FACTOR)

    lo, hi = 0.0, 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if force(mid) < x else (lo, mid)
    c = 0.5 * (lo + hi)
    return [int(round(1500.0 + d * 400.0 * f * c)) for f, d in zip(FORWARD_FACTOR, MOT_DIRECTION)]


def motor_params():
    p = {"FRAME_CONFIG": 2.0}
    for n in range(1, 9):
        p[f"MOT_{n}_DIRECTION"] = float(MOT_DIRECTION[n - 1])
        p[f"SERVO{n}_FUNCTION"] = float(32 + n)
        p[f"SERVO{n}_REVERSED"] = 0.0
    return p


def power_w(u, hotel_w, coefficient):
    return hotel_w + coefficient * u**3


def parse_waypoints(text):
    """'450,0;450,300' -> [(450.0, 0.0), (450.0, 300.0)] (north, east in metres)."""
    return [tuple(float(x) for x in p.split(",")) for p in text.split(";") if p]


class Vehicle:
    def __init__(self, a):
        self.a = a
        address = f"udpout:127.0.0.1:{a.port}" if a.udp else f"tcpin:127.0.0.1:{a.port}"
        self.conn = mavutil.mavlink_connection(
            address, source_system=1, source_component=1, dialect="ardupilotmega")
        self.mav = self.conn.mav
        # The DVL extension's own component (197) on the vehicle's system.
        self.dvl_mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=197)
        self.tlog = open(a.tlog, "wb") if a.tlog else None
        self.t = 0.0          # vehicle time since launch (s)
        self.boot_t = 0.0     # when it last booted (vehicle time)
        self.n = self.e = 0.0
        self.g = a.speed      # the ground speed it holds (m/s)
        self.consumed_j = 0.0
        self.consumed_mah = 0.0
        self.mode = 3         # AUTO
        self.seq = 1
        self.mission = [(0.0, 0.0)] + parse_waypoints(a.waypoints)
        self.guided_target = None
        self.streaming = not a.stream_on_request
        if a.servo:
            self.t200, self.damping = t200_at_16v(), surge_damping()
        self.done = False
        self.record = {"commands": [], "statustext": [], "named": {}, "mission_requests": 0, "stream_requests": 0,
                       "item_requests": 0, "set_mode": [], "position_targets": [],
                       "current_ned_mps": [a.current_n, a.current_e], "mission": self.mission,
                       "speeds": []}

    # Logging and sending.
    def log(self, buf):
        if self.tlog:
            self.tlog.write(struct.pack(">Q", T0_US + int(round(self.t * 1e6))) + buf)

    def send(self, msg):
        buf = msg.pack(self.mav)
        self.log(buf)
        self.conn.write(buf)
        self.mav.seq = (self.mav.seq + 1) % 256

    def cut(self):
        a = self.a
        return a.cut_at is not None and a.cut_at <= self.t < a.cut_at + a.cut_for

    def boot_ms(self):
        return int(round((self.t - self.boot_t) * 1000.0))

    def item(self, seq):
        n, e = self.mission[seq]
        return mavlink.MAVLink_mission_item_int_message(
            255, 191, seq, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, mavlink.MAV_CMD_NAV_WAYPOINT,
            1 if seq == self.seq else 0, 1, 0.0, 0.0, 0.0, 0.0,
            int(round((LAT0 + n / MLAT) * 1e7)), int(round((LON0 + e / MLON) * 1e7)),
            -self.a.depth, 0)

    def ack(self, command, result=mavlink.MAV_RESULT_ACCEPTED):
        self.send(mavlink.MAVLink_command_ack_message(command, result))

    # What comes in.
    def handle(self, m):
        self.log(m.get_msgbuf())
        kind = m.get_type()
        if kind == "MISSION_REQUEST_LIST":
            self.record["mission_requests"] += 1
            self.send(mavlink.MAVLink_mission_count_message(255, 191, len(self.mission), 0))
        elif kind in ("MISSION_REQUEST_INT", "MISSION_REQUEST"):
            self.record["item_requests"] += 1
            if m.seq < len(self.mission):
                self.send(self.item(m.seq))
        elif kind == "COMMAND_LONG":
            self.record["commands"].append(
                {"t_s": self.t, "command": m.command, "params": [m.param1, m.param2, m.param3,
                                                                  m.param4], "confirmation": m.confirmation})
            if m.command == mavlink.MAV_CMD_DO_CHANGE_SPEED:
                if self.a.drop_acks > 0:
                    self.a.drop_acks -= 1   # the ACK lost: the governor must send it again
                    self.g = min(max(m.param2, 0.1), 2.0)
                    return
                self.g = min(max(m.param2, 0.1), 2.0)
                self.record["speeds"].append({"t_s": self.t, "speed_mps": self.g,
                                              "speed_type": m.param1,
                                              "position_ned_m": [self.n, self.e], "seq": self.seq})
                self.ack(m.command)
            elif m.command == mavlink.MAV_CMD_SET_MESSAGE_INTERVAL:
                self.record["stream_requests"] += 1
                self.streaming = True
                self.ack(m.command)
            elif m.command == mavlink.MAV_CMD_DO_SET_MODE:
                self.mode = int(m.param2)
                self.record["set_mode"].append({"t_s": self.t, "mode": self.mode})
                self.ack(m.command)
            else:
                self.ack(m.command, mavlink.MAV_RESULT_UNSUPPORTED)
        elif kind == "PARAM_REQUEST_READ" and self.a.servo:
            name = m.param_id if isinstance(m.param_id, str) else m.param_id.decode()
            name = name.rstrip("\x00")
            self.record["param_requests"] = self.record.get("param_requests", 0) + 1
            params = motor_params()
            if name in params:
                names = sorted(params)
                self.send(mavlink.MAVLink_param_value_message(
                    name.encode(), params[name], mavlink.MAV_PARAM_TYPE_REAL32, len(names),
                    names.index(name)))
        elif kind == "REQUEST_DATA_STREAM":
            self.record["stream_requests"] += 1
            self.streaming = True
        elif kind == "SET_POSITION_TARGET_GLOBAL_INT":
            n = (m.lat_int * 1e-7 - LAT0) * MLAT
            e = (m.lon_int * 1e-7 - LON0) * MLON
            self.guided_target = (n, e)
            self.record["position_targets"].append({"t_s": self.t, "ned_m": [n, e], "alt": m.alt})
        elif kind == "STATUSTEXT":
            text = m.text if isinstance(m.text, str) else m.text.decode(errors="replace")
            self.record["statustext"].append({"t_s": self.t, "severity": m.severity, "text": text})
        elif kind == "NAMED_VALUE_FLOAT":
            name = m.name if isinstance(m.name, str) else m.name.decode(errors="replace")
            self.record["named"].setdefault(name.rstrip("\x00"), []).append([self.t, m.value])

    # Motion.
    def armed(self):
        return self.t >= self.a.rest_before

    def step(self):
        a = self.a
        if not self.armed():
            return 0.0, 0.0, 0.0, 0.0
        target = None
        if self.mode == 4 and self.guided_target is not None:
            target = self.guided_target
        elif self.mode == 3 and self.seq < len(self.mission):
            target = self.mission[self.seq]
        cn, ce = a.current_n, a.current_e
        if a.reverse_at is not None and self.t >= a.reverse_at:
            cn, ce = -cn, -ce
        u = 0.0
        wn = we = 0.0
        yaw = 0.0
        if target is not None:
            dn, de = target[0] - self.n, target[1] - self.e
            dist = math.hypot(dn, de)
            if dist < 2.0:
                if self.mode == 3:
                    self.seq += 1
                    if self.seq >= len(self.mission):
                        self.done = True
                else:
                    self.done = True
                return 0.0, 0.0, 0.0, 0.0
            dn, de = dn / dist, de / dist
            # Hold g over the ground along the leg: the water velocity is what is left after
            # the current (crabbing across it).
            wn, we = self.g * dn - cn, self.g * de - ce
            u = math.hypot(wn, we)
            yaw = math.atan2(we, wn)
        vn, ve = (wn + cn, we + ce) if target is not None else (0.0, 0.0)
        return u, vn, ve, yaw

    def telemetry(self, k, u, vn, ve, yaw):
        p = power_w(u, self.a.hotel_w, self.a.coefficient)
        i_a = p / VOLTAGE
        ms = self.boot_ms()
        if k % 2 == 0:
            base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
            if self.armed():
                base |= mavlink.MAV_MODE_FLAG_SAFETY_ARMED
            self.send(mavlink.MAVLink_heartbeat_message(
                mavlink.MAV_TYPE_SUBMARINE, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, base, self.mode,
                mavlink.MAV_STATE_ACTIVE, 3))
        if not self.streaming:
            return p, i_a
        self.send(mavlink.MAVLink_sys_status_message(
            0, 0, 0, 500, int(round(VOLTAGE * 1000)), int(round(i_a * 100)), -1, 0, 0, 0, 0, 0, 0))
        self.send(mavlink.MAVLink_battery_status_message(
            0, mavlink.MAV_BATTERY_FUNCTION_ALL, mavlink.MAV_BATTERY_TYPE_LION, 2000,
            [int(round(VOLTAGE * 1000))] + [65535] * 9, int(round(i_a * 100)),
            int(self.consumed_mah), int(self.consumed_j / 100.0), -1))
        bn, be = (float(x) for x in self.a.nav_velocity_bias.split(","))
        self.send(mavlink.MAVLink_global_position_int_message(
            ms, int(round((LAT0 + self.n / MLAT) * 1e7)), int(round((LON0 + self.e / MLON) * 1e7)),
            -int(self.a.depth * 1000), -int(self.a.depth * 1000), int(round((vn + bn) * 100)),
            int(round((ve + be) * 100)), 0, int(round((math.degrees(yaw) % 360.0) * 100))))
        if self.a.dvl:
            # Body frame: forward along the heading, right; the change over one step.
            fwd = vn * math.cos(yaw) + ve * math.sin(yaw)
            right = -vn * math.sin(yaw) + ve * math.cos(yaw)
            buf = mavlink.MAVLink_vision_position_delta_message(
                int(self.t * 1e6), int(DT_S * 1e6), [0.0, 0.0, 0.0],
                [fwd * DT_S, right * DT_S, 0.0], 100.0).pack(self.dvl_mav)
            self.log(buf)
            self.conn.write(buf)
            self.dvl_mav.seq = (self.dvl_mav.seq + 1) % 256
        self.send(mavlink.MAVLink_attitude_message(ms, 0.0, 0.0, yaw, 0.0, 0.0, 0.0))
        self.send(mavlink.MAVLink_vfr_hud_message(
            0.0, math.hypot(vn, ve), int(round(math.degrees(yaw) % 360.0)), int(round(50 * u)),
            -self.a.depth, 0.0))
        self.send(mavlink.MAVLink_mission_current_message(min(self.seq, len(self.mission) - 1)))
        if self.a.servo:
            pulses = servo_pulses(u, self.t200, self.damping) if self.armed() else [1500] * 8
            self.send(mavlink.MAVLink_servo_output_raw_message(int(self.t * 1e6) % 2**32, 0, *pulses))
        return p, i_a

    def run(self):
        a = self.a
        # Wait for the governor to connect (pymavlink's tcpin accepts in recv).
        deadline = time.time() + 30.0
        while not self.a.udp and self.conn.port is None:
            self.conn.recv_match(blocking=False)
            if time.time() > deadline:
                raise SystemExit("nobody connected")
            time.sleep(0.01)
        k = 0
        wall0 = time.time()
        end_t = None
        while self.t < a.max_time:
            if a.reboot_at is not None and self.t >= a.reboot_at and self.boot_t < a.reboot_at:
                self.boot_t = self.t
                self.consumed_j = self.consumed_mah = 0.0
                self.g = a.speed
                self.record["reboot_t_s"] = self.t
            if a.change_mission_at is not None and self.t >= a.change_mission_at and \
                    "mission_changed_t_s" not in self.record:
                self.mission = [(0.0, 0.0)] + parse_waypoints(a.new_waypoints)
                self.record["mission_changed_t_s"] = self.t
                self.record["new_mission"] = self.mission
            cut = self.cut()
            # What came in (nothing while the link is cut).
            while True:
                m = self.conn.recv_match(blocking=False)
                if m is None:
                    break
                if not cut and m.get_type() != "BAD_DATA":
                    self.handle(m)
            u, vn, ve, yaw = self.step()
            if not cut:
                p, i_a = self.telemetry(k, u, vn, ve, yaw)
            else:
                p = power_w(u, a.hotel_w, a.coefficient)
                i_a = p / VOLTAGE
            self.t += DT_S
            self.n += vn * DT_S
            self.e += ve * DT_S
            self.consumed_j += p * DT_S
            self.consumed_mah += i_a * DT_S / 3.6
            k += 1
            if self.done and end_t is None:
                end_t = self.t
                self.record["done_t_s"] = self.t
            if end_t is not None and self.t >= end_t + a.rest_after:
                break
            lag = wall0 + self.t / a.speedup - time.time()
            if lag > 0:
                time.sleep(lag)
        self.record.update({"end_t_s": self.t, "position_ned_m": [self.n, self.e],
                            "consumed_j": self.consumed_j, "done": self.done, "mode": self.mode})
        if self.tlog:
            self.tlog.close()
        self.conn.close()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--tlog")
    ap.add_argument("--waypoints", default="450,0;450,300")
    ap.add_argument("--depth", type=float, default=5.0)
    ap.add_argument("--current-n", type=float, default=0.10)
    ap.add_argument("--current-e", type=float, default=-0.05)
    ap.add_argument("--reverse-at", type=float)
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--hotel-w", type=float, default=20.0)
    ap.add_argument("--coefficient", type=float, default=24.0)
    ap.add_argument("--speedup", type=float, default=20.0)
    ap.add_argument("--max-time", type=float, default=3000.0)
    ap.add_argument("--rest-after", type=float, default=10.0)
    ap.add_argument("--rest-before", type=float, default=0.0)
    ap.add_argument("--dvl", action="store_true")
    ap.add_argument("--stream-on-request", action="store_true")
    ap.add_argument("--servo", action="store_true")
    ap.add_argument("--nav-velocity-bias", default="0,0")
    ap.add_argument("--cut-at", type=float)
    ap.add_argument("--cut-for", type=float, default=30.0)
    ap.add_argument("--reboot-at", type=float)
    ap.add_argument("--change-mission-at", type=float)
    ap.add_argument("--new-waypoints", default="450,0;0,300")
    ap.add_argument("--drop-acks", type=int, default=0)
    ap.add_argument("--udp", action="store_true")
    a = ap.parse_args()
    v = Vehicle(a)
    print("listening", flush=True)
    try:
        v.run()
    finally:
        with open(a.out, "w") as f:
            json.dump(v.record, f, indent=1)


if __name__ == "__main__":
    main()
