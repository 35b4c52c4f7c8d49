"""Google Research Football (``gfootball`` 2.10.2), one env, one controlled player, random actions.

Run in the GRF venv (``setup_grf.sh``)::

    benchmarks/peers/grf/venv/bin/python benchmarks/peers/bench_grf.py \\
        --workload academy_3_vs_1_with_keeper --seconds 3 --seed 0

Workloads
---------
academy_3_vs_1_with_keeper, 11_vs_11_easy_stochastic
    ``gfootball.env.create_environment(env_name=NAME,
    representation="simple115v2", rewards="scoring", render=False,
    number_of_left_players_agent_controls=1,
    other_config_options={"game_engine_random_seed": K})``. The controlled
    player takes a uniform random action among the 19 of the default action
    set, drawn from a seeded ``numpy.random.Generator``; the built-in AI plays
    everyone else. The env is reset when an episode ends (old gym API:
    ``step`` returns ``(obs, reward, done, info)``).

One ``env.step`` counts as one env step. GRF's engine runs in this process, so
the peak RSS is the env's memory.

Uses only gfootball (and its gym 0.21), numpy and the standard library; the peer
is imported after the arguments are checked, so a bad argument fails fast in any
python.
"""

from __future__ import annotations

import sys
from importlib import metadata

import bench_common

PEER = "grf"
WORKLOADS = ("academy_3_vs_1_with_keeper", "11_vs_11_easy_stochastic")


def make_grf(name: str, seed: int):
    """One GRF env on scenario ``name`` stepped with uniform random actions."""
    import gfootball.env as football_env
    import numpy as np

    env = football_env.create_environment(
        env_name=name, representation="simple115v2", rewards="scoring", render=False,
        number_of_left_players_agent_controls=1,
        other_config_options={"game_engine_random_seed": seed},
    )
    env.reset()
    rng = np.random.default_rng(seed)
    n_actions = int(env.action_space.n)

    def step() -> int:
        _, _, done, _ = env.step(int(rng.integers(n_actions)))
        if done:
            env.reset()
        return 1

    return step


def main(argv=None) -> int:
    args = bench_common.parse_args(PEER, WORKLOADS, argv)
    record = bench_common.bench(PEER, args.workload, args.seconds,
                                lambda: make_grf(args.workload, args.seed),
                                metadata.version("gfootball"))
    bench_common.emit(record)
    return 0


if __name__ == "__main__":
    sys.exit(main())
