"""Exact values for the tests of crates/auv-core/src/elementary.rs.

    pip install mpmath
    python3 crates/auv-core/tests/data/elementary_reference.py \
        crates/auv-core/tests/data/elementary_reference.csv

Each value is computed by mpmath at 60 significant digits and rounded once to the nearest
double. One row per argument: the function, the argument's bits, the result's bits (for
sin_cos the sine's, then the cosine's), in hexadecimal, so that nothing is lost to decimal
printing. The arguments are reproducible (a fixed seed): random ones over each function's
interval, the doubles next to multiples of pi/4 (the zeros of the sine and cosine, where a
reduction's error shows, and the branch at pi/4) and of ln2/64 (the exponential's table
joints), tiny ones and signed zeros.
"""
import math
import random
import struct
import sys

import mpmath as mp

mp.mp.dps = 60


def bits(x):
    return "%016x" % struct.unpack("<Q", struct.pack("<d", float(x)))[0]


def neighbours(f, n=2):
    """f and the n doubles on either side of it."""
    out, up, down = [f], f, f
    for _ in range(n):
        up, down = math.nextafter(up, math.inf), math.nextafter(down, -math.inf)
        out += [up, down]
    return out


rng = random.Random(20261217)
rows = []

xs = [rng.uniform(-4, 4) for _ in range(700)]
xs += [rng.uniform(-1e5, 1e5) for _ in range(700)]
xs += [10 ** rng.uniform(-300, -1) * rng.choice((-1, 1)) for _ in range(200)]
for k in list(range(-40, 41)) + [rng.randrange(-120000, 120000) for _ in range(150)]:
    f = float(k * mp.pi / 4)
    if abs(f) <= 1e5:
        xs += neighbours(f)
xs += [0.0, -0.0, 1e5, -1e5, 99999.99999999999]
for x in xs:
    rows.append(("sin_cos", bits(x), bits(mp.sin(mp.mpf(x))) + "," + bits(mp.cos(mp.mpf(x)))))

ys = [rng.uniform(-700, 700) for _ in range(700)] + [rng.uniform(-12, 0) for _ in range(500)]
ys += [rng.uniform(-1e-3, 1e-3) for _ in range(200)] + [0.0, -0.0, 700.0, -700.0, 1e-300]
ys += [float(k * mp.log(2) / 64) for k in range(-200, 200)]
for y in ys:
    rows.append(("exp", bits(y), bits(mp.exp(mp.mpf(y)))))

ts = [rng.uniform(-0.25, 0.25) for _ in range(700)] + [10 ** rng.uniform(-300, -1) for _ in range(200)]
ts += [0.25, -0.25, 0.0, -0.0]
for t in ts:
    rows.append(("atan", bits(t), bits(mp.atan(mp.mpf(t)))))

with open(sys.argv[1], "w") as f:
    f.write("# function,argument bits,result bits (sin_cos: sine,cosine): mpmath at 60 digits,\n")
    f.write("# rounded once to the nearest double; written by elementary_reference.py\n")
    for r in rows:
        f.write(",".join(r) + "\n")
