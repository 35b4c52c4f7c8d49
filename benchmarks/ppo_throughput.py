"""PPO training throughput (env timesteps/s) of each coordination mode on academy_3_vs_1; prints JSON.

Config (module constants below, all documented):

* ``SCENARIO``: the drill (the paper's 3 v 1: 185-383 timesteps/s, its Figures 2-11).
* ``MODES``: :data:`hila.coordination.MODES`.
* ``TIMESTEPS``: env frames trained per run and observation; short runs, at least
  two PPO rollouts of ``n_steps * N_ENVS`` = 1024 frames, so the figure includes
  the updates (the paper's timesteps/s is wall time over a whole run).
* ``N_ENVS``: soccer envs per batch (GRF's run_ppo2 default, 8).
* ``EVAL_EPISODES``: 1 (the evaluation is not timed).
* ``SEED``: seed of every run.

``timesteps_per_s`` is ``train_ppo(...)["timesteps_per_s"]``: frames simulated
in training (all N runs for independent_with_bots) over the training wall
time, one thread (``torch.set_num_threads(1)``), the hyperparameters of
:mod:`hila.coordination.ppo`. ``timesteps_per_cpu_s`` divides the same frames
by the process CPU time of the whole call (``time.process_time``; it includes
building the models and the one evaluation episode, so it slightly
understates): on a shared machine it is the better estimate of what one
uncontended core does. The first run also pays numba's and torch's warm-up,
so a warm-up run precedes the timed ones. Each run's line also goes to
stderr as it finishes.

Run: ``python benchmarks/ppo_throughput.py`` (a few minutes; minimap dominates).
"""

from __future__ import annotations

import json
import platform
import sys
import time

from hila.coordination import MODES
from hila.coordination.ppo import train_ppo

SCENARIO = "academy_3_vs_1"
TIMESTEPS = {"simple": 8192, "minimap": 2048}
N_ENVS = 8
EVAL_EPISODES = 1
SEED = 0
PAPER_TIMESTEPS_PER_S = (185, 383)


def main() -> dict:
    import torch

    train_ppo("concurrent", SCENARIO, timesteps=1024, seed=SEED, n_envs=N_ENVS, eval_episodes=1)
    results: dict = {}
    for obs, steps in TIMESTEPS.items():
        for mode in MODES:
            t0, c0 = time.perf_counter(), time.process_time()
            rec = train_ppo(mode, SCENARIO, timesteps=steps, seed=SEED, obs=obs, n_envs=N_ENVS,
                            eval_episodes=EVAL_EPISODES)
            cpu = time.process_time() - c0
            frames = rec["timesteps_per_s"] * rec["train_seconds"]
            results[f"{mode}/{obs}"] = row = {
                "timesteps": rec["timesteps"], "train_seconds": round(rec["train_seconds"], 2),
                "timesteps_per_s": round(rec["timesteps_per_s"], 1),
                "cpu_seconds": round(cpu, 2), "timesteps_per_cpu_s": round(frames / cpu, 1),
                "wall_seconds_with_eval": round(time.perf_counter() - t0, 2)}
            print(json.dumps({f"{mode}/{obs}": row}), file=sys.stderr, flush=True)
    return {"benchmark": "ppo_throughput", "scenario": SCENARIO, "n_envs": N_ENVS,
            "paper_timesteps_per_s": list(PAPER_TIMESTEPS_PER_S), "torch_threads": torch.get_num_threads(),
            "python": platform.python_version(), "torch": torch.__version__, "results": results}


if __name__ == "__main__":
    print(json.dumps(main(), indent=2))
