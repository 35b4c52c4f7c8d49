"""Throughput and memory of soccer2d's native API, printed as JSON.

Random GRF actions for the controlled players, bots for everyone else,
auto-reset on (resets are counted in the time). Each figure is the median of
``--repeats`` timed runs after a warm-up; min and max are given too.

    python benchmarks/throughput.py            # all workloads
    python benchmarks/throughput.py --quick    # fewer steps

Floors (issue 2): one 3v1 env >= 10,000 steps/s; full 11v11 >= 3,000 steps/s;
a batch of 4096 3v1 envs >= 500,000 env-steps/s in <= 200 MiB.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
import tracemalloc
from dataclasses import asdict, dataclass

import numpy as np

import soccer2d


@dataclass
class Config:
    repeats: int = 5
    single_steps: int = 3000
    batch_steps: int = 50
    seed: int = 0


def _rss_mib() -> float:
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    import os
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def measure(scenario: str, num_envs: int, steps: int, repeats: int, seed: int, **kw) -> dict:
    env = soccer2d.make_vec(scenario, num_envs, seed=seed, **kw)
    env.reset()
    rng = np.random.default_rng(seed)
    n_act = env.n_actions
    actions = rng.integers(0, n_act, size=(min(steps, 512), num_envs, env.n_agents))
    for i in range(min(steps, 50)):
        env.step(actions[i % len(actions)])
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for i in range(steps):
            env.step(actions[i % len(actions)])
        rates.append(num_envs * steps / (time.perf_counter() - t0))
    return {"scenario": scenario, "num_envs": num_envs, "obs": kw.get("obs", "simple"),
            "env_steps_per_s": statistics.median(rates), "min": min(rates), "max": max(rates),
            "steps_per_run": steps}


def batch_memory(scenario: str, num_envs: int, seed: int) -> dict:
    rss0 = _rss_mib()
    tracemalloc.start()
    env = soccer2d.make_vec(scenario, num_envs, seed=seed)
    env.reset()
    rng = np.random.default_rng(seed)
    for _ in range(20):
        env.step(rng.integers(0, env.n_actions, size=(num_envs, env.n_agents)))
    current, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    state_bytes = sum(a.nbytes for a in env.state.arrays().values())
    return {"scenario": scenario, "num_envs": num_envs,
            "state_mib": state_bytes / 2**20,
            "traced_peak_mib": peak / 2**20, "traced_current_mib": current / 2**20,
            "rss_delta_mib": _rss_mib() - rss0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer steps and repeats")
    ap.add_argument("--repeats", type=int, default=None)
    args = ap.parse_args()
    cfg = Config()
    if args.quick:
        cfg = Config(repeats=3, single_steps=500, batch_steps=10)
    if args.repeats:
        cfg.repeats = args.repeats
    results = []
    for obs in ("simple", "raw", "tabular", "minimap"):
        steps = cfg.single_steps if obs != "minimap" else cfg.single_steps // 10
        results.append(measure("academy_3_vs_1", 1, steps, cfg.repeats, cfg.seed, obs=obs))
    results.append(measure("full_match", 1, cfg.single_steps // 3, cfg.repeats, cfg.seed))
    for B in (64, 1024, 4096):
        results.append(measure("academy_3_vs_1", B, cfg.batch_steps * (4096 // B if B < 4096 else 1),
                               cfg.repeats, cfg.seed))
    memory = batch_memory("academy_3_vs_1", 4096, cfg.seed)
    floors = {
        "single_3v1_steps_per_s>=10000": results[0]["env_steps_per_s"] >= 10_000,
        "full_match_steps_per_s>=3000": results[4]["env_steps_per_s"] >= 3_000,
        "batch4096_env_steps_per_s>=500000": results[-1]["env_steps_per_s"] >= 500_000,
        "batch4096_memory_mib<=200": memory["traced_peak_mib"] <= 200,
    }
    print(json.dumps({"config": asdict(cfg), "machine": {"python": platform.python_version(),
                                                         "numpy": np.__version__,
                                                         "cpu_count": __import__("os").cpu_count()},
                      "throughput": results, "memory": memory, "floors_met": floors}, indent=2))


if __name__ == "__main__":
    main()
