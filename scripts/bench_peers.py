#!/usr/bin/env python3
"""sbfc beside its peers, measured in one run on this machine (issue 13; benches/peers/README.md).

Usage (from anywhere in the repository; Python 3.9+ standard library only):

    python3 scripts/bench_peers.py                      # every part, one table
    python3 scripts/bench_peers.py --only cpp,sbfc      # some of: cpp numba mealpy pinocchio sbfc
                                                        #   ab (sbfc and C++ in turns)
                                                        #   instructions (callgrind)
    python3 scripts/bench_peers.py --rounds 3           # every part 3 times in turns, best of each
    python3 scripts/bench_peers.py --quick              # fewer repetitions (a check, not figures)

It sets up what the parts need, each once (kept under target/):
- `target/peers-venv`: numba, mealpy, numpy; `target/peers-venv-pin`: pin 4.1, cmeel-eigen, numpy
  (two environments: mealpy 3.0.3 requires numpy <= 1.26.0, Pinocchio 4.1's eigenpy numpy 2);
- `target/peers/`: the C++ closed loop (`g++ -O3`, and `-O3 -march=native`), Pinocchio's timer
  (against the pip-installed Pinocchio), and `sbfc-reference` (benches/peers/sbfc_reference,
  the same run through sbfc, for the agreement check);

then runs each part, and prints one table (work, sbfc, peer, ratio) with the machine (CPU, cores,
load average before and after) and the check that each peer computes what sbfc computes.
sbfc's figures are its criterion benches (`cargo bench -p sbfc --bench closed_loop`, `--bench
tuning`, `--bench dynamics`, with short criterion settings), read from target/criterion; each
figure is the fastest criterion sample (sbfc) or the fastest run or chunk (peers), so all sides
report what the code costs when the machine leaves it alone. The table is also written to
target/peers/table.md and every number to target/peers/results.json.
"""

import argparse
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
PEERS = ROOT / "benches" / "peers"
PARTS = ("cpp", "numba", "mealpy", "pinocchio", "sbfc", "ab", "instructions")
VENVS = {
    # name: (packages, a module import that proves the environment is ready)
    "peers-venv": (["numba", "mealpy==3.*", "numpy"], "import numba, mealpy"),
    "peers-venv-pin": (["pin==4.1.*", "cmeel-eigen", "numpy"], "import pinocchio"),
}
CXX_BUILDS = {"-O3": ["-O3"], "-O3 -march=native": ["-O3", "-march=native"]}
# pinocchio::pinocchio_default's INTERFACE_COMPILE_DEFINITIONS (lib/cmake/pinocchio).
PIN_DEFINES = [
    "PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION",
    "BOOST_MPL_LIMIT_LIST_SIZE=30",
    "BOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "BOOST_FUSION_INVOKE_MAX_ARITY=12",
]
# sbfc's criterion benches: (bench, filter regex). Add a row's bench here and in `rows`.
# A bench that crates/sbfc/benches/ does not have is skipped (`batch`: the batched simulator).
SBFC_BENCHES = [
    ("closed_loop", "cdc2024"),
    ("tuning", "one 2 s cdc2024 episode|40 episodes|episodes batched"),
    ("dynamics", "^(ur5|panda)/(M \\(crba\\)|rnea|fd \\(aba\\))$|panda closed-loop"),
    ("batch", "^batch (cdc2024 2 s|panda 0\\.2 s)/[0-9]+ loops"),
]
# Steps of the batch bench's episodes, by group.
BATCH_STEPS = {"batch cdc2024 2 s": 20_000, "batch panda 0.2 s": 2_000}
CRITERION_ARGS = ["--warm-up-time", "1", "--measurement-time", "3"]
STEPS_30S = 300_000
PAPER_GAINS = [62.0, 75.0, 0.2, 3.5, 5.6, 1.9, 1.4, 0.96]
# 2 s episodes for the numba check: the paper's gains, the search box's centre and another
# well-damped point. (Near some corners of the box the loop saturates for long stretches and
# amplifies rounding differences: e.g. (190, 12, 0.05, 9, 0.3, 18, 9, 0.2) agrees to 2e-5 only.)
CHECK_GAINS = [
    PAPER_GAINS,
    [100.5, 100.5, 5.005, 5.005, 10.05, 10.05, 5.05, 5.05],
    [30.0, 120.0, 2.0, 0.5, 10.0, 3.0, 0.5, 4.0],
]
# The agreement asked of a peer: the cost to this relative difference.
AGREEMENT = 1e-9


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def run(cmd, **kw):
    """`cmd`'s stdout; its stderr goes to ours (build logs, progress)."""
    log("$ " + " ".join(str(c) for c in cmd))
    return subprocess.run(cmd, check=True, stdout=subprocess.PIPE, text=True, **kw).stdout


