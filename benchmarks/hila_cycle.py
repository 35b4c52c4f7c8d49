"""Benchmark: the HILA overhead of one learning cycle for 11 agents (steps 2, 5, 6, 7).

Steps (1), (3), (4) are the environment's and the learners' cost and are not
timed here.  Config (fixed): n_agents = 11, one team target (m = 1), L = 3
fuzzy levels, max-min composition, eta = eta' = 0.1; memberships as in passing
(the holder's row of M_H is one-hot on the receiver, M_H' one-hot on the holder).

Prints one JSON object: the median over ``repeats`` (>= 5) of the mean time of
one cycle's HILA steps, in microseconds, plus every repeat.

Usage: python benchmarks/hila_cycle.py [--cycles 2000] [--repeats 7] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np

from hila.cycle import (
    step2_update_states,
    step5_weights,
    step6_effective_rewards,
    step7_update_fuzzy_matrices,
)
from hila.fuzzy import initial_H, initial_H_prime


def make_cycle_runner(n_agents: int = 11, cycles: int = 2000, seed: int = 0):
    """Inputs drawn once from ``seed``; returns ``run()``, which times ``cycles`` cycles.

    ``run()`` starts from ``initial_H`` / ``initial_H_prime`` and returns the
    mean time of one cycle's HILA steps in seconds.
    """
    n = n_agents
    rng = np.random.default_rng(seed)
    holders = rng.integers(n, size=cycles)
    receivers = (holders + 1 + rng.integers(n - 1, size=cycles)) % n
    M_H = np.zeros((cycles, n, n))
    M_H[np.arange(cycles), holders, receivers] = 1.0
    M_Hp = np.zeros((cycles, n, 1))
    M_Hp[np.arange(cycles), holders, 0] = 1.0
    obs = rng.integers(20, size=(cycles, n))
    R = rng.choice([0.0, 1.0], size=cycles)

    def run() -> float:
        H, Hp = initial_H(n), initial_H_prime(n, 1)
        t0 = time.perf_counter()
        for t in range(cycles):
            step2_update_states(obs[t], H, Hp, 3, "maxmin")
            W = step5_weights(H, Hp, "maxmin")
            step6_effective_rewards(W, R[t])
            H, Hp = step7_update_fuzzy_matrices(H, Hp, M_H[t], M_Hp[t], 0.1, 0.1)
        return (time.perf_counter() - t0) / cycles

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-agents", type=int, default=11)
    parser.add_argument("--cycles", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if args.repeats < 5:
        parser.error("--repeats must be >= 5")
    n = args.n_agents
    run = make_cycle_runner(n, args.cycles, args.seed)
    per_cycle_us = [run() * 1e6 for _ in range(args.repeats)]
    print(json.dumps({
        "benchmark": "hila_cycle_overhead_steps_2_5_6_7",
        "n_agents": n, "n_targets": 1, "n_levels": 3, "composition": "maxmin",
        "cycles_per_repeat": args.cycles, "repeats": args.repeats,
        "median_us_per_cycle": round(float(np.median(per_cycle_us)), 2),
        "all_us_per_cycle": [round(x, 2) for x in per_cycle_us],
        "budget_us": 200,
        "python": platform.python_version(), "numpy": np.__version__,
    }))


if __name__ == "__main__":
    main()
