#!/usr/bin/env bash
# The REMUS 100 derivative against the BlueROV2's derivative as it was when the torpedo work
# was asked for (commit 21b700d: its plant kept no sines and cosines and multiplied the full
# M^-1), both on this machine, run alternately (this README's "at least as fast as the
# BlueROV2's today").
#
#   crates/auv-energy/benches/yardstick.sh [ROUNDS]
#
# Builds 21b700d's `dynamics` benchmark in a temporary git worktree, with 10 000 calls per
# sample as today's benchmark has (its own 100-call samples are what put the timer's overhead
# into the 89 ns its README printed), and today's; runs both ROUNDS times (default 6) one after
# the other and prints, per benchmark, the fastest sample and the median of the medians. Today's
# `derivative` is the same measurement as 21b700d's (a derivative from scratch, the attitude's
# sines and cosines computed); `derivative_kept_attitude` is the ROV's first RK4 stage, which
# finds them kept from the step before and takes no trigonometry. Not
# part of CI (a few minutes of building, and timings on a shared runner mean little).
set -euo pipefail
rounds=${1:-6}
root=$(git rev-parse --show-toplevel)
cd "$root"
old=21b700d
work=$(mktemp -d)
trap 'git -C "$root" worktree remove --force "$work/old" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
git worktree add --detach "$work/old" "$old" >/dev/null
python3 - "$work/old/crates/auv-energy/benches/dynamics.rs" <<'PY'
import sys
p = sys.argv[1]
s = open(p).read()
s = s.replace("#[divan::bench]\nfn derivative(", "#[divan::bench(sample_size = 10_000)]\nfn derivative(")
open(p, "w").write(s)
PY
bench_bin() { # DIR: build the dynamics bench there, print its executable's absolute path
    local exe
    exe=$(cd "$1" && cargo bench -p auv-energy --bench dynamics --no-run 2>&1 |
        sed -n 's/.*Executable benches\/dynamics.rs (\(.*\))/\1/p' | tail -1)
    case $exe in
    /*) echo "$exe" ;;
    *) echo "$1/$exe" ;;
    esac
}
old_bin=$(bench_bin "$work/old")
new_bin=$(bench_bin "$root")
for _ in $(seq "$rounds"); do
    for which in "$old" today; do
        bin=$new_bin
        [ "$which" = "$old" ] && bin=$old_bin
        "$bin" --bench 2>&1 | grep derivative | sed 's/[├╰─]//g' |
            awk -F'│' -v w="$which" '{split($1, a, " "); print w, a[1], a[2] + 0, $3 + 0}'
    done
done | python3 -c '
import collections, statistics, sys
d = collections.defaultdict(lambda: ([], []))
for line in sys.stdin:
    w, name, fastest, median = line.split()
    d[(w, name)][0].append(float(fastest))
    d[(w, name)][1].append(float(median))
for (w, name), (f, m) in sorted(d.items()):
    print(f"{w:8} {name:28} fastest {min(f):7.2f} ns   median of medians {statistics.median(m):7.2f} ns")
'
