"""PettingZoo MPE ``simple_spread_v3`` (package ``mpe2``), parallel API, random actions.

Run in the MPE venv (``setup_mpe.sh``)::

    benchmarks/peers/mpe/venv/bin/python benchmarks/peers/bench_mpe.py \\
        --workload simple_spread_v3 --seconds 3 --seed 0

Workloads
---------
simple_spread_v3
    ``mpe2.simple_spread_v3.parallel_env()`` with its defaults (3 agents, 3
    landmarks, 25 cycles, discrete actions). Every live agent takes a uniform
    random action from a seeded ``numpy.random.Generator``; when every agent is
    terminated or truncated the env is reset (``reset(seed=...)`` once, then
    unseeded resets continue the env's own generator).

One ``env.step`` (all agents move) counts as one env step.

Uses only PettingZoo, mpe2, numpy and the standard library; the peer is imported
after the arguments are checked, so a bad argument fails fast in any python.
"""

from __future__ import annotations

import sys
from importlib import metadata

import bench_common

PEER = "mpe"
WORKLOADS = ("simple_spread_v3",)


def make_simple_spread(seed: int):
    """Random play on ``simple_spread_v3``, reset when all agents are done."""
    import numpy as np
    from mpe2 import simple_spread_v3

    env = simple_spread_v3.parallel_env()
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    n_actions = {agent: int(env.action_space(agent).n) for agent in env.possible_agents}

    def step() -> int:
        actions = {agent: int(rng.integers(n_actions[agent])) for agent in env.agents}
        _, _, terminations, truncations, _ = env.step(actions)
        if not env.agents or all(terminations[a] or truncations[a] for a in terminations):
            env.reset()
        return 1

    return step


def main(argv=None) -> int:
    args = bench_common.parse_args(PEER, WORKLOADS, argv)
    version = f"pettingzoo {metadata.version('pettingzoo')}, mpe2 {metadata.version('mpe2')}"
    record = bench_common.bench(PEER, args.workload, args.seconds,
                                lambda: make_simple_spread(args.seed), version)
    bench_common.emit(record)
    return 0


if __name__ == "__main__":
    sys.exit(main())
