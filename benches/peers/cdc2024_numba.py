#!/usr/bin/env python3
"""The cdc2024 case study's closed loop in numba: the peer of sbfc's `cdc2024 30 s run` bench,
and the episode that `mealpy_tuning.py` tunes.

The same computation as `cdc2024_step.cpp` (and sbfc): SBFC (eq. 14-24, 212, forward Euler),
the fault schedule of `sbfc::case_study`, the +-80 N m limit (eq. 6-9), the disturbance of
eq. 3007 at torque level, the reference of eq. 30007 with omega = pi/4, classic RK4 at 10 kHz,
RMS of e_bar over a window; the same operations in the same order, with `math.sin`/`math.cos`
(libm) for the trigonometric terms, so results agree with sbfc's to rounding
(benches/peers/README.md). numba's defaults: no fastmath, no parallelism, one thread.

Usage: cdc2024_numba.py [--repeat R] [--duration T] [--window A B] [--gains d1 ... k2]
Prints one JSON object, with the keys of cdc2024_step.cpp's.
"""

import argparse
import json
import math
import time

import numba
import numpy as np

DT = 1e-4
# SbfcGains::CDC2024: delta1, delta2, zeta1, zeta2, sigma1, sigma2, k1, k2.
CDC2024_GAINS = (62.0, 75.0, 0.2, 3.5, 5.6, 1.9, 1.4, 0.96)
# SbfcGains::BOUNDS, the default search box of tuning (same order).
BOUNDS = (
    (1.0, 200.0),
    (1.0, 200.0),
    (0.01, 10.0),
    (0.01, 10.0),
    (0.1, 20.0),
    (0.1, 20.0),
    (0.1, 10.0),
    (0.1, 10.0),
)

# TwoLink::cdc2024: l = (1.0, 0.8) m, 1 kg point masses at the link ends, g = 9.81; the products
# of its constants rounded as sbfc rounds them (dynamics/two_link.rs, Coefficients).
_M, _L, _LC, _IN, _G = (1.0, 1.0), (1.0, 0.8), (1.0, 0.8), (0.0, 0.0), 9.81
M1_LC1_SQ = _M[0] * _LC[0] * _LC[0]
M2 = _M[1]
L1_SQ_LC2_SQ = _L[0] * _L[0] + _LC[1] * _LC[1]
TWO_L1_LC2 = 2.0 * _L[0] * _LC[1]
I1, I2 = _IN
M22 = _M[1] * _LC[1] * _LC[1] + _IN[1]
M2_L1_LC2 = _M[1] * _L[0] * _LC[1]
NEG_M2_L1_LC2 = -_M[1] * _L[0] * _LC[1]
G1 = (_M[0] * _LC[0] + _M[1] * _L[0]) * _G
G2 = _M[1] * _LC[1] * _G


def _mass(c2):
    m12 = M22 + M2_L1_LC2 * c2
    m11 = M1_LC1_SQ + M2 * (L1_SQ_LC2_SQ + TWO_L1_LC2 * c2) + I1 + I2
    return m11, m12


def inverse_inertia_bound():
    """I_min^-1 = max over q of lambda_max(M(q)), at cos q2 = +-1 (TwoLink)."""

    def lmax(c2):
        a, b = _mass(c2)
        d = M22
        return 0.5 * (a + d) + math.sqrt(0.25 * (a - d) * (a - d) + b * b)

    return max(lmax(1.0), lmax(-1.0))


I_MIN_INV = inverse_inertia_bound()
OMEGA = math.pi / 4.0
PHASE = (0.0, math.pi / 3.0)
OFFSET = (-1.0, 0.0)
# case_study::faults: (start, epsilon_max, gamma, t_sat) per joint.
FAULTS = ((10.0, 0.85, 0.5, 15.0), (15.0, 0.85, 50.0, -10.0))
LOWER, UPPER = -80.0, 80.0


