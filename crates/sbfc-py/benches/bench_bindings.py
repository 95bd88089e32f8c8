#!/usr/bin/env python3
"""Per-call cost of sbfc's Python bindings, side by side with Pinocchio's (issue 11, "Speed").

Usage (from the repository root, in the environment where `maturin develop --release` put sbfc):

    pip install pin cmeel-eigen       # Pinocchio and the Eigen headers its C++ side needs
    python3 crates/sbfc-py/benches/bench_bindings.py [--repeat R] [--number N] [--no-cpp]

(the C++ timer is compiled once, with the system's C++ compiler, into target/bench_bindings/).

For UR5 (`fixtures/urdf/ur5_robot.urdf`) and Panda (`fixtures/urdf/panda.urdf`, both finger
joints locked at 0, loaded by `scripts/pinocchio_fixtures.py`'s own `load`), at one seeded state:

- **sbfc**: the Rust call (`Robot._time`: Rust loops the call itself over inputs already in Rust
  memory, one workspace) and the call from Python (`robot.rnea(q, qd, qdd)`); the overhead of the
  bindings is the difference.
- **Pinocchio**: the C++ call (`benches/peers/pinocchio_peer.cpp`, `scripts/bench_peers.py`'s
  timer too, compiled here against the headers and libraries of the pip-installed Pinocchio in
  `site-packages/cmeel.prefix`, timing the algorithms' instantiations in `libpinocchio_default`
  that the bindings call too, on the very model the Python side uses, passed over as
  `Model.saveToBinary`) and the call from Python
  (`pin.rnea(model, data, q, v, a)`); its overhead is the difference. `mass_matrix` is
  `pin.crba` there, timed on both sides as the binding does it: M zeroed, CRBA, the lower
  triangle filled from the upper one (sbfc's `mass_matrix` returns the full matrix too).
- **Batched** sbfc calls (N = 1000 and 10000 seeded states, one call) per state, beside Rust's
  own loop over the same states (`Robot._time` on the batch) and over one state. The first is
  the bindings' cost; the second also shows what many states cost Rust itself: varied angles
  (libm's sin and cos branch on them) and, at 10000 states, memory; the same state tiled
  N times costs what one state does.
- `Sbfc.step` (Panda, 7 joints) and `Actuators.apply` (7 joints, a fault active) from Python.

Statistic: each figure is a time per call from a chunk of `--number` calls (a batch call is one
chunk); every measurement is repeated `--repeat` times, the measurements of one table row
interleaved chunk by chunk, so they share the machine's load. The table gives the fastest chunk
(min: what the code costs when nothing else runs) and, in parentheses, the median; an overhead is
min − min (median − median). Python calls are timed with `timeit` on a statement that is the
call as a user writes it, with local names (no lambda around it).
"""

import argparse
import hashlib
import os
import pathlib
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import timeit

# OpenBLAS's idle threads spin for a while on a 2-core machine; nothing here uses BLAS.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent.parent
sys.path.insert(0, str(ROOT / "scripts"))

import pinocchio as pin  # noqa: E402
import pinocchio_fixtures as fixtures  # noqa: E402  (the fixtures' way to load the robots)

import sbfc  # noqa: E402

ROBOTS = {
    "UR5": ("ur5", {}),
    "Panda": ("panda", {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}),
}
# (sbfc method, Pinocchio function, label)
OPS = [("rnea", "rnea", "rnea"), ("mass_matrix", "crba", "mass_matrix"), ("aba", "aba", "aba")]
BATCHES = (1000, 10000)
# pinocchio::pinocchio_default's INTERFACE_COMPILE_DEFINITIONS (lib/cmake/pinocchio).
DEFINES = [
    "PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION",
    "BOOST_MPL_LIMIT_LIST_SIZE=30",
    "BOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "BOOST_FUSION_INVOKE_MAX_ARITY=12",
]


def stats(xs):
    return min(xs), statistics.median(xs)


def fmt(pair, width=6):
    lo, med = pair
    return f"{lo:{width}.0f} ({med:.0f})"


# ---------------------------------------------------------------- Pinocchio's C++ side


def cmeel_prefix():
    for p in pathlib.Path(pin.__file__).resolve().parents:
        if p.name == "cmeel.prefix":
            return p
    raise RuntimeError(f"no cmeel.prefix above {pin.__file__}: not the pip-installed Pinocchio")