def last_json(text):
    return json.loads(text.strip().splitlines()[-1])


def target_dir():
    """cargo's target directory (CARGO_TARGET_DIR and config honoured); `target/` without cargo."""
    try:
        meta = run(["cargo", "metadata", "--format-version", "1", "--no-deps"], cwd=ROOT)
        return pathlib.Path(json.loads(meta)["target_directory"])
    except (OSError, subprocess.CalledProcessError, ValueError, KeyError):
        return ROOT / "target"


# ---------------------------------------------------------------- the machine


def load_average():
    return tuple(round(x, 2) for x in os.getloadavg())


def machine():
    cpu, cores = "unknown CPU", os.cpu_count()
    try:
        for line in run(["lscpu"]).splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "Model name":
                cpu = value.strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    cpuinfo = pathlib.Path("/proc/cpuinfo")
    flags = cpuinfo.read_text() if cpuinfo.exists() else ""
    simd = [f for f in ("avx512f", "avx2", "fma") if f" {f}" in flags]
    return {"cpu": cpu, "cores": cores, "simd": simd}


def versions():
    def first_line(cmd):
        try:
            return run(cmd).splitlines()[0]
        except (OSError, subprocess.CalledProcessError, IndexError):
            return "n/a"

    return {"g++": first_line([cxx(), "--version"]), "rustc": first_line(["rustc", "--version"])}


def cxx():
    return os.environ.get("CXX") or shutil.which("g++") or shutil.which("c++") or "g++"


# ---------------------------------------------------------------- set-up


def venv(target, name):
    """The environment's python, created and installed on first use."""
    packages, probe = VENVS[name]
    path = target / name
    py = path / "bin" / "python"
    if (
        py.exists()
        and subprocess.run([py, "-c", probe], check=False, capture_output=True).returncode == 0
    ):
        return py
    log(f"setting up {path} ({' '.join(packages)}) ...")
    run([sys.executable, "-m", "venv", str(path)])
    run([py, "-m", "pip", "install", "--quiet", "--upgrade", "pip"])
    run([py, "-m", "pip", "install", "--quiet", *packages])
    return py


def stale(exe, *sources):
    return not exe.exists() or any(s.stat().st_mtime > exe.stat().st_mtime for s in sources)


def build_cpp(out):
    source = PEERS / "cdc2024_step.cpp"
    exes = {}
    for label, flags in CXX_BUILDS.items():
        exe = out / ("cdc2024_step" + label.replace(" ", "").replace("-", "_").replace("=", "_"))
        if stale(exe, source):
            run([cxx(), "-std=c++17", *flags, "-Wall", "-Wextra", str(source), "-o", str(exe)])
        exes[label] = exe
    return exes