@numba.njit(inline="always")
def _acceleration(t, s0, s1, q0, q1, qd0, qd1):
    """q'' at a stage: the disturbance of eq. 3007 added to S(T), the forward dynamics."""
    d0 = 0.6 * math.sin(0.8 * qd0 * q1) + 3.0 * math.sin(2.0 * t)
    d1 = -1.6 * math.sin(1.8 * q1) + 1.3 * math.sin(0.7 * qd1) - 0.2 * q1
    tau0, tau1 = s0 + d0, s1 + d1
    sn1, cs1 = math.sin(q0), math.cos(q0)
    sn2, cs2 = math.sin(q1), math.cos(q1)
    c12 = cs1 * cs2 - sn1 * sn2
    m12 = M22 + M2_L1_LC2 * cs2
    m11 = M1_LC1_SQ + M2 * (L1_SQ_LC2_SQ + TWO_L1_LC2 * cs2) + I1 + I2
    h = NEG_M2_L1_LC2 * sn2
    gg2 = G2 * c12
    gg1 = G1 * cs1 + gg2
    b1 = h * qd1 * (2.0 * qd0 + qd1) + gg1
    b2 = -h * qd0 * qd0 + gg2
    r1, r2 = tau0 - b1, tau1 - b2
    inv_det = 1.0 / (m11 * M22 - m12 * m12)
    return (M22 * r1 - m12 * r2) * inv_det, (m11 * r2 - m12 * r1) * inv_det


@numba.njit(inline="always")
def _fault(t, start, epsilon_max, gamma, t_sat):
    """(epsilon(t), T_sat) of one permanent fault (eq. 4, from its onset)."""
    if t >= start:
        x = gamma * (t - start)
        rise = 1.0 if x > 40.0 else -math.expm1(-x)
        return 0.0 + (epsilon_max - 0.0) * rise, t_sat
    return 0.0, 0.0


@numba.njit(inline="always")
def _limit(torque):
    """S(T) and s1, s2 (eq. 6-9): the bound itself when saturated."""
    if torque >= UPPER or torque <= LOWER:
        bound = UPPER if torque >= UPPER else LOWER
        s1 = 1.0 / (abs(torque) + 1.0)
        return bound, s1, bound - torque * s1
    return torque, 1.0, 0.0


