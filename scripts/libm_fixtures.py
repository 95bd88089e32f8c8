#!/usr/bin/env python3
"""Correctly rounded values for the accuracy tests of sbfc's own `tanh`, `exp`, `expm1`
and `ln` (`crates/sbfc/src/math/`), and the fit of `tanh`'s polynomial.

Usage (from the repository root; needs `pip install mpmath`, which CI does not, so the outputs
are committed):

    python3 scripts/libm_fixtures.py          # writes fixtures/libm/{tanh,exp,expm1,ln}.txt
    python3 scripts/libm_fixtures.py --fit    # prints the coefficients of tanh's P and the error

Each line of a fixture is `x f(x)`, both as the 16 hex digits of the IEEE double's bits; `f(x)`
is computed with 100 significant digits and rounded to the nearest double. The arguments are
seeded and of both signs:
- tanh: log-uniform over 1e-9 ... 30, uniform over 0 ... 2 and 0 ... 20 (friction's `q̇ / 0.01`
  of a moving joint), and the 200 doubles on either side of each branch point (1 and 19.1);
- exp: uniform over -745 ... 709.7 (the whole range with normal and subnormal results),
  -2 ... 2 and -60 ... 0 (faults, the exact adaptation), and the ends of the range;
- expm1: log-uniform magnitudes 1e-12 ... 700, uniform over -45 ... 1 and near ±ln 2 / 2,
  ±3 ln 2 / 2 (where the reduction's integer changes);
- ln: log-uniform over 1e-300 ... 1e300, uniform over 0 ... 1 (Box–Muller's u1), 1 ± 1e-3,
  0.5 ... 2, and subnormals.
"""

import math
import random
import struct
import sys
from pathlib import Path

import mpmath as mp
from mpmath.libmp import to_float

mp.mp.dps = 100
OUT = Path(__file__).resolve().parent.parent / "fixtures" / "libm"


def bits(v: float) -> str:
    return struct.pack(">d", v).hex()


def from_bits(b: int) -> float:
    return struct.unpack(">d", b.to_bytes(8, "big"))[0]


def neighbours(point: float, count: int) -> list[float]:
    b = struct.unpack(">Q", struct.pack(">d", point))[0]
    return [from_bits(b + d) for d in range(-count, count)]


def nearest(v: mp.mpf) -> float:
    return to_float(v._mpf_, rnd="n")


def fit() -> None:
    """tanh's P(z) ≈ (tanh(√z)/√z − 1)/z on [0, 1], degree 15, highest coefficient last."""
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


def signed(rng: random.Random, xs: list[float]) -> list[float]:
    return [x if rng.random() < 0.5 else -x for x in xs]


def tanh_arguments(rng: random.Random) -> list[float]:
    xs = [10 ** rng.uniform(-9, math.log10(30)) for _ in range(2400)]
    xs += [rng.uniform(0, 2) for _ in range(1200)]
    xs += [rng.uniform(0, 20) for _ in range(1600)]
    for point in (1.0, 19.1):
        xs += neighbours(point, 200)
    return signed(rng, xs)


def exp_arguments(rng: random.Random) -> list[float]:
    xs = [rng.uniform(-745.0, 709.7) for _ in range(3000)]
    xs += [rng.uniform(-2.0, 2.0) for _ in range(1500)]
    xs += [rng.uniform(-60.0, 0.0) for _ in range(1300)]
    xs += neighbours(709.78, 100) + neighbours(-708.39, 50) + neighbours(-745.13, 50)
    return xs


def expm1_arguments(rng: random.Random) -> list[float]:
    xs = signed(rng, [10 ** rng.uniform(-12, math.log10(700)) for _ in range(2500)])
    xs += [rng.uniform(-45.0, 1.0) for _ in range(2300)]
    ln2 = math.log(2)
    for point in (ln2 / 2, -ln2 / 2, 1.5 * ln2, -1.5 * ln2):
        xs += neighbours(point, 150)
    return xs


def ln_arguments(rng: random.Random) -> list[float]:
    xs = [10 ** rng.uniform(-300, 300) for _ in range(2000)]
    xs += [rng.uniform(0.0, 1.0) for _ in range(2000)]  # Box–Muller's u1
    xs += [1.0 + rng.uniform(-1e-3, 1e-3) for _ in range(1000)]
    xs += [rng.uniform(0.5, 2.0) for _ in range(800)]
    xs += [rng.uniform(1.0, 100.0) * 1e-310 for _ in range(200)]  # subnormal
    return [x for x in xs if x > 0.0]


def main() -> None:
    if "--fit" in sys.argv:
        fit()
        return
    rng = random.Random(20261217)
    OUT.mkdir(parents=True, exist_ok=True)
    for name, f, xs in [
        ("tanh", mp.tanh, tanh_arguments(rng)),
        ("exp", mp.exp, exp_arguments(rng)),
        ("expm1", mp.expm1, expm1_arguments(rng)),
        ("ln", mp.log, ln_arguments(rng)),
    ]:
        assert all(isinstance(x, float) for x in xs)
        lines = [f"{bits(x)} {bits(nearest(f(mp.mpf(x))))}" for x in xs]
        (OUT / f"{name}.txt").write_text("\n".join(lines) + "\n")
        print(f"wrote {len(lines)} values to {OUT / name}.txt")


if __name__ == "__main__":
    main()