def build_pinocchio(out, py):
    prefix = pathlib.Path(
        run([py, "-c", ("import pinocchio, pathlib; print(next(p for p in pathlib.Path("
             "pinocchio.__file__).resolve().parents if p.name == 'cmeel.prefix'))")]).strip()
    )  # fmt: skip
    if not (prefix / "include" / "eigen3" / "Eigen").is_dir():
        raise RuntimeError(f"no Eigen headers in {prefix}: pip install cmeel-eigen")
    source, exe = PEERS / "pinocchio_peer.cpp", out / "pinocchio_peer"
    if stale(exe, source):
        lib = prefix / "lib"
        run([
            cxx(), "-std=c++17", "-O3", "-DNDEBUG", *(f"-D{d}" for d in PIN_DEFINES),
            "-isystem", str(prefix / "include"), "-isystem", str(prefix / "include" / "eigen3"),
            str(source), "-o", str(exe),
            f"-L{lib}", f"-Wl,-rpath,{lib}", "-lpinocchio_default", "-lboost_serialization",
        ])  # fmt: skip
    return exe


def build_reference(target):
    manifest = PEERS / "sbfc_reference" / "Cargo.toml"
    env = {**os.environ, "CARGO_TARGET_DIR": str(target / "peers" / "cargo")}
    run(["cargo", "build", "--release", "--quiet", "--manifest-path", str(manifest)], env=env)
    return target / "peers" / "cargo" / "release" / "sbfc-reference"


# ---------------------------------------------------------------- agreement


def agreement(ours, theirs):
    """Relative difference of the costs and the largest difference of the final state and φ̂;
    None without sbfc's numbers."""
    if ours is None:
        return None
    rel = abs(theirs["cost"] - ours["cost"]) / abs(ours["cost"])
    state = max(
        abs(a - b) for key in ("q", "qd", "phi_hat") for a, b in zip(ours[key], theirs[key])
    )
    return {"cost": theirs["cost"], "cost_rel_diff": rel, "state_max_abs_diff": state,
            "same_steps": ours["steps"] == theirs["steps"]}  # fmt: skip


def reference_args(duration, window, gains):
    args = ["--duration", str(duration), "--window", str(window[0]), str(window[1])]
    return args + ["--gains", *map(repr, gains)]


# ---------------------------------------------------------------- the parts


class Context:
    def __init__(self, args):
        self.args = args
        self.target = target_dir()
        self.out = self.target / "peers"
        self.out.mkdir(parents=True, exist_ok=True)
        self._reference = None
        self._ref_runs = {}
        self.numba_episodes = None

    def reference(self, duration=30.0, window=(0.0, 10.0), gains=PAPER_GAINS):
        """sbfc-reference's output for one run (built once, each run once); None if it cannot
        be built or run (the peers are then timed without the check)."""
        key = (duration, tuple(window), tuple(gains))
        if key not in self._ref_runs and self._reference is False:
            self._ref_runs[key] = None  # could not be built
        if key not in self._ref_runs:
            try:
                if self._reference is None:
                    self._reference = build_reference(self.target)
                cmd = [self._reference, *reference_args(duration, window, gains)]
                self._ref_runs[key] = last_json(run(cmd))
            except (OSError, subprocess.CalledProcessError, ValueError) as e:
                log(f"sbfc-reference unavailable ({e}): no agreement check")
                self._ref_runs[key] = None
                self._reference = self._reference or False
        return self._ref_runs[key]


