"""soccer2d's and hila's benchmark workloads, one per process; prints one JSON line.

    python benchmarks/ours.py --workload single_3v1 --seconds 2 --seed 0
    python benchmarks/ours.py --list

The record has the keys of ``benchmarks/_common.py`` (``peer`` is
``"soccer2d"``), the same shape the peers' ``bench_<peer>.py`` print, so
``compare.py`` can put them side by side.

How every workload counts (like with like with the peers):

* uniform random actions for every controlled player, drawn in blocks
  (``numpy.random.Generator.integers``) inside the timed part; bots for
  everyone else; episode ends and resets are included in the time (the
  native API auto-resets, the Gymnasium and PettingZoo loops call ``reset()``
  when an episode ends);
* ``steps`` are env-steps: for a batch, ``num_envs * step() calls``; for the
  learner workloads, updates (or HILA cycles); ``steps_per_s = steps / seconds``;
* two warm-up chunks run before the clock starts (numba compilation or cache
  loading is not timed); the clock runs for at least ``--seconds``;
* ``peak_rss_mib`` is the peak RSS of this whole process (Python, numpy, numba
  and the workload), ``getrusage``'s ``ru_maxrss``; the native-API workloads also
  give ``rss_before_env_mib`` (the RSS just before ``make_vec``, with soccer2d
  imported), so ``peak_rss_mib - rss_before_env_mib`` is what the envs and their
  compiled kernels add, and ``state_mib`` (the bytes of the world state); the
  batch workloads add ``traced_env_mib`` (:func:`traced_env_mib`, measured after
  the clock stops).

Workloads (``--list`` prints them):

========================  =====================================================================
single_3v1                ``make_vec("academy_3_vs_1", 1)``, 3 agents (LM, CM, RM), ``simple`` obs
single_11v11              ``make_vec("full_match", 1)``, 11 agents, ``simple`` obs
gym_3v1, gym_11v11        :class:`soccer2d.gym_env.Soccer2DEnv`, one player (as GRF's one
                          controlled player): 3 v 1 player 0 (LM), full match player 9 (CF)
pz_3v1, pz_11v11          :func:`soccer2d.parallel_env`, every default agent (3 / 11)
batch_b1 ... batch_b4096  ``make_vec("academy_3_vs_1", B)``, B in 1, 64, 1024, 4096
obs_raw, obs_simple,      one 3 v 1 env with that observation
obs_minimap, obs_tabular
grid_random               :class:`soccer2d.grid.GridSoccer` (Littman's 4 x 5), one game, random
grid_qlearning            one game, two :class:`hila.learners.QLearner` (act + update each step)
grid_qlearning_b64      64 games, the same two learners acting and updating on batches
q_scalar_updates          ``QLearner.update`` with Python scalars (``benchmarks/learners.py``)
q_batched_updates         batched ``QLearner.update`` of 4096 samples (agent-updates/s)
hila_cycle_11             HILA steps 2, 5, 6, 7 for 11 agents (``benchmarks/hila_cycle.py``)
========================  =====================================================================
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Callable

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import current_rss_mib, emit, record, timed_loop  # noqa: E402

PEER = "soccer2d"
#: Extra fields of the record, set by the workload builders.
EXTRA: dict = {}


def _version() -> str:
    try:
        from importlib.metadata import version
        return version("hila-soccer2d")
    except Exception:  # noqa: BLE001 - not installed as a distribution
        return "source"


# --- workload builders: each returns chunk() -> steps ---------------------------------------

def native(scenario: str, num_envs: int, seed: int, obs: str = "simple",
           block: int | None = None) -> Callable[[], int]:
    import soccer2d
    import soccer2d.env  # noqa: F401  (imported before the RSS reading, so it is not counted)
    EXTRA["rss_before_env_mib"] = round(current_rss_mib(), 2)
    env = soccer2d.make_vec(scenario, num_envs, seed=seed, obs=obs)
    env.reset()
    EXTRA["num_envs"] = num_envs
    EXTRA["state_mib"] = round(sum(a.nbytes for a in env.state.arrays().values()) / 2**20, 3)
    rng = np.random.default_rng(seed)
    n_act, shape = env.n_actions, (num_envs, env.n_agents)
    block = block or max(1, min(1000, 4096 // num_envs))
    step = env.step

    def chunk() -> int:
        acts = rng.integers(0, n_act, size=(block,) + shape)
        for i in range(block):
            step(acts[i])
        return block * num_envs
    return chunk


def traced_env_mib(num_envs: int, seed: int, steps: int = 20) -> float:
    """Peak of the memory a new 3 v 1 batch allocates (MiB, ``tracemalloc``) over ``steps`` steps.

    Untimed (tracing slows Python down): the arrays of the env itself (state,
    controls, packed constants) and of every step (observations, ``final_obs``,
    rewards, infos), not the interpreter or the compiled kernels.
    """
    import tracemalloc

    import soccer2d
    rng = np.random.default_rng(seed)
    tracemalloc.start()
    try:
        env = soccer2d.make_vec("academy_3_vs_1", num_envs, seed=seed)
        env.reset()
        for _ in range(steps):
            env.step(rng.integers(0, env.n_actions, size=(num_envs, env.n_agents)))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return peak / 2**20


def gym(scenario: str, player: int, seed: int, block: int = 500) -> Callable[[], int]:
    from soccer2d.gym_env import Soccer2DEnv
    env = Soccer2DEnv(scenario, controlled=(player,))
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    n = int(env.action_space.n)

    def chunk() -> int:
        acts = rng.integers(0, n, size=block)
        step, reset = env.step, env.reset
        for i in range(block):
            _, _, te, tr, _ = step(acts[i])
            if te or tr:
                reset()
        return block
    return chunk


def pettingzoo(scenario: str, seed: int, block: int = 500) -> Callable[[], int]:
    import soccer2d
    env = soccer2d.parallel_env(scenario)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    agents = list(env.possible_agents)
    n = [int(env.action_space(a).n) for a in agents]

    def chunk() -> int:
        acts = (rng.random((block, len(agents))) * np.array(n)).astype(np.int64)
        for i in range(block):
            _, _, te, tr, _ = env.step(dict(zip(agents, acts[i])))
            if not env.agents:
                env.reset()
        return block
    return chunk


def grid_random(seed: int, block: int = 2000) -> Callable[[], int]:
    from soccer2d.grid import GridSoccer
    env = GridSoccer(1)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)

    def chunk() -> int:
        acts = rng.integers(0, 5, size=(block, 1, 2))
        step = env.step
        for i in range(block):
            step(acts[i])
        return block
    return chunk


def grid_qlearning(seed: int, num_envs: int = 1) -> Callable[[], int]:
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from grid_qlearning import make_runner
    run = make_runner(num_envs=num_envs, seed=seed)
    block = 2000 if num_envs == 1 else max(1, 8192 // num_envs)

    def chunk() -> int:
        run(block)
        return block * num_envs
    return chunk


def q_updates(seed: int, batched: bool) -> Callable[[], int]:
    from learners import BATCH, BATCH_CALLS, SCALAR_UPDATES, time_batched_updates, time_scalar_updates
    data_rng = np.random.default_rng(seed)
    if batched:
        return lambda: (time_batched_updates(data_rng), BATCH * BATCH_CALLS)[1]
    return lambda: (time_scalar_updates(data_rng), SCALAR_UPDATES)[1]


def hila_cycle(seed: int, cycles: int = 500) -> Callable[[], int]:
    from hila_cycle import make_cycle_runner
    run = make_cycle_runner(n_agents=11, cycles=cycles, seed=seed)

    def chunk() -> int:
        run()
        return cycles
    return chunk


WORKLOADS: dict[str, Callable[[int], Callable[[], int]]] = {
    "single_3v1": lambda k: native("academy_3_vs_1", 1, k),
    "single_11v11": lambda k: native("full_match", 1, k),
    "gym_3v1": lambda k: gym("academy_3_vs_1", 0, k),
    "gym_11v11": lambda k: gym("full_match", 9, k),
    "pz_3v1": lambda k: pettingzoo("academy_3_vs_1", k),
    "pz_11v11": lambda k: pettingzoo("full_match", k, block=200),
    "batch_b1": lambda k: native("academy_3_vs_1", 1, k),
    "batch_b64": lambda k: native("academy_3_vs_1", 64, k),
    "batch_b1024": lambda k: native("academy_3_vs_1", 1024, k),
    "batch_b4096": lambda k: native("academy_3_vs_1", 4096, k, block=4),
    "obs_raw": lambda k: native("academy_3_vs_1", 1, k, obs="raw"),
    "obs_simple": lambda k: native("academy_3_vs_1", 1, k, obs="simple"),
    "obs_minimap": lambda k: native("academy_3_vs_1", 1, k, obs="minimap", block=100),
    "obs_tabular": lambda k: native("academy_3_vs_1", 1, k, obs="tabular"),
    "grid_random": grid_random,
    "grid_qlearning": lambda k: grid_qlearning(k, 1),
    "grid_qlearning_b64": lambda k: grid_qlearning(k, 64),
    "q_scalar_updates": lambda k: q_updates(k, False),
    "q_batched_updates": lambda k: q_updates(k, True),
    "hila_cycle_11": hila_cycle,
}


def run(workload: str, seconds: float, seed: int) -> dict:
    """Run one workload for ``seconds``; return its record."""
    if workload not in WORKLOADS:
        raise KeyError(f"unknown workload {workload!r}; known: {sorted(WORKLOADS)}")
    chunk = WORKLOADS[workload](seed)
    steps, elapsed = timed_loop(chunk, seconds)
    if workload.startswith("batch_"):
        EXTRA["traced_env_mib"] = round(traced_env_mib(EXTRA["num_envs"], seed), 3)
    from soccer2d._jit import COMPILED
    return record(PEER, workload, steps, elapsed, _version(), compiled=COMPILED, seed=seed, **EXTRA)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workload", help="a workload name (see --list)")
    ap.add_argument("--seconds", type=float, default=2.0, help="timed seconds (after warm-up)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--list", action="store_true", help="print the workload names and exit")
    args = ap.parse_args(argv)
    if args.list:
        print("\n".join(WORKLOADS))
        return
    if not args.workload:
        ap.error("--workload is required (or --list)")
    if args.workload not in WORKLOADS:
        ap.error(f"unknown workload {args.workload!r}; known: {', '.join(WORKLOADS)}")
    if args.seconds <= 0:
        ap.error("--seconds must be > 0")
    emit(run(args.workload, args.seconds, args.seed))


if __name__ == "__main__":
    main()