def build_timer():
    """The compiled pinocchio_peer.cpp, cached under target/ by source and Pinocchio version."""
    prefix = cmeel_prefix()
    source = ROOT / "benches" / "peers" / "pinocchio_peer.cpp"
    if not (prefix / "include" / "eigen3" / "Eigen").is_dir():
        raise RuntimeError("no Eigen headers in cmeel.prefix: pip install cmeel-eigen")
    cxx = os.environ.get("CXX") or shutil.which("c++") or shutil.which("g++")
    if not cxx:
        raise RuntimeError("no C++ compiler (set CXX)")
    key = hashlib.sha256(source.read_bytes() + pin.__version__.encode()).hexdigest()[:12]
    out_dir = ROOT / "target" / "bench_bindings"
    exe = out_dir / f"pinocchio_peer-{key}"
    if exe.exists():
        return exe
    out_dir.mkdir(parents=True, exist_ok=True)
    lib = prefix / "lib"
    cmd = [
        cxx, "-std=c++17", "-O3", "-DNDEBUG",
        *(f"-D{d}" for d in DEFINES),
        # -isystem: Pinocchio's and Eigen's own warnings are not ours to read
        "-isystem", str(prefix / "include"), "-isystem", str(prefix / "include" / "eigen3"),
        str(source), "-o", str(exe),
        f"-L{lib}", f"-Wl,-rpath,{lib}", "-lpinocchio_default", "-lboost_serialization",
    ]  # fmt: skip
    print(f"compiling {source.name} against Pinocchio {pin.__version__} ({prefix}) ...",
          file=sys.stderr)  # fmt: skip
    subprocess.run(cmd, check=True)
    return exe