def part_cpp(ctx):
    """The 30 s run and, as the fastest peer's tuning episode (no optimizer), the 2 s one."""
    exes = build_cpp(ctx.out)
    res = {"run": {}, "episode": {}}
    for label, exe in exes.items():
        r = last_json(run([exe, "--repeat", str(ctx.args.cpp_repeat)]))
        res["run"][label] = {
            "ns_per_step": r["ns_per_step_min"],
            "ns_median": r["ns_per_step_median"],
            "check": agreement(ctx.reference(), r),
        }
        args = reference_args(2.0, (0.0, 2.0), PAPER_GAINS)
        # Units of 20 episodes (about 70 ms), as long as criterion's shortest samples.
        cmd = [exe, "--repeat", str(ctx.args.cpp_repeat // 2), "--batch", "20", *args]
        r = last_json(run(cmd))
        res["episode"][label] = {
            "ns_per_step": r["ns_per_step_min"],
            "evaluations_per_s": 1e9 / (r["ns_per_step_min"] * r["steps"]),
            "check": agreement(ctx.reference(2.0, (0.0, 2.0), PAPER_GAINS), r),
        }
    return res


def part_numba(ctx):
    py = venv(ctx.target, "peers-venv")
    script = PEERS / "cdc2024_numba.py"
    r = last_json(run([py, script, "--repeat", str(ctx.args.numba_repeat)]))
    if ctx.numba_episodes is None:  # the 2 s episodes that mealpy tunes, at three points, once
        ctx.numba_episodes = []
        for gains in CHECK_GAINS:
            args = reference_args(2.0, (0.0, 2.0), gains)
            theirs = last_json(run([py, script, "--repeat", "1", *args]))
            ours = ctx.reference(2.0, (0.0, 2.0), gains)
            ctx.numba_episodes.append(agreement(ours, theirs))
    return {"ns_per_step": r["ns_per_step_min"], "ns_median": r["ns_per_step_median"],
            "numba": r["numba"], "check": agreement(ctx.reference(), r),
            "episodes": ctx.numba_episodes}  # fmt: skip


def part_mealpy(ctx):
    py = venv(ctx.target, "peers-venv")
    a = ctx.args
    cmd = [py, PEERS / "mealpy_tuning.py", "--epochs", str(a.mealpy_epochs), "--repeat",
           str(a.mealpy_repeat)]  # fmt: skip
    return last_json(run(cmd))


def part_pinocchio(ctx):
    py = venv(ctx.target, "peers-venv-pin")
    exe = build_pinocchio(ctx.out, py)
    cmd = [py, PEERS / "pinocchio_timing.py", exe, "--chunks", str(ctx.args.pinocchio_chunks)]
    return last_json(run(cmd))


def criterion_results(criterion, since):
    """full_id -> (fastest sample, median estimate) in ns per iteration, for benchmarks whose
    results were written after `since`."""
    found = {}
    for meta in criterion.glob("**/new/benchmark.json"):
        new = meta.parent
        if meta.stat().st_mtime < since:
            continue
        info = json.loads(meta.read_text())
        sample = json.loads((new / "sample.json").read_text())
        fastest = min(t / n for t, n in zip(sample["times"], sample["iters"]))
        median = json.loads((new / "estimates.json").read_text())["median"]["point_estimate"]
        found[info["full_id"]] = {"ns_min": fastest, "ns_median": median}
    return found


def part_sbfc(ctx):
    since = time.time()
    for bench, regex in SBFC_BENCHES:
        if not (ROOT / "crates" / "sbfc" / "benches" / f"{bench}.rs").exists():
            log(f"no bench {bench} in crates/sbfc/benches: skipped")
            continue
        cmd = ["cargo", "bench", "--quiet", "-p", "sbfc", "--bench", bench, "--",
               *CRITERION_ARGS, regex]  # fmt: skip
        log(run(cmd, cwd=ROOT).rstrip())
    return criterion_results(ctx.target / "criterion", since)


def callgrind_instructions(cmd):
    """Instructions executed by `cmd` under callgrind (exact, whatever the load)."""
    log("$ valgrind --tool=callgrind " + " ".join(map(str, cmd)))
    p = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", *cmd],
                       check=False, capture_output=True, text=True)  # fmt: skip
    if p.returncode != 0:
        raise RuntimeError(f"{cmd[0]} under valgrind: exit {p.returncode}")
    for line in p.stderr.splitlines():
        if "Collected :" in line:
            return int(line.rsplit(":", 1)[1])
    raise RuntimeError("no instruction count in valgrind's output")


def part_instructions(ctx):
    """Instructions per closed-loop step: sbfc (sbfc-reference) and the C++ loop, the
    difference of a 2 s and a 1 s run over 10 000 steps (start-up cancels). valgrind has no
    AVX-512: a build that uses it cannot run there and is left out."""
    if shutil.which("valgrind") is None:
        raise RuntimeError("valgrind not found (apt-get install valgrind)")
    exes = {"sbfc": ctx._reference} if ctx.reference() is not None else {}  # (builds it)
    exes.update({f"C++ {k}": v for k, v in build_cpp(ctx.out).items()})
    res = {}
    for label, exe in exes.items():
        try:
            n = [callgrind_instructions([exe, "--repeat", "1", "--duration", str(d), "--window",
                                         "0", "10"]) for d in (1.0, 2.0)]  # fmt: skip
        except RuntimeError as e:
            log(f"{label}: {e}")
            continue
        res[label] = {"instructions_per_step": (n[1] - n[0]) / 10_000}
    return res


def part_ab(ctx):
    """sbfc (sbfc-reference) and the C++ loops in turns, in timed units of the same length:
    one 30 s run per unit, and 20 episodes of 2 s per unit. On a loaded machine this ratio is
    steadier than that of figures taken minutes apart by different harnesses."""
    if ctx.reference() is None:
        raise RuntimeError("sbfc-reference unavailable")
    exes = {"sbfc": ctx._reference, **{f"C++ {k}": v for k, v in build_cpp(ctx.out).items()}}
    work = {
        "run": ["--batch", "1"],
        "episode": ["--batch", "20", *reference_args(2.0, (0.0, 2.0), PAPER_GAINS)],
    }
    res = {w: {} for w in work}
    for _ in range(ctx.args.ab_repeat):
        for w, args in work.items():
            for label, exe in exes.items():
                r = last_json(run([exe, "--repeat", "1", *args]))
                rec = {"ns_per_step": r["ns_per_step_min"]}
                if w == "episode":
                    rec["evaluations_per_s"] = 1e9 / (r["ns_per_step_min"] * r["steps"])
                res[w][label] = best(res[w].get(label, rec), rec)
    return res


RUNNERS = {"cpp": part_cpp, "numba": part_numba, "mealpy": part_mealpy,
           "pinocchio": part_pinocchio, "sbfc": part_sbfc, "ab": part_ab,
           "instructions": part_instructions}  # fmt: skip


def best(a, b):
    """The better of two rounds' results of one part, measurement by measurement: a record
    with a figure (`ns_per_step`, `ns_min`: a time; `evaluations_per_s`: a rate) is taken whole
    from the round where that figure is best, so that its other numbers describe the same run;
    other dicts are merged key by key (`a`'s values kept)."""
    if not (isinstance(a, dict) and isinstance(b, dict)):
        return a
    for key, better in (("ns_per_step", min), ("ns_min", min), ("evaluations_per_s", max)):
        if key in a and key in b:
            return a if better(a[key], b[key]) == a[key] else b
    return {k: best(a[k], b[k]) if k in a and k in b else a.get(k, b.get(k)) for k in {**a, **b}}


# ---------------------------------------------------------------- the table


def rows(res):
    """(work, sbfc, peer, peer's figure, sbfc's advantage) rows from whatever was measured."""
    sb = res.get("sbfc", {})
    cpp, nb, mp, pn = (res.get(k) for k in ("cpp", "numba", "mealpy", "pinocchio"))

    def crit(full_id):
        r = sb.get(full_id)
        return r["ns_min"] if r else None

    out = []
    run30 = crit("cdc2024 30 s run/SBFC, 300 000 steps, cost observer")
    step = run30 / STEPS_30S if run30 else None
    work = "cdc2024 closed-loop step (30 s run, cost observer), ns"
    peers = []
    for label, r in (cpp or {}).get("run", {}).items():
        peers.append((f"hand-written C++ {label}", r["ns_per_step"]))
    if nb:
        peers.append((f"numba {nb['numba']}", nb["ns_per_step"]))
    for name, ns in peers or ([(None, None)] if step else []):
        out.append((work, step, name, ns, ns / step if ns and step else None))
    ab = res.get("ab") or {}
    for w, unit in (("run", "ns"), ("episode", "evaluations/s")):
        mine = ab.get(w, {}).get("sbfc")
        for label, r in ab.get(w, {}).items():
            if label == "sbfc" or not mine:
                continue
            what = "30 s run, ns per step" if w == "run" else "2 s episodes, evaluations/s"
            if w == "run":
                ours, theirs = mine["ns_per_step"], r["ns_per_step"]
                ratio = theirs / ours
            else:
                ours, theirs = mine["evaluations_per_s"], r["evaluations_per_s"]
                ratio = ours / theirs
            out.append((f"A/B in turns, equal units: {what}", ours, f"hand-written {label}",
                        theirs, ratio))  # fmt: skip
    ins = res.get("instructions") or {}
    if ins:
        mine = ins.get("sbfc", {}).get("instructions_per_step")
        for label, r in ins.items():
            if label != "sbfc":
                n = r["instructions_per_step"]
                out.append(("cdc2024 closed-loop step, instructions (callgrind)", mine,
                            f"hand-written {label}", n, n / mine if mine else None))  # fmt: skip
    one = crit("cdc2024 closed-loop step")
    if one:
        out.append(("cdc2024 closed-loop step (one step, no observer), ns", one, None, None, None))

    ep = crit("tuning/one 2 s cdc2024 episode (20 000 steps)")
    rate = 1e9 / ep if ep else None
    work = "2 s cdc2024 tuning episodes, evaluations/s per core"
    peers = []
    if mp:
        for alg in ("JAYA", "TLBO"):
            peers.append((f"mealpy {mp['mealpy']} {alg} + numba", mp[alg]["evaluations_per_s"]))
    for label, r in (cpp or {}).get("episode", {}).items():
        peers.append((f"hand-written C++ {label}, the episode alone", r["evaluations_per_s"]))
    for name, r in peers or ([(None, None)] if rate else []):
        out.append((work, rate, name, r, rate / r if rate and r else None))
    # The batched simulator's chunk of episodes in one call (bench `tuning`, when it has it).
    for full_id in sorted(sb):
        m = re.fullmatch(r"tuning/([0-9]+) 2 s cdc2024 episodes batched", full_id)
        if m:
            rate = int(m.group(1)) * 1e9 / sb[full_id]["ns_min"]
            work = (
                f"2 s cdc2024 tuning episodes, batched ({m.group(1)} a call), "
                "evaluations/s per core"
            )
            for name, r in peers or [(None, None)]:
                out.append((work, rate, name, r, rate / r if r else None))
    for kind in ("", ", scalar", ", batched"):
        t1 = crit(f"tuning/40 episodes (JAYA, population 20){kind}, 1 thread(s)")
        t2 = crit(f"tuning/40 episodes (JAYA, population 20){kind}, 2 thread(s)")
        if not t1:
            continue
        what = f"40 episodes (sbfc's JAYA, population 20{kind})"
        out.append((f"{what}, 1 thread, evaluations/s", 40e9 / t1, None, None, None))
        if t2:
            out.append((f"{what}, 2 threads, evaluations/s", 40e9 / t2, None, None, None))
            out.append((f"{what}, speed-up of 2 threads over 1", t1 / t2, None, None, None))

    # The batch bench: ns per loop-step (one loop advanced one 10 kHz step).
    episode_step = {k: r["ns_per_step"] for k, r in (cpp or {}).get("episode", {}).items()}
    for full_id in sorted(sb):
        m = re.fullmatch(r"(batch cdc2024 2 s|batch panda 0\.2 s)/([0-9]+) loops, ([0-9]+) lanes?",
                         full_id)  # fmt: skip
        if not m:
            continue
        group, loops, lanes = m.group(1), int(m.group(2)), m.group(3)
        ns = sb[full_id]["ns_min"] / (loops * BATCH_STEPS[group])
        if group.startswith("batch cdc2024"):
            work = f"cdc2024 batched, ns per loop-step ({loops} loops, {lanes} lanes, 2 s)"
            peers = [(f"hand-written C++ {k}, 2 s episode, per step", v)
                     for k, v in episode_step.items()]  # fmt: skip
        else:
            work = f"Panda batched, ns per loop-step ({loops} loops, {lanes} lanes, 0.2 s)"
            peers = [("Pinocchio RK4 step with ABA (dynamics alone)",
                      pn["panda"]["rk4"]["ns_min"])] if pn else []  # fmt: skip
        for name, v in peers or [(None, None)]:
            out.append((work, ns, name, v, v / ns if v else None))

    panda = crit("panda closed-loop step (SBFC, RK4 with ABA)")
    work = "Panda 10 kHz step (sbfc: SBFC, RK4 with ABA), ns"
    if pn:
        peers = [
            ("Pinocchio RK4 step with ABA (dynamics alone)", pn["panda"]["rk4"]["ns_min"]),
            ("Pinocchio ABA alone × 4", 4 * pn["panda"]["aba"]["ns_min"]),
        ]
        for name, ns in peers:
            out.append((work, panda, name, ns, ns / panda if panda else None))
    elif panda:
        out.append((work, panda, None, None, None))
    for robot, label in (("ur5", "UR5"), ("panda", "Panda")):
        for ours, theirs, op in (("M (crba)", "crba", "CRBA"), ("rnea", "rnea", "RNEA"),
                                 ("fd (aba)", "aba", "ABA")):  # fmt: skip
            mine = crit(f"{robot}/{ours}")
            peer = pn[robot][theirs]["ns_min"] if pn else None
            if mine or peer:
                name = f"Pinocchio {pn['pinocchio']} C++" if pn else None
                out.append((f"{label} {op}, ns", mine, name, peer,
                            peer / mine if mine and peer else None))  # fmt: skip
    return out


def fmt(v):
    if v is None:
        return "–"
    return f"{v:.3g}" if abs(v) < 10 else f"{v:,.0f}".replace(",", " ")


def table(res, meta):
    lines = [
        (
            f"Machine: {meta['machine']['cpu']}, {meta['machine']['cores']} cores "
            f"({', '.join(meta['machine']['simd']) or 'no AVX'}); load average "
            f"{' '.join(map(str, meta['load_before']))} before, "
            f"{' '.join(map(str, meta['load_after']))} after; {meta['rounds']} round(s), "
            f"parts: {', '.join(meta['parts'])}; {meta['started']}."
        ),
        f"{meta['versions']['rustc']}; {meta['versions']['g++']}.",
        "",
        "| work | sbfc | peer | peer's figure | sbfc's advantage |",
        "|---|---:|---|---:|---:|",
    ]
    for work, ours, name, theirs, ratio in rows(res):
        ratio_text = f"{ratio:.2f}×" if ratio else "–"
        lines.append(f"| {work} | {fmt(ours)} | {name or '–'} | {fmt(theirs)} | {ratio_text} |")
    checks = []
    for label, r in (res.get("cpp") or {}).get("run", {}).items():
        checks.append((f"C++ {label}, 30 s run", r["check"]))
    for label, r in (res.get("cpp") or {}).get("episode", {}).items():
        checks.append((f"C++ {label}, 2 s episode", r["check"]))
    if res.get("numba"):
        checks.append(("numba, 30 s run", res["numba"]["check"]))
        for i, c in enumerate(res["numba"].get("episodes", [])):
            checks.append((f"numba, 2 s episode, gains {i + 1}", c))
    if checks:
        lines += ["", "Agreement with sbfc (sbfc-reference, the same run through the library):",
                  "", ("| peer | cost | relative difference | max abs difference of q, q̇, φ̂ | "
                  f"agrees (≤ {AGREEMENT:g}) |"), "|---|---:|---:|---:|:---:|"]  # fmt: skip
        for label, c in checks:
            if c is None:
                lines.append(f"| {label} | – | – | – | not checked (no sbfc-reference) |")
                continue
            ok = c["same_steps"] and c["cost_rel_diff"] <= AGREEMENT
            lines.append(f"| {label} | {c['cost']:.12g} | {c['cost_rel_diff']:.2e} | "
                         f"{c['state_max_abs_diff']:.2e} | {'yes' if ok else 'NO'} |")  # fmt: skip
    if res.get("mealpy"):
        m = res["mealpy"]
        runs = [
            f"{alg} {m[alg]['evaluations']} evaluations in {m[alg]['seconds']:.2f} s, "
            f"{m[alg]['in_episodes'] * 100:.0f} % of it in the episodes "
            f"({m[alg]['episode_ms']:.2f} ms each), {m[alg]['diverged']} diverged"
            for alg in ("JAYA", "TLBO")
        ]
        lines += ["", f"mealpy (population 20, {m['epochs']} generations, best of "
                  f"{m['JAYA']['runs']} runs): " + "; ".join(runs) + "."]  # fmt: skip
    lines += [
        "",
        (
            "Each figure: the fastest criterion sample (sbfc), timed unit (C++, numba, mealpy, "
            "A/B) or chunk of 1000 calls (Pinocchio, and sbfc's dynamics bench). sbfc's "
            "advantage: how many times faster sbfc is, or how many times fewer instructions it "
            "executes (> 1: sbfc is ahead)."
        ),
    ]
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog=__doc__.split("\n", 2)[2])  # fmt: skip
    p.add_argument("--only", default=",".join(PARTS),
                   help="comma-separated parts among " + ", ".join(PARTS))  # fmt: skip
    p.add_argument("--rounds", type=int, default=1, help="run the parts this many times in turns")
    p.add_argument("--quick", action="store_true", help="fewer repetitions: a check of the set-up")
    args = p.parse_args()
    parts = [x.strip() for x in args.only.split(",") if x.strip()]
    unknown = set(parts) - set(PARTS)
    if unknown:
        p.error(f"unknown part(s) {', '.join(sorted(unknown))}: choose among {', '.join(PARTS)}")
    args.cpp_repeat, args.numba_repeat = (3, 2) if args.quick else (20, 10)
    args.mealpy_epochs, args.mealpy_repeat = (1, 1) if args.quick else (5, 3)
    args.pinocchio_chunks = 20 if args.quick else 500
    args.ab_repeat = 1 if args.quick else 5
    if args.quick:
        CRITERION_ARGS[:] = ["--warm-up-time", "0.5", "--measurement-time", "1"]

    ctx = Context(args)
    meta = {"machine": machine(), "versions": versions(), "parts": parts,
            "rounds": args.rounds, "started": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
            "load_before": load_average()}  # fmt: skip
    res, failed = {}, {}
    for rnd in range(max(args.rounds, 1)):
        args.round = rnd
        for part in parts:
            if part in failed or (part == "instructions" and rnd > 0):  # exact: once is enough
                continue
            log(f"== {part} (round {rnd + 1}) · load average {' '.join(map(str, load_average()))}")
            try:
                r = RUNNERS[part](ctx)
            except (OSError, RuntimeError, subprocess.CalledProcessError, KeyError,
                    ValueError, AssertionError) as e:  # fmt: skip
                log(f"{part} failed: {e}")
                failed[part] = str(e)
                continue
            res[part] = best(res[part], r) if part in res else r
    meta["load_after"] = load_average()
    meta["failed"] = failed
    text = table(res, meta)
    (ctx.out / "table.md").write_text(text + "\n")
    (ctx.out / "results.json").write_text(json.dumps({"meta": meta, "results": res}, indent=1))
    print(text)
    if failed:
        print("\nFailed parts: " + "; ".join(f"{k}: {v}" for k, v in failed.items()))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