@numba.njit
def episode(gains, steps, ka, kb, act):
    """One run from rest: returns (cost, q1, q2, qd1, qd2, phi1, phi2, steps done, diverged).

    `act` (5 x 2) receives what the actuators did at the last sample (epsilon, T, S(T),
    lambda_bar, s_max), as sbfc's ActuatorOutput does.
    """
    delta1, delta2, zeta1, zeta2, sigma1, sigma2, k1, k2 = (
        gains[0], gains[1], gains[2], gains[3], gains[4], gains[5], gains[6], gains[7],
    )  # fmt: skip
    dt = DT
    ts = 1.0 * dt
    q0 = q1 = qd0 = qd1 = 0.0
    phi0 = phi1 = 0.1
    count = 0
    mean = m2 = sum_sq = 0.0
    k = 0
    diverged = False
    while k < steps:
        t = k * dt
        # 1. Reference (eq. 30007), errors (eq. 14), SBFC.
        a = OMEGA * t + PHASE[0]
        sn, cs = math.sin(a), math.cos(a)
        xd0 = OFFSET[0] + 1.0 * sn
        vd0 = 1.0 * OMEGA * cs
        a = OMEGA * t + PHASE[1]
        sn, cs = math.sin(a), math.cos(a)
        xd1 = OFFSET[1] + 1.0 * sn
        vd1 = 1.0 * OMEGA * cs
        e10, e11 = q0 - xd0, q1 - xd1
        e20, e21 = qd0 - vd0, qd1 - vd1
        half_gain1 = 0.5 * (delta1 + zeta1 * phi0)
        half_gain2 = 0.5 * (delta2 + zeta2 * phi1) * I_MIN_INV
        q2a = e20 - (-half_gain1 * e10)
        q2b = e21 - (-half_gain1 * e11)
        q1_sq = 0.0 + e10 * e10
        q1_sq += e11 * e11
        q2_sq = 0.0 + q2a * q2a
        q2_sq += q2b * q2b
        tc0, tc1 = -half_gain2 * q2a, -half_gain2 * q2b
        phi0 = phi0 + ts * (0.5 * zeta1 * k1 * q1_sq - k1 * sigma1 * phi0)
        phi1 = phi1 + ts * (0.5 * zeta2 * k2 * q2_sq - k2 * sigma2 * phi1)

        # 2. Faults (eq. 3-4), limits (eq. 6-9, 11), the cost observer.
        eps0, tsat0 = _fault(t, FAULTS[0][0], FAULTS[0][1], FAULTS[0][2], FAULTS[0][3])
        eps1, tsat1 = _fault(t, FAULTS[1][0], FAULTS[1][1], FAULTS[1][2], FAULTS[1][3])
        t0 = tc0 + eps0 * (tsat0 - tc0)
        t1 = tc1 + eps1 * (tsat1 - tc1)
        s0, s10, s20 = _limit(t0)
        s1, s11, s21 = _limit(t1)
        act[0, 0], act[0, 1] = eps0, eps1
        act[1, 0], act[1, 1] = t0, t1
        act[2, 0], act[2, 1] = s0, s1
        act[3, 0], act[3, 1] = s10 * (1.0 - eps0), s11 * (1.0 - eps1)
        act[4, 0], act[4, 1] = s20 + s10 * eps0 * tsat0, s21 + s11 * eps1 * tsat1
        if ka <= k < kb:
            e_bar = math.sqrt(0.0 + e10 * e10 + e11 * e11 + e20 * e20 + e21 * e21)
            count += 1
            delta = e_bar - mean
            mean += delta / count
            m2 += delta * (e_bar - mean)
            sum_sq += e_bar * e_bar

        # 3. RK4 with S(T) held (sim/rk4.rs).
        h = dt
        a0, a1 = _acceleration(t, s0, s1, q0, q1, qd0, qd1)
        v_sum0, v_sum1, a_sum0, a_sum1 = qd0, qd1, a0, a1
        sq0, sq1, sqd0, sqd1 = q0, q1, qd0, qd1
        for j in range(3):
            c = 1.0 if j == 2 else 0.5
            w = 1.0 if j == 2 else 2.0
            ch = c * h
            sq0, sq1 = q0 + ch * sqd0, q1 + ch * sqd1
            sqd0, sqd1 = qd0 + ch * a0, qd1 + ch * a1
            a0, a1 = _acceleration(t + ch, s0, s1, sq0, sq1, sqd0, sqd1)
            v_sum0 += w * sqd0
            v_sum1 += w * sqd1
            a_sum0 += w * a0
            a_sum1 += w * a1
        q0 += h / 6.0 * v_sum0
        q1 += h / 6.0 * v_sum1
        qd0 += h / 6.0 * a_sum0
        qd1 += h / 6.0 * a_sum1
        k += 1
        if not (abs(q0) <= 1e4 and abs(q1) <= 1e4 and abs(qd0) <= 1e4 and abs(qd1) <= 1e4):
            diverged = True
            break
    cost = math.sqrt(sum_sq / count) if count > 0 else math.inf
    return cost, q0, q1, qd0, qd1, phi0, phi1, k, diverged


def window_steps(duration, window):
    """N = round(T / dt) and the samples [round(a / dt), round(b / dt)) (sbfc's Task)."""
    return round(duration / DT), round(max(window[0] / DT, 0.0)), round(max(window[1] / DT, 0.0))


class Episode:
    """The cost of gains: RMS of e_bar over `window` of a `duration` s run; +inf if it diverges
    (as sbfc's `Episode`)."""

    def __init__(self, duration, window):
        self.steps, self.ka, self.kb = window_steps(duration, window)
        self.act = np.zeros((5, 2))

    def run(self, gains):
        return episode(np.asarray(gains, dtype=np.float64), self.steps, self.ka, self.kb, self.act)

    def cost(self, gains):
        r = self.run(gains)
        return math.inf if r[8] else r[0]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=10)
    p.add_argument("--duration", type=float, default=30.0)
    p.add_argument("--window", type=float, nargs=2, default=(0.0, 10.0))
    p.add_argument("--gains", type=float, nargs=8, default=CDC2024_GAINS)
    args = p.parse_args()
    ep = Episode(args.duration, args.window)
    ep.run(args.gains)  # compile
    times, r = [], None
    for _ in range(max(args.repeat, 1)):
        start = time.perf_counter()
        r = ep.run(args.gains)
        times.append((time.perf_counter() - start) * 1e9 / max(r[7], 1))
    times.sort()
    out = {
        "cost": r[0],
        "q": [r[1], r[2]],
        "qd": [r[3], r[4]],
        "phi_hat": [r[5], r[6]],
        "steps": r[7],
        "diverged": bool(r[8]),
        "ns_per_step_min": times[0],
        "ns_per_step_median": times[len(times) // 2],
        "runs": len(times),
        "numba": numba.__version__,
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
