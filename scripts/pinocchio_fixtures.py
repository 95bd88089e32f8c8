#!/usr/bin/env python3
"""Reference values for the URDF serial-chain dynamics of `sbfc`, computed with Pinocchio.

Usage (from the repository root; CI has no Python, so the outputs are committed):

    pip install pin example-robot-data
    python3 scripts/pinocchio_fixtures.py            # writes fixtures/pinocchio/*.json
    python3 scripts/pinocchio_fixtures.py --bench    # also times Pinocchio's C++ (via Python)

For UR5 (`ur5_robot.urdf`) and Panda (`panda.urdf`, arm only: both finger joints locked at 0
with `pinocchio.buildReducedModel`), it draws `STATES` seeded random states and stores

    q, qd, qdd, tau                      the inputs
    M        = crba(q)                   joint-space inertia, row-major n x n (upper triangle
                                         filled in from the lower one)
    nle      = C(q, qd) qd + g(q)        pinocchio.nonLinearEffects
    g        = g(q)                      pinocchio.computeGeneralizedGravity
    rnea     = tau(q, qd, qdd)           pinocchio.rnea
    aba      = qdd(q, qd, tau)           pinocchio.aba
    kinetic  = 1/2 qd' M qd              pinocchio.computeKineticEnergy (J)
    potential                            pinocchio.computePotentialEnergy (J)

with gravity (0, 0, -9.81) m/s^2. The URDF files are read from `fixtures/urdf/` (copies of the
example-robot-data files, see fixtures/urdf/README.md), so the fixtures and the Rust tests use the
very same text. Numbers are written with `repr` (shortest round-trip), so no precision is lost.
"""

import argparse
import json
import pathlib
import timeit

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF_DIR = ROOT / "fixtures" / "urdf"
OUT_DIR = ROOT / "fixtures" / "pinocchio"
STATES = 25
GRAVITY = np.array([0.0, 0.0, -9.81])

ROBOTS = {
    # name: (urdf file, joints locked at 0, seed)
    "ur5": ("ur5_robot.urdf", [], 5),
    "panda": ("panda.urdf", ["panda_finger_joint1", "panda_finger_joint2"], 7),
}


def load(urdf, locked):
    # mimic=False (the default): a mimic joint is an ordinary joint, then locked below.
    model = pin.buildModelFromUrdf(str(URDF_DIR / urdf))
    if locked:
        ids = [model.getJointId(name) for name in locked]
        assert all(i < model.njoints for i in ids), locked
        model = pin.buildReducedModel(model, ids, pin.neutral(model))
    model.gravity.linear = GRAVITY
    return model


def limits(model):
    lo = np.array(model.lowerPositionLimit, dtype=float)
    hi = np.array(model.upperPositionLimit, dtype=float)
    # Continuous joints have no limits: sample them in [-pi, pi].
    lo = np.where(np.isfinite(lo), lo, -np.pi)
    hi = np.where(np.isfinite(hi), hi, np.pi)
    return lo, hi


def states(model, seed):
    rng = np.random.default_rng(seed)
    lo, hi = limits(model)
    effort = np.array(model.effortLimit, dtype=float)
    for _ in range(STATES):
        q = rng.uniform(lo, hi)
        qd = rng.uniform(-2.0, 2.0, model.nv)
        qdd = rng.uniform(-5.0, 5.0, model.nv)
        tau = rng.uniform(-0.5, 0.5, model.nv) * effort
        yield q, qd, qdd, tau


def fixture(name, urdf, locked, seed):
    model = load(urdf, locked)
    data = model.createData()
    out = {
        "robot": name,
        "urdf": urdf,
        "locked_joints": [[j, 0.0] for j in locked],
        "gravity": GRAVITY.tolist(),
        "pinocchio_version": pin.__version__,
        "seed": seed,
        "joint_names": [model.names[i] for i in range(1, model.njoints)],
        "states": [],
    }
    for q, qd, qdd, tau in states(model, seed):
        m = pin.crba(model, data, q).copy()
        m = np.triu(m) + np.triu(m, 1).T
        rec = {
            "q": q.tolist(),
            "qd": qd.tolist(),
            "qdd": qdd.tolist(),
            "tau": tau.tolist(),
            "M": m.tolist(),
            "nle": pin.nonLinearEffects(model, data, q, qd).tolist(),
            "g": pin.computeGeneralizedGravity(model, data, q).tolist(),
            "rnea": pin.rnea(model, data, q, qd, qdd).tolist(),
            "aba": pin.aba(model, data, q, qd, tau).tolist(),
            "kinetic": float(pin.computeKineticEnergy(model, data, q, qd)),
            "potential": float(pin.computePotentialEnergy(model, data, q)),
        }
        out["states"].append(rec)
    path = OUT_DIR / f"{name}.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path.relative_to(ROOT)}: {model.nv} dof, {STATES} states")
    return model


def bench(name, model, number=1000, repeat=2000):
    """ns per call of Pinocchio's algorithms through the Python bindings.

    Like the Rust benchmark (crates/sbfc/benches/dynamics.rs), the fastest of `repeat` chunks of
    `number` calls is reported: on a shared machine the mean mostly measures the other
    processes. The Python call overhead is estimated by the same calls on a one-joint model and
    reported separately, so the C++ cost is roughly `raw - baseline`.
    """
    data = model.createData()
    rng = np.random.default_rng(0)
    lo, hi = limits(model)
    q = rng.uniform(lo, hi)
    qd = rng.uniform(-2.0, 2.0, model.nv)
    qdd = rng.uniform(-5.0, 5.0, model.nv)
    tau = rng.uniform(-10.0, 10.0, model.nv)
    calls = {
        "M (crba)": lambda: pin.crba(model, data, q),
        "nle": lambda: pin.nonLinearEffects(model, data, q, qd),
        "g": lambda: pin.computeGeneralizedGravity(model, data, q),
        "rnea": lambda: pin.rnea(model, data, q, qd, qdd),
        "fd (aba)": lambda: pin.aba(model, data, q, qd, tau),
    }
    one = pin.Model()
    one.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "j")
    one.appendBodyToJoint(1, pin.Inertia.Random(), pin.SE3.Identity())
    od = one.createData()
    o1 = np.zeros(1)
    base = {
        "M (crba)": lambda: pin.crba(one, od, o1),
        "nle": lambda: pin.nonLinearEffects(one, od, o1, o1),
        "g": lambda: pin.computeGeneralizedGravity(one, od, o1),
        "rnea": lambda: pin.rnea(one, od, o1, o1, o1),
        "fd (aba)": lambda: pin.aba(one, od, o1, o1, o1),
    }
    for key, fn in calls.items():
        raw = min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e9
        over = min(timeit.repeat(base[key], number=number, repeat=repeat)) / number * 1e9
        print(f"{name:6} {key:9} raw {raw:7.0f} ns/call, 1-dof baseline {over:5.0f}, "
              f"difference {raw - over:6.0f} ns")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bench", action="store_true", help="time Pinocchio's calls too")
    args = parser.parse_args()
    OUT_DIR.mkdir(parents=True, exist_ok=True)
    models = {name: fixture(name, *spec) for name, spec in ROBOTS.items()}
    if args.bench:
        for name, model in models.items():
            bench(name, model)


if __name__ == "__main__":
    main()
