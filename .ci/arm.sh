#!/usr/bin/env bash
# 64-bit ARM Linux, as on the Raspberry Pi that BlueOS runs on: the binary cross-built for
# aarch64-unknown-linux-gnu (Debian's aarch64 gcc as the linker; every dependency is Rust, no C
# library to cross-build), then run under qemu-user on an example plan, a governed replay of
# the MAVLink fixture, its log analysis, a torpedo's open-loop run and its closed-loop mission:
# the outputs must be byte for byte those of the x86-64 build; and, live, the aarch64 governor
# against the pymavlink vehicle.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never

# What the check needs comes from rustup and Debian; a machine that cannot fetch them says so
# loudly and skips (the check is of the code, not of the machine's network).
skip() {
  echo "SKIPPED: $1: the aarch64 build is not checked on this machine" >&2
  # In CI a check not made is a failure, not a pass.
  if [ "${CI:-}" = true ]; then exit 1; fi
  exit 0
}
if ! rustup target list --installed | grep -qx aarch64-unknown-linux-gnu; then
  echo "-- adding the aarch64-unknown-linux-gnu standard library"
  rustup target add aarch64-unknown-linux-gnu || skip "rustup cannot fetch the aarch64 standard library"
fi
if ! command -v aarch64-linux-gnu-gcc > /dev/null 2>&1 || ! command -v qemu-aarch64 > /dev/null 2>&1; then
  echo "-- installing Debian's aarch64 gcc and qemu-user"
  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
      gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user > /dev/null; } ||
    skip "Debian's aarch64 gcc or qemu-user cannot be installed"
fi

export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
# No debug information: the check is that it builds and runs, not a binary to debug.
CARGO_PROFILE_RELEASE_DEBUG=false cargo build --release -q --target aarch64-unknown-linux-gnu \
  -p auv-energy --bin auv-energy
arm=target/aarch64-unknown-linux-gnu/release/auv-energy
x86=target/release/auv-energy
file "$arm" | grep -q "ARM aarch64"

cmp_run() {
  local a b
  a=$(qemu-aarch64 -L /usr/aarch64-linux-gnu "$arm" "$@")
  b=$("$x86" "$@")
  if [ "$a" != "$b" ]; then
    echo "aarch64 and x86-64 outputs differ: auv-energy $*" >&2
    diff <(echo "$a") <(echo "$b") | head -20 >&2
    exit 1
  fi
  echo "-- same bytes on aarch64: auv-energy $*"
}
cmp_run plan examples/bluerov2-reversing-optimal.toml --json
cmp_run govern --scenario examples/mavlink/bluerov2-reversing.toml \
  --replay tests/fixtures/scripted_sub.tlog --json
cmp_run log tests/fixtures/scripted_sub.tlog --json
# The torpedo's derivative takes its sines, cosines, exponential and arctangent from the
# platform's libm (glibc on both here, whose results agreed to the bit on these runs; another
# libm may differ in the last bits). With the `elementary` feature they are the crate's own
# arithmetic, the same bits by construction: checked below as well.
cmp_run open-loop --vehicle remus100 --rudder-deg 5 --stern-deg -3 --rpm 1200 \
  --actuators0 0,0,1200 --eta0 0,0,10,0,0,0 --nu0 1.5,0,0,0,0,0 --current 0.3,0.2,0 \
  --duration 60
# and a whole closed-loop torpedo mission (half a minute under qemu): the same files.
rm -rf target/arm-sim target/x86-sim
qemu-aarch64 -L /usr/aarch64-linux-gnu "$arm" simulate examples/remus100-lawnmower-tidal.toml \
  --out target/arm-sim > /dev/null
"$x86" simulate examples/remus100-lawnmower-tidal.toml --out target/x86-sim > /dev/null
diff -r target/arm-sim target/x86-sim > /dev/null ||
  { echo "aarch64 and x86-64 outputs differ: simulate examples/remus100-lawnmower-tidal.toml" >&2; exit 1; }
echo "-- same files on aarch64: auv-energy simulate examples/remus100-lawnmower-tidal.toml"

# With `--features elementary` (the torpedo's own elementary functions, its derivative
# compiled for AVX where the x86-64 has it): the same bytes by construction, whatever libm.
# Built in the same target directory (only the four workspace crates compile again), the two
# binaries copied aside, and the default x86-64 binary built back for what follows.
mkdir -p target/elementary
CARGO_PROFILE_RELEASE_DEBUG=false cargo build --release -q --target aarch64-unknown-linux-gnu \
  -p auv-energy --bin auv-energy --features elementary
cp target/aarch64-unknown-linux-gnu/release/auv-energy target/elementary/auv-energy-aarch64
cargo build --release -q -p auv-energy --bin auv-energy --features elementary
cp target/release/auv-energy target/elementary/auv-energy-x86_64
cargo build --release -q -p auv-energy --bin auv-energy
CARGO_PROFILE_RELEASE_DEBUG=false cargo build --release -q --target aarch64-unknown-linux-gnu \
  -p auv-energy --bin auv-energy
arm=target/elementary/auv-energy-aarch64
x86=target/elementary/auv-energy-x86_64
cmp_run open-loop --vehicle remus100 --rudder-deg 5 --stern-deg -3 --rpm 1200 \
  --actuators0 0,0,1200 --eta0 0,0,10,0,0,0 --nu0 1.5,0,0,0,0,0 --current 0.3,0.2,0 \
  --duration 60
arm=target/aarch64-unknown-linux-gnu/release/auv-energy
x86=target/release/auv-energy

# Live: the aarch64 governor under qemu against pymavlink's scripted vehicle (the venv that
# .ci/python.sh made): the mission downloaded, the current estimated, the planner's speeds
# commanded.
venv=target/ci-venv
if [ -x "$venv/bin/python" ] && "$venv/bin/python" -c "import pymavlink" 2> /dev/null; then
  wrapper="$PWD/target/auv-energy-aarch64"
  printf '#!/bin/sh\nexec qemu-aarch64 -L /usr/aarch64-linux-gnu "%s" "$@"\n' "$PWD/$arm" > "$wrapper"
  chmod +x "$wrapper"
  AUV_ENERGY_BIN="$wrapper" "$venv/bin/python" -m pytest -q tests/mavlink \
    -k "downloaded or commanded_speeds"
fi
