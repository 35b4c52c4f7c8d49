"""Throughput of the tabular Q-learner through its public API; prints JSON.

Config (module constants below, all documented):

* ``N_STATES, N_ACTIONS``: table size.
* ``SCALAR_UPDATES``: ``learner.update(s, a, r, s_next, done)`` calls with Python
  ints/floats per repeat (target >= 200,000 updates/s).
* ``BATCH``, ``BATCH_CALLS``: batched ``update`` calls on arrays of shape (BATCH,)
  per repeat; reported as agent-updates/s = BATCH * calls / s (target >= 5,000,000/s).
* ``ACT_CALLS``: ``learner.act(s)`` calls with a Python int per repeat.
* ``REPEATS``: each figure is the median of this many timed repeats
  (``time.perf_counter``); inputs are generated before the clock starts.
* ``SEED``: seeds every generator.

Run: ``python benchmarks/learners.py``
"""

from __future__ import annotations

import json
import platform
import statistics
import time

import numpy as np

from hila.learners import QLearner

N_STATES = 100
N_ACTIONS = 4
SCALAR_UPDATES = 200_000
BATCH = 4096
BATCH_CALLS = 300
ACT_CALLS = 100_000
REPEATS = 7
SEED = 0


def make_learner() -> QLearner:
    return QLearner(N_STATES, N_ACTIONS, alpha=0.1, gamma=0.9, epsilon=0.1,
                    rng=np.random.default_rng(SEED))


def time_scalar_updates(data_rng: np.random.Generator) -> float:
    learner = make_learner()
    s = data_rng.integers(N_STATES, size=SCALAR_UPDATES).tolist()
    a = data_rng.integers(N_ACTIONS, size=SCALAR_UPDATES).tolist()
    r = data_rng.random(SCALAR_UPDATES).tolist()
    s_next = data_rng.integers(N_STATES, size=SCALAR_UPDATES).tolist()
    done = (data_rng.random(SCALAR_UPDATES) < 0.05).tolist()
    update = learner.update
    start = time.perf_counter()
    for i in range(SCALAR_UPDATES):
        update(s[i], a[i], r[i], s_next[i], done[i])
    elapsed = time.perf_counter() - start
    if learner.n_updates != SCALAR_UPDATES:
        raise RuntimeError("not every update ran")
    return SCALAR_UPDATES / elapsed


def time_batched_updates(data_rng: np.random.Generator) -> float:
    learner = make_learner()
    batches = [
        (
            data_rng.integers(N_STATES, size=BATCH),
            data_rng.integers(N_ACTIONS, size=BATCH),
            data_rng.random(BATCH),
            data_rng.integers(N_STATES, size=BATCH),
            data_rng.random(BATCH) < 0.05,
        )
        for _ in range(8)
    ]
    update = learner.update
    start = time.perf_counter()
    for i in range(BATCH_CALLS):
        update(*batches[i % 8])
    elapsed = time.perf_counter() - start
    return BATCH * BATCH_CALLS / elapsed


def time_act(data_rng: np.random.Generator) -> float:
    learner = make_learner()
    learner.Q[:] = data_rng.random(learner.Q.shape)
    states = data_rng.integers(N_STATES, size=ACT_CALLS).tolist()
    act = learner.act
    start = time.perf_counter()
    for s in states:
        act(s)
    elapsed = time.perf_counter() - start
    return ACT_CALLS / elapsed


def main() -> None:
    data_rng = np.random.default_rng(SEED + 1)
    results = {}
    for name, fn in [
        ("q_learning_scalar_updates_per_s", time_scalar_updates),
        ("q_learning_batched_agent_updates_per_s", time_batched_updates),
        ("q_learning_act_calls_per_s", time_act),
    ]:
        runs = [fn(data_rng) for _ in range(REPEATS)]
        results[name] = round(statistics.median(runs))
    print(json.dumps({
        "config": {
            "n_states": N_STATES, "n_actions": N_ACTIONS, "scalar_updates": SCALAR_UPDATES,
            "batch": BATCH, "batch_calls": BATCH_CALLS, "act_calls": ACT_CALLS,
            "repeats": REPEATS, "statistic": "median", "seed": SEED,
        },
        "results": results,
        "targets": {
            "q_learning_scalar_updates_per_s": 200_000,
            "q_learning_batched_agent_updates_per_s": 5_000_000,
        },
        "python": platform.python_version(),
        "numpy": np.__version__,
    }, indent=2))


if __name__ == "__main__":
    main()