class CppTimer:
    """A running pinocchio_peer on one model: `time(op, calls, q, v, x)` -> ns per call."""

    def __init__(self, exe, model):
        self.dir = tempfile.TemporaryDirectory()
        path = pathlib.Path(self.dir.name) / "model.bin"
        model.saveToBinary(str(path))
        self.proc = subprocess.Popen(
            [str(exe), str(path)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )
        nq, nv = map(int, self.proc.stdout.readline().split())
        assert (nq, nv) == (model.nq, model.nv), (nq, nv)

    def _ask(self, line):
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        answer = self.proc.stdout.readline()
        if not answer or answer.startswith("error"):
            raise RuntimeError(f"pinocchio_peer: {answer!r} for {line[:40]!r}")
        return answer

    @staticmethod
    def _state(q, v, x):
        return " ".join(repr(float(a)) for a in np.concatenate([q, v, x]))

    def time(self, op, calls, q, v, x):
        # One chunk: the answer is "min median" of that one chunk.
        return float(self._ask(f"time {op} {calls} 1 {self._state(q, v, x)}").split()[0])

    def eval(self, op, q, v, x):
        return np.array(self._ask(f"eval {op} {self._state(q, v, x)}").split(), dtype=float)

    def close(self):
        self.proc.stdin.close()
        self.proc.wait()
        self.dir.cleanup()


# ---------------------------------------------------------------- the measurements


def python_timer(stmt, **names):
    """timeit of `stmt` with `names` as locals of the timed function."""
    setup = "; ".join(f"{k} = _names[{k!r}]" for k in names) or "pass"
    return timeit.Timer(stmt, setup=setup, globals={"_names": names})


def interleaved(measures, repeat):
    """Each measure (a callable -> ns per call for one chunk) `repeat` times, in turns."""
    samples = [[] for _ in measures]
    for _ in range(repeat):
        for s, m in zip(samples, measures):
            s.append(m())
    return [stats(s) for s in samples]


def state(model, seed):
    rng = np.random.default_rng(seed)
    lo, hi = fixtures.limits(model)
    effort = np.array(model.effortLimit, dtype=float)
    q = rng.uniform(lo, hi)
    qd = rng.uniform(-2.0, 2.0, model.nv)
    qdd = rng.uniform(-5.0, 5.0, model.nv)
    tau = rng.uniform(-0.5, 0.5, model.nv) * effort
    return q, qd, qdd, tau


def single_calls(name, robot, model, cpp, number, repeat):
    data = model.createData()
    q, qd, qdd, tau = state(model, seed=1)
    rows = []
    for method, pin_fn, label in OPS:
        x = tau if method == "aba" else qdd
        sb_args = (q,) if method == "mass_matrix" else (q, qd, x)
        pin_args = "q" if method == "mass_matrix" else "q, v, x"
        # The same numbers on all four sides, so the same work is timed.
        ours = getattr(robot, method)(*sb_args).ravel()
        theirs = getattr(pin, pin_fn)(model, data, *((q,) if method == "mass_matrix" else (q, qd, x)))
        native = cpp.eval(pin_fn, q, qd, x) if cpp else theirs.ravel()
        err = max(np.abs(ours - theirs.ravel()).max(), np.abs(native - theirs.ravel()).max())
        scale = max(1.0, np.abs(theirs).max())
        assert err <= 1e-9 * scale, f"{name} {label}: sbfc, Pinocchio differ by {err}"

        sb_py = python_timer(
            f"robot.{method}({'q' if method == 'mass_matrix' else 'q, qd, x'})",
            robot=robot, q=q, qd=qd, x=x,
        )  # fmt: skip
        pin_py = python_timer(
            f"pin.{pin_fn}(model, data, {pin_args})", pin=pin, model=model, data=data, q=q, v=qd, x=x
        )
        measures = [
            lambda: robot._time(method, *sb_args, iterations=number),
            lambda: sb_py.timeit(number) / number * 1e9,
            lambda: pin_py.timeit(number) / number * 1e9,
        ]
        if cpp:
            measures.append(lambda: cpp.time(pin_fn, number, q, qd, x))
        res = interleaved(measures, repeat)
        rust, sb, pp = res[:3]
        cc = res[3] if cpp else None
        rows.append((name, label, rust, sb, pp, cc))
    return rows


def batched(name, robot, model, number, repeat):
    rng = np.random.default_rng(2)
    lo, hi = fixtures.limits(model)
    n = model.nv
    rows = []
    for size in BATCHES:
        Q = rng.uniform(lo, hi, (size, n))
        QD = rng.uniform(-2.0, 2.0, (size, n))
        X = rng.uniform(-5.0, 5.0, (size, n))
        for method, _, label in OPS:
            args = (Q,) if method == "mass_matrix" else (Q, QD, X)
            one = tuple(a[0] for a in args)
            call = python_timer(
                f"robot.{method}({'q' if method == 'mass_matrix' else 'q, qd, x'})",
                robot=robot, q=Q, qd=QD, x=X,
            )  # fmt: skip
            # Fewer chunks: a batch call is already many states.
            reps = max(20, repeat // 4)
            res = interleaved(
                [
                    lambda: call.timeit(1) / size * 1e9,
                    lambda: robot._time(method, *args, iterations=1),
                    lambda: robot._time(method, *one, iterations=number),
                ],
                reps,
            )
            rows.append((name, label, size, *res, reps))
    return rows


def controller_calls(robot, number, repeat):
    n = robot.dof
    rng = np.random.default_rng(3)
    # tracking a reference closely, as in a control loop
    q_d, qd_d, qdd_d = (rng.uniform(-1, 1, n) for _ in range(3))
    q, qd = q_d + rng.uniform(-0.01, 0.01, n), qd_d + rng.uniform(-0.05, 0.05, n)
    ctrl = sbfc.Sbfc(robot)
    out = np.empty(n)
    effort = np.nan_to_num(robot.limits["effort"], nan=100.0)
    act = sbfc.Actuators(
        -effort, effort,
        faults=[{"joint": 2, "start": 0.0, "epsilon_max": 0.5, "gamma": 2.0, "t_sat": 5.0}],
    )  # fmt: skip
    tc = rng.uniform(-50, 50, n)
    timers = {
        f"Sbfc.step ({n} joints)": python_timer(
            "ctrl.step(0.5, q, qd, q_d, qd_d, qdd_d)",
            ctrl=ctrl, q=q, qd=qd, q_d=q_d, qd_d=qd_d, qdd_d=qdd_d,
        ),
        f"Sbfc.step ({n} joints, out=)": python_timer(
            "ctrl.step(0.5, q, qd, q_d, qd_d, qdd_d, out=out)",
            ctrl=ctrl, q=q, qd=qd, q_d=q_d, qd_d=qd_d, qdd_d=qdd_d, out=out,
        ),
        f"Actuators.apply ({n} joints)": python_timer("act.apply(1.0, tc)", act=act, tc=tc),
        f"Actuators.apply ({n} joints, out=)": python_timer(
            "act.apply(1.0, tc, out=out)", act=act, tc=tc, out=out
        ),
    }  # fmt: skip
    res = interleaved([lambda t=t: t.timeit(number) / number * 1e9 for t in timers.values()], repeat)
    return list(zip(timers, res))


# ---------------------------------------------------------------- main


def machine():
    try:
        load = os.getloadavg()
    except OSError:
        load = (float("nan"),) * 3
    cpu = platform.processor() or platform.machine()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (
        f"{cpu}, {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; "
        f"Python {platform.python_version()}, numpy {np.__version__}, "
        f"sbfc {sbfc.__version__}, Pinocchio {pin.__version__}"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--number", type=int, default=1000, help="calls per timed chunk")
    parser.add_argument("--repeat", type=int, default=200, help="chunks per measurement")
    parser.add_argument("--no-cpp", action="store_true", help="skip Pinocchio's C++ timer")
    args = parser.parse_args()

    exe = None
    if not args.no_cpp:
        try:
            exe = build_timer()
        except (RuntimeError, subprocess.CalledProcessError) as e:
            print(f"Pinocchio's C++ timer unavailable ({e}): no C++ column", file=sys.stderr)

    print(f"# {machine()}")
    print(f"# ns per call: min over {args.repeat} chunks of {args.number} calls (median)\n")
    singles, batches, panda = [], [], None
    for name, (key, locked) in ROBOTS.items():
        urdf, lock_list, _, gravity = fixtures.ROBOTS[key]
        model = fixtures.load(urdf, lock_list, gravity)
        assert model.nq == model.nv, "revolute joints only here"
        robot = sbfc.Robot.from_urdf(ROOT / "fixtures" / "urdf" / urdf, locked=locked or None)
        assert robot.dof == model.nv
        cpp = CppTimer(exe, model) if exe else None
        try:
            singles += single_calls(name, robot, model, cpp, args.number, args.repeat)
        finally:
            if cpp:
                cpp.close()
        batches += batched(name, robot, model, args.number, args.repeat)
        if name == "Panda":
            panda = robot

    print("## One state per call: sbfc (Rust, Python) and Pinocchio 4 (C++, Python)")
    head = (f"| robot | op | Rust | sbfc Python | sbfc overhead | Pinocchio C++ | "
            f"Pinocchio Python | Pinocchio overhead | sbfc ≤ Pinocchio |")  # fmt: skip
    print(head)
    print("|---|---|---:|---:|---:|---:|---:|---:|:---:|")
    for name, label, rust, sb, pp, cc in singles:
        over = (sb[0] - rust[0], sb[1] - rust[1])
        if cc:
            pover = (pp[0] - cc[0], pp[1] - cc[1])
            verdict = "yes" if over[0] <= pover[0] else "NO"
            ctext, ptext = fmt(cc), fmt(pover)
        else:
            verdict, ctext, ptext = "?", "n/a", "n/a"
        pin_label = " (crba + symmetrize)" if label == "mass_matrix" else ""
        print(f"| {name} | {label}{pin_label} | {fmt(rust)} | {fmt(sb)} | {fmt(over)} | {ctext} | "
              f"{fmt(pp)} | {ptext} | {verdict} |")  # fmt: skip

    print("\n## Batched sbfc calls: ns per state")
    print("| robot | op | N | sbfc Python, batch | Rust, same states | vs Rust | Rust, one state | "
          "vs Rust (one state) | chunks |")  # fmt: skip
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for name, label, size, sb, rust_b, rust_1, reps in batches:
        print(f"| {name} | {label} | {size} | {fmt(sb)} | {fmt(rust_b)} | "
              f"{(sb[0] / rust_b[0] - 1) * 100:+.1f} % | {fmt(rust_1)} | "
              f"{(sb[0] / rust_1[0] - 1) * 100:+.1f} % | {reps} |")  # fmt: skip

    print("\n## Controller and actuators from Python (Panda)")
    print("| call | ns per call |")
    print("|---|---:|")
    for label, r in controller_calls(panda, args.number, args.repeat):
        print(f"| {label} | {fmt(r)} |")
    print(f"\n# after: load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
