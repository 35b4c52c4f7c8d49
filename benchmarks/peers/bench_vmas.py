"""VMAS ``football`` 3v3 on the CPU, one torch thread, uniform random continuous actions.

Run in the VMAS venv (``setup_vmas.sh``)::

    benchmarks/peers/vmas/venv/bin/python benchmarks/peers/bench_vmas.py \\
        --workload football_b4096 --seconds 3 --seed 0

Workloads
---------
football_b1, football_b64, football_b1024, football_b4096
    ``vmas.make_env(scenario="football", num_envs=B, device="cpu",
    continuous_actions=True, seed=K, max_steps=MAX_STEPS, n_blue_agents=3,
    n_red_agents=3, ai_red_agents=True, ai_blue_agents=False)``: three
    controlled blue agents against VMAS's scripted red AI, ``B`` envs in one
    batch. Each blue agent's action is drawn uniformly in its ``Box`` action
    space (``[-1, 1]^2``) from a seeded ``torch.Generator``.

VMAS does not reset by itself. After each step the envs that are done (a goal,
or ``MAX_STEPS`` steps: VMAS's own horizon is infinite and random play almost
never scores, so without one no reset would ever be timed) are reset inside the
timed loop: ``env.reset()`` if every env is done, else ``env.reset_at(i)`` for
each done ``i``. One ``env.step`` on a batch of ``B`` counts ``B`` env steps.
``torch.set_num_threads(1)`` is set before VMAS is imported.

Uses only torch, VMAS and the standard library; the peer is imported after the
arguments are checked, so a bad argument fails fast in any python.
"""

from __future__ import annotations

import sys
from importlib import metadata

import bench_common

PEER = "vmas"
BATCHES = {"football_b1": 1, "football_b64": 64, "football_b1024": 1024, "football_b4096": 4096}
WORKLOADS = tuple(BATCHES)
#: Horizon given to VMAS so that truncations (and resets) happen in the timed run.
MAX_STEPS = 500


def make_football(num_envs: int, seed: int):
    """A batch of ``num_envs`` football 3v3 envs stepped with uniform random actions."""
    import torch

    torch.set_num_threads(1)
    import vmas

    env = vmas.make_env(scenario="football", num_envs=num_envs, device="cpu",
                        continuous_actions=True, seed=seed, max_steps=MAX_STEPS,
                        n_blue_agents=3, n_red_agents=3, ai_red_agents=True, ai_blue_agents=False)
    gen = torch.Generator().manual_seed(seed)
    lows = [torch.as_tensor(space.low) for space in env.action_space]
    spans = [torch.as_tensor(space.high) - low for space, low in zip(env.action_space, lows)]
    shapes = [(num_envs, *space.shape) for space in env.action_space]

    def step() -> int:
        actions = [low + span * torch.rand(shape, generator=gen)
                   for low, span, shape in zip(lows, spans, shapes)]
        _, _, dones, _ = env.step(actions)
        if bool(dones.any()):
            if bool(dones.all()):
                env.reset(return_observations=False)
            else:
                for i in torch.nonzero(dones).flatten().tolist():
                    env.reset_at(i, return_observations=False)
        return num_envs

    return step


def main(argv=None) -> int:
    args = bench_common.parse_args(PEER, WORKLOADS, argv)
    version = f"vmas {metadata.version('vmas')}, torch {metadata.version('torch')}"
    record = bench_common.bench(PEER, args.workload, args.seconds,
                                lambda: make_football(BATCHES[args.workload], args.seed), version)
    bench_common.emit(record)
    return 0


if __name__ == "__main__":
    sys.exit(main())
