#!/usr/bin/env python3
"""Runs every shell example of the README and docs/ as a new user would type it.

Each ```sh block of README.md and docs/*.md is run from the repository's root, in order, by
`bash -euo pipefail`, with `auv-energy` on the PATH the way the README puts it there (its
`cargo install --path crates/auv-energy --locked` block, run here with CARGO_INSTALL_ROOT in
target/, so the machine's ~/.cargo/bin is left alone). A block whose fence follows a line
`<!-- ci: REASON -->` is not run here and is listed with its reason: one that another step of
.ci/run runs already (the test suite, the Python package, the aarch64 build, Slurm), which the
reason names. A block that fails, or runs longer than 10 minutes, fails the run.

    python3 .ci/doc_examples.py [FILE.md ...]
"""
import glob
import os
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FENCE = re.compile(r"^```(sh|bash)\n(.*?)^```", re.S | re.M)
MARK = re.compile(r"<!-- ci: (.*?) -->\s*$")


def blocks(path):
    text = open(path, encoding="utf-8").read()
    for m in FENCE.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        before = text[: m.start()].rstrip("\n").rsplit("\n", 1)[-1]
        mark = MARK.search(before)
        yield line, m.group(2), mark.group(1) if mark else None


def main():
    files = sys.argv[1:] or ["README.md"] + sorted(glob.glob("docs/*.md"))
    os.chdir(ROOT)
    install = os.path.join(ROOT, "target", "doc-install")
    env = dict(os.environ, CARGO_INSTALL_ROOT=install)
    env["PATH"] = os.path.join(install, "bin") + os.pathsep + env["PATH"]
    os.makedirs("target", exist_ok=True)
    ran, elsewhere, failed = 0, [], 0
    for f in files:
        for line, code, mark in blocks(f):
            where = f"{f}:{line}"
            if mark:
                elsewhere.append((where, mark))
                continue
            t0 = time.monotonic()
            # `wait`: what a block starts in the background ends with it.
            script = "set -euo pipefail\n" + code + "\nwait\n"
            try:
                p = subprocess.run(["bash", "-c", script], env=env, capture_output=True,
                                   text=True, timeout=600)
                ok, out = p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
            except subprocess.TimeoutExpired as e:
                ok, out = False, f"still running after 600 s\n{e.stderr or ''}"
            dt = time.monotonic() - t0
            ran += 1
            print(f"{'ok  ' if ok else 'FAIL'} {where} ({dt:.1f} s)", flush=True)
            if not ok:
                failed += 1
                print(code + "\n--- its output:\n" + out, flush=True)
    for where, why in elsewhere:
        print(f"not run here: {where}: {why}")
    print(f"doc examples: {ran - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
