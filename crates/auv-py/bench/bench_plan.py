"""What a `plan` call from Python costs over the same plan in Rust.

    python crates/auv-py/bench/bench_plan.py [--repeat 200] [--rounds 10]

For each scenario: the mean time of `auv_energy.plan(sc)` (the Rust plan, its JSON, the
Python objects), and of the planner alone in Rust (`_core.time_plan`: the same plan, no
JSON, no Python), measured in alternating rounds, the best round of each kept (this
machine's timings drift between runs); the overhead is their difference, and its share of
the Rust time.
"""

import argparse
import pathlib
import time

import auv_energy as ae
from auv_energy import _core

REPO = pathlib.Path(__file__).resolve().parents[3]
SCENARIOS = ["case-study-reversing.toml", "tidal-out-and-back.toml", "monterey-grid.toml"]


def python_call(sc, n):
    t0 = time.perf_counter()
    for _ in range(n):
        ae.plan(sc)
    return (time.perf_counter() - t0) / n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=10)
    a = ap.parse_args()
    print(f"{'scenario':<28} {'rust_ms':>9} {'python_ms':>10} {'overhead_us':>12} {'share':>7}")
    for name in SCENARIOS:
        sc = ae.Scenario.from_toml(REPO / "examples" / name)
        ae.plan(sc)  # warm
        rust, py = float("inf"), float("inf")
        for _ in range(a.rounds):
            rust = min(rust, _core.time_plan(sc._core, a.repeat))
            py = min(py, python_call(sc, a.repeat))
        print(
            f"{name:<28} {rust * 1e3:>9.3f} {py * 1e3:>10.3f} {(py - rust) * 1e6:>12.0f} "
            f"{100 * (py / rust - 1):>6.1f}%"
        )


if __name__ == "__main__":
    main()
