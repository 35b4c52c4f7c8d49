"""OpenSpiel ``markov_soccer`` (Littman's 4x5 grid), random play and tabular Q-learning.

Run in the OpenSpiel venv (``setup_openspiel.sh``)::

    benchmarks/peers/openspiel/venv/bin/python benchmarks/peers/bench_openspiel.py \\
        --workload markov_soccer_random --seconds 3 --seed 0

Workloads
---------
markov_soccer_random
    ``open_spiel.python.rl_environment.Environment("markov_soccer")``; both
    players pick a uniform random legal action from a seeded
    ``numpy.random.Generator``; the env is reset when an episode ends.
markov_soccer_qlearning
    Two ``tabular_qlearner.QLearner``s (OpenSpiel's defaults: step size 0.1,
    epsilon-greedy 0.2, discount 1.0) play and learn against each other; each
    env step is one ``agent.step`` per player (act and learn) and one
    ``env.step``. At the end of an episode both learners see the terminal step
    and the env is reset. The figure is env steps per second.

One ``env.step`` (a joint move of both players; chance nodes are resolved inside
it) counts as one env step. ``QLearner`` draws from numpy's global generator (it
takes no rng), so this script seeds it with ``--seed``.

Uses only OpenSpiel, numpy and the standard library; the peer is imported after
the arguments are checked, so a bad argument fails fast in any python.
"""

from __future__ import annotations

import sys
from importlib import metadata

import bench_common

PEER = "openspiel"
GAME = "markov_soccer"
WORKLOADS = ("markov_soccer_random", "markov_soccer_qlearning")


def make_random(seed: int):
    """Random play: both players choose uniformly among their legal actions."""
    import numpy as np
    from open_spiel.python import rl_environment

    env = rl_environment.Environment(GAME)
    env.seed(seed)  # the sampler of chance outcomes
    rng = np.random.default_rng(seed)
    players = range(env.num_players)
    state = {"ts": env.reset()}

    def step() -> int:
        ts = state["ts"]
        legal = ts.observations["legal_actions"]
        actions = [legal[p][rng.integers(len(legal[p]))] for p in players]
        ts = env.step(actions)
        state["ts"] = env.reset() if ts.last() else ts
        return 1

    return step


def make_qlearning(seed: int):
    """Two ``QLearner``s learning against each other (self-play, independent learners)."""
    import numpy as np
    from open_spiel.python import rl_environment
    from open_spiel.python.algorithms import tabular_qlearner

    np.random.seed(seed)  # QLearner samples from numpy's global generator; it takes no rng
    env = rl_environment.Environment(GAME)
    env.seed(seed)  # the sampler of chance outcomes
    num_actions = env.action_spec()["num_actions"]
    agents = [tabular_qlearner.QLearner(player_id=p, num_actions=num_actions)
              for p in range(env.num_players)]
    state = {"ts": env.reset()}

    def step() -> int:
        ts = state["ts"]
        actions = [agent.step(ts).action for agent in agents]
        ts = env.step(actions)
        if ts.last():
            for agent in agents:
                agent.step(ts)  # the terminal update
            ts = env.reset()
        state["ts"] = ts
        return 1

    return step


MAKERS = {"markov_soccer_random": make_random, "markov_soccer_qlearning": make_qlearning}


def main(argv=None) -> int:
    args = bench_common.parse_args(PEER, WORKLOADS, argv)
    record = bench_common.bench(PEER, args.workload, args.seconds,
                                lambda: MAKERS[args.workload](args.seed),
                                metadata.version("open_spiel"))
    bench_common.emit(record)
    return 0


if __name__ == "__main__":
    sys.exit(main())
