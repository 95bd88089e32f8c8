#!/usr/bin/env python3
"""mealpy's JAYA and TLBO tuning SBFC on 2 s cdc2024 episodes of the numba loop: the peer of
sbfc's `cargo bench -p sbfc --bench tuning` ("one 2 s cdc2024 episode", evaluations per second).

mealpy 3.x calls JAYA `JA.OriginalJA` and TLBO `TLO.OriginalTLO`. Each candidate is one episode
of `cdc2024_numba.py`: 2 s from rest (20 000 steps), RMS of e_bar over [0, 2) s, in sbfc's default
search box (SbfcGains::BOUNDS), population 20, one process and one thread (mode "single").
A diverged episode costs 1e10 (sbfc's is +inf, which mealpy's comparisons are not written for;
none of these runs diverge anyway: the count is printed).

Evaluations per second = episodes evaluated / wall time of `solve` (the optimizer's own work
included, as in sbfc's bench of 40 episodes), best of `--repeat` runs with seeds 0, 1, ...

Usage: mealpy_tuning.py [--epochs E] [--repeat R]   (prints one JSON object)
"""

import os

for _v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import pathlib  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from importlib.metadata import version  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import cdc2024_numba as loop  # noqa: E402
from mealpy import JA, TLO, FloatVar  # noqa: E402

PENALTY = 1e10
ALGORITHMS = {"JAYA": JA.OriginalJA, "TLBO": TLO.OriginalTLO}


class Counted:
    """The episode cost as mealpy's objective, counting calls and the time spent in them."""

    def __init__(self):
        self.episode = loop.Episode(2.0, (0.0, 2.0))
        self.calls = self.diverged = 0
        self.seconds = 0.0

    def __call__(self, x):
        start = time.perf_counter()
        c = self.episode.cost(x)
        self.seconds += time.perf_counter() - start
        self.calls += 1
        if not math.isfinite(c):
            self.diverged += 1
            return PENALTY
        return c


def measure(name, epochs, seed):
    objective = Counted()
    problem = {
        "obj_func": objective,
        "bounds": FloatVar(lb=[lo for lo, _ in loop.BOUNDS], ub=[hi for _, hi in loop.BOUNDS]),
        "minmax": "min",
        "log_to": None,
    }
    model = ALGORITHMS[name](epoch=epochs, pop_size=20)
    start = time.perf_counter()
    best = model.solve(problem, seed=seed)
    wall = time.perf_counter() - start
    return {
        "evaluations": objective.calls,
        "diverged": objective.diverged,
        "seconds": wall,
        "evaluations_per_s": objective.calls / wall,
        "episode_ms": objective.seconds / objective.calls * 1e3,
        "in_episodes": objective.seconds / wall,
        "best_cost": float(best.target.fitness),
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--epochs", type=int, default=5, help="generations per run")
    p.add_argument("--repeat", type=int, default=3, help="runs per algorithm (seeds 0, 1, ...)")
    args = p.parse_args()
    loop.Episode(2.0, (0.0, 2.0)).cost(loop.CDC2024_GAINS)  # compile before timing
    out = {"mealpy": version("mealpy"), "numba": loop.numba.__version__, "population": 20,
           "epochs": args.epochs}  # fmt: skip
    for name in ALGORITHMS:
        runs = [measure(name, args.epochs, seed) for seed in range(max(args.repeat, 1))]
        best = max(runs, key=lambda r: r["evaluations_per_s"])
        rates = sorted(r["evaluations_per_s"] for r in runs)
        out[name] = {**best, "evaluations_per_s_median": rates[len(rates) // 2], "runs": len(runs)}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
