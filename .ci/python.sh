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
