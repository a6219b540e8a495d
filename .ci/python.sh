#!/usr/bin/env bash
# The Python package in a fresh virtual environment: built from the source tree with pip (the
# README's set-up command), its pytest suite (against the CLI built by the tests), its
# docstring examples, the benchmark of a call's overhead, and the example script.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/ci-venv
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/pip" install -q --upgrade pip
"$venv/bin/pip" install -q "./crates/auv-py[test]" mypy
# The package type-checks strictly (its annotations and the extension module's stubs).
"$venv/bin/mypy" --strict --ignore-missing-imports crates/auv-py/python/auv_energy
export AUV_ENERGY_BIN="$PWD/target/release/auv-energy"
"$venv/bin/python" -m pytest -q crates/auv-py/tests
(cd target && "../$venv/bin/python" -m pytest -q --doctest-modules --pyargs auv_energy)
"$venv/bin/python" crates/auv-py/bench/bench_plan.py --repeat 5 --rounds 2
"$venv/bin/python" examples/python/plan_from_xarray.py target/ci-python-example > /dev/null
# MAVLink against its reference implementation: pymavlink writes the scripted vehicle's
# telemetry log again, byte for byte the fixture `auv-energy log` is tested on, and reads it
# back with the same messages.
"$venv/bin/pip" install -q pymavlink
"$venv/bin/python" tests/fixtures/make_tlog.py target/ci-scripted_sub.tlog > /dev/null
cmp target/ci-scripted_sub.tlog tests/fixtures/scripted_sub.tlog
"$venv/bin/python" - <<'PY'
from pymavlink import mavutil
m = mavutil.mavlink_connection("tests/fixtures/scripted_sub.tlog")
n = 0
while m.recv_match() is not None:
    n += 1
out = __import__("subprocess").run(
    ["target/release/auv-energy", "log", "tests/fixtures/scripted_sub.tlog", "--json"],
    check=True, capture_output=True, text=True).stdout
import json
j = json.loads(out)
assert j["packets"] == n and j["bad_crc"] == 0, (j["packets"], n)
print(f"pymavlink and auv-energy log read the same {n} packets")
PY
# The governor live against pymavlink's scripted vehicle (TCP and UDP): the mission protocol,
# the current, the commanded speeds, the reserve, lost ACKs and links, reboots, a changed
# mission, and the recorded log read back.
"$venv/bin/python" -m pytest -q tests/mavlink
# The governor against ArduSub itself (SITL, ../shared/sitl beside the clone): the mission
# read, each command acknowledged and flown, --duration from the first sample. Required here
# (CI=true makes its absence a failure, not a skip).
"$venv/bin/python" -m pytest -q -rs tests/sitl
