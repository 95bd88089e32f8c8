#!/usr/bin/env python3
"""Correctly rounded `tanh` values for the accuracy test of `sbfc::math::tanh`, and the fit of
its polynomial.

Usage (from the repository root; needs `pip install mpmath`, which CI does not, so the output
is committed):

    python3 scripts/tanh_fixtures.py          # writes fixtures/tanh/mpmath.txt
    python3 scripts/tanh_fixtures.py --fit    # prints the coefficients of P and the fit's error

Each line of the fixture is `x tanh(x)`, both as the 16 hex digits of the IEEE double's bits;
`tanh(x)` is computed with 100 significant digits and rounded to the nearest double. The
arguments (seeded, both signs): log-uniform over 1e-9 ... 30, uniform over 0 ... 2 and
0 ... 20 (friction's `q̇ / 0.01` of a moving joint), and the 200 doubles on either side of
each branch point of the implementation (1 and 19.1).
"""

import random
import struct
import sys
from pathlib import Path

import mpmath as mp
from mpmath.libmp import to_float

mp.mp.dps = 100
OUT = Path(__file__).resolve().parent.parent / "fixtures" / "tanh" / "mpmath.txt"


def bits(v: float) -> str:
    return struct.pack(">d", v).hex()


def from_bits(b: int) -> float:
    return struct.unpack(">d", b.to_bytes(8, "big"))[0]


def nearest(v: mp.mpf) -> float:
    return to_float(v._mpf_, rnd="n")


def fit() -> None:
    """P(z) ≈ (tanh(√z)/√z − 1)/z on [0, 1], degree 15, highest coefficient last."""
    mp.mp.dps = 60

    def g(z):
        if z == 0:
            return mp.mpf(-1) / 3
        a = mp.sqrt(z)
        return (mp.tanh(a) / a - 1) / z

    poly, err = mp.chebyfit(g, [0, 1], 16, error=True)
    for i, c in enumerate(reversed(poly)):
        print(f"    {float(c)!r}, // z^{i}")
    print(f"fit error {mp.nstr(err, 3)}")


def arguments() -> list[float]:
    rng = random.Random(20261217)
    xs = [10 ** rng.uniform(-9, mp.log10(30)) for _ in range(2400)]
    xs += [rng.uniform(0, 2) for _ in range(1200)]
    xs += [rng.uniform(0, 20) for _ in range(1600)]
    for point in (1.0, 19.1):
        b = struct.unpack(">q", struct.pack(">d", point))[0]
        xs += [from_bits(b + d) for d in range(-200, 200)]
    return [x if rng.random() < 0.5 else -x for x in xs]


def main() -> None:
    if "--fit" in sys.argv:
        fit()
        return
    lines = [f"{bits(x)} {bits(nearest(mp.tanh(mp.mpf(x))))}" for x in arguments()]
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("\n".join(lines) + "\n")
    print(f"wrote {len(lines)} values to {OUT}")


if __name__ == "__main__":
    main()
