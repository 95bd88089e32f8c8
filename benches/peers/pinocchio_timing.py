#!/usr/bin/env python3
"""Pinocchio's C++ CRBA, RNEA, ABA and an RK4 step with ABA on UR5 and Panda, timed by
`pinocchio_peer.cpp`: the peer of sbfc's `cargo bench -p sbfc --bench dynamics`.

The models are the ones of sbfc's fixtures: `scripts/pinocchio_fixtures.py`'s `load` (UR5;
Panda with both finger joints locked at 0; gravity (0, 0, -9.81)), handed to the C++ timer as
`Model.saveToBinary`. Before timing, the timer's answers are checked against the committed
fixtures (`fixtures/pinocchio/*.json`, which sbfc's tests match to 1e-9), so both sides compute
the same functions of the same model. The state is the one of sbfc's bench
(crates/sbfc/benches/dynamics.rs): q_i = lo + (hi - lo)(0.2 + 0.09 i) inside the limits,
qd_i = 0.7 - 0.3 i, qdd_i = -1.5 + 0.5 i, tau_i = 5 - 1.3 i. Each figure is the fastest chunk
of `--calls` calls out of `--chunks` (sbfc's bench takes the fastest chunk of 1000 too).

Usage: pinocchio_timing.py EXE [--calls N] [--chunks C]   (prints one JSON object)
"""

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile
from importlib.metadata import version

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import pinocchio_fixtures as fixtures  # noqa: E402

ROBOTS = ("ur5", "panda")
OPS = ("crba", "rnea", "aba", "rk4")


class Timer:
    """A running pinocchio_peer on one model."""

    def __init__(self, exe, model, tmp):
        path = pathlib.Path(tmp) / "model.bin"
        model.saveToBinary(str(path))
        self.proc = subprocess.Popen(
            [str(exe), str(path)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )
        nq, nv = map(int, self.proc.stdout.readline().split())
        assert (nq, nv) == (model.nq, model.nv), (nq, nv)

    def ask(self, line):
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        answer = self.proc.stdout.readline()
        if not answer or answer.startswith("error"):
            raise RuntimeError(f"pinocchio_peer: {answer!r} for {line[:40]!r}")
        return answer.split()

    @staticmethod
    def state(q, v, x):
        return " ".join(repr(float(a)) for a in np.concatenate([q, v, x]))

    def eval(self, op, q, v, x):
        return np.array(self.ask(f"eval {op} {self.state(q, v, x)}"), dtype=float)

    def time(self, op, calls, chunks, q, v, x):
        lo, med = self.ask(f"time {op} {calls} {chunks} {self.state(q, v, x)}")
        return float(lo), float(med)

    def close(self):
        self.proc.stdin.close()
        self.proc.wait()


def check(name, timer, model):
    """The timer's CRBA, RNEA and ABA against the committed fixture's first state."""
    fx = json.loads((ROOT / "fixtures" / "pinocchio" / f"{name}.json").read_text())
    s = fx["states"][0]
    q, qd, qdd, tau = (np.array(s[k], dtype=float) for k in ("q", "qd", "qdd", "tau"))
    for op, x, key in (("crba", qdd, "M"), ("rnea", qdd, "rnea"), ("aba", tau, "aba")):
        got, want = timer.eval(op, q, qd, x), np.ravel(np.array(s[key], dtype=float))
        err = np.abs(got - want).max()
        assert err <= 1e-9 * max(1.0, np.abs(want).max()), f"{name} {op}: off by {err}"
    # The RK4 step against the same step by Python's bindings.
    data = model.createData()
    h, a = 1e-4, pin.aba(model, data, q, qd, tau)
    vs, vsum, asum = qd.copy(), qd.copy(), a.copy()
    for c, w in ((0.5, 2.0), (0.5, 2.0), (1.0, 1.0)):
        qs, vs = q + c * h * vs, qd + c * h * a
        a = pin.aba(model, data, qs, vs, tau)
        vsum, asum = vsum + w * vs, asum + w * a
    want = np.concatenate([q + h / 6.0 * vsum, qd + h / 6.0 * asum])
    err = np.abs(timer.eval("rk4", q, qd, tau) - want).max()
    assert err <= 1e-12 * max(1.0, np.abs(want).max()), f"{name} rk4: off by {err}"


def bench_state(model):
    """The state of crates/sbfc/benches/dynamics.rs."""
    lo, hi = fixtures.limits(model)
    i = np.arange(model.nv, dtype=float)
    q = lo + (hi - lo) * (0.2 + 0.09 * i)
    return q, 0.7 - 0.3 * i, -1.5 + 0.5 * i, 5.0 - 1.3 * i


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("exe", type=pathlib.Path, help="the compiled pinocchio_peer")
    p.add_argument("--calls", type=int, default=1000, help="calls per timed chunk")
    p.add_argument("--chunks", type=int, default=500, help="chunks per figure")
    args = p.parse_args()
    out = {"pinocchio": pin.__version__, "pin": version("pin"), "calls": args.calls,
           "chunks": args.chunks}  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        for name in ROBOTS:
            urdf, locked, _, gravity = fixtures.ROBOTS[name]
            model = fixtures.load(urdf, locked, gravity)
            timer = Timer(args.exe, model, tmp)
            try:
                check(name, timer, model)
                q, qd, qdd, tau = bench_state(model)
                res = {"dof": model.nv}
                for op in OPS:
                    x = qdd if op in ("crba", "rnea") else tau
                    lo, med = timer.time(op, args.calls, args.chunks, q, qd, x)
                    res[op] = {"ns_min": lo, "ns_median": med}
                out[name] = res
            finally:
                timer.close()
    print(json.dumps(out))


if __name__ == "__main__":
    main()
