"""What a PPO team learns on a drill: train it, then watch its greedy play (issue 11, item 3).

    python benchmarks/ppo_behaviour.py --drill academy_1_vs_1 --world grf --timesteps 250000 \\
        --gif docs/figures/ppo_1v1_grf.gif

Trains the concurrent PPO team (``hila.coordination.ppo_team``; the throughput setup of
``--profile paper``, GRF's own with ``--setup grf``, or ``--setup scoring``, the PPO of
``--profile scoring`` with its deviations: frame skip 4, learning rate 3e-4, 8 minibatches,
discount 0.993 per frame) on the drill, in soccer2d's
default world (``--world classic``) or the GRF-modelled one (``--world grf``:
``calibrated=True`` with ``soccer2d.config.GRF_PHYSICS``), then plays ``--episodes``
greedy evaluation episodes and prints one JSON object: the outcomes, the mean episode
length, the share of steps each player owned the ball, the attackers' most used GRF
actions and where the ball was (mean x, metres, attacking +x). ``--gif`` films the
first evaluation episode.
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
import time
from pathlib import Path
from typing import Callable

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paper_repro.coordination_trial import WORLDS  # noqa: E402
from soccer2d.actions.grf import ACTION_NAMES  # noqa: E402


def parse(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--drill", default="academy_1_vs_1")
    ap.add_argument("--world", choices=sorted(WORLDS), default="grf")
    ap.add_argument("--timesteps", type=int, default=250_000)
    ap.add_argument("--setup", choices=("fast", "grf", "scoring"), default="fast")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--gif", default=None)
    a = ap.parse_args(argv)
    if a.timesteps < 1 or a.episodes < 1 or a.seed < 0:
        ap.error("--timesteps and --episodes must be >= 1, --seed >= 0")
    return a


def main(argv=None) -> int:
    a = parse(argv)
    import soccer2d
    from hila.coordination.ppo_config import FAST_NUM_ENVS, FAST_PPO, GRF_NUM_ENVS
    from hila.coordination.ppo_team import build_ppo_team

    import torch
    torch.set_num_threads(1)                            # as train_ppo: one core per process
    from paper_repro.coordination import SCORING_FRAME_SKIP, SCORING_PPO
    n_envs, kw = {"fast": (FAST_NUM_ENVS, dict(FAST_PPO)), "grf": (GRF_NUM_ENVS, {}),
                  "scoring": (FAST_NUM_ENVS, dict(SCORING_PPO))}[a.setup]
    skip = SCORING_FRAME_SKIP if a.setup == "scoring" else 1
    env_kwargs = {**WORLDS[a.world], **({"frame_skip": skip} if skip > 1 else {})}
    team = build_ppo_team("concurrent", a.drill, seed=np.random.SeedSequence(a.seed), obs="simple",
                          n_envs=n_envs, ppo_kwargs=kw, env_kwargs=env_kwargs or None)
    t0 = time.perf_counter()
    team.learn(a.timesteps)
    train_s = time.perf_counter() - t0

    def greedy(obs: np.ndarray) -> np.ndarray:          # (B, N, 115) -> (B, N) greedy actions
        out = np.zeros(obs.shape[:2], dtype=np.int64)
        for model, (p,) in zip(team.models, team.drives):
            n = team.players.index(p)
            out[:, n] = model.predict(np.ascontiguousarray(obs[:, n]), deterministic=True)[0]
        return out

    def held(env) -> Callable[[np.ndarray], np.ndarray]:
        """The greedy policy deciding every ``skip`` frames of each env's episode, as in training."""
        state = {"act": None}

        def policy(obs: np.ndarray) -> np.ndarray:
            new = greedy(obs)
            if state["act"] is None or skip == 1:
                state["act"] = new
            else:
                decide = env.state.step % skip == 0          # frames played in the episode so far
                state["act"][decide] = new[decide]
            return state["act"].copy()
        return policy

    E = a.episodes
    env = soccer2d.make_vec(a.drill, E, seed=1_000_000, obs="simple", **WORLDS[a.world])
    policy = held(env)
    obs, _ = env.reset()
    names = env.roster.names
    running = np.ones(E, dtype=bool)
    ret, length = np.zeros(E), np.zeros(E, dtype=np.int64)
    owned = collections.Counter()
    actions = collections.Counter()
    ball_x = []
    while running.any():
        act = policy(obs)
        actions.update(act[running].ravel().tolist())
        owned.update(env.state.ball_owner[running].tolist())
        ball_x.append(env.state.ball_pos[running, 0])
        obs, r, term, trunc, info = env.step(act)
        ret += np.where(running, r[:, 0], 0.0)
        length += running
        running &= ~(term | trunc)
    total = sum(owned.values())
    label = (lambda p: "free" if p < 0 else names[p])
    out = {"drill": a.drill, "world": a.world, "setup": a.setup, "timesteps": a.timesteps,
           "seed": a.seed, "train_seconds": round(train_s, 1), "episodes": E,
           "goal_for": float((ret > 0).mean()), "goal_against": float((ret < 0).mean()),
           "mean_length": float(length.mean()),
           "ball_owned_share": {label(p): round(c / total, 3) for p, c in owned.most_common()},
           "attacker_actions": {ACTION_NAMES[k]: round(c / sum(actions.values()), 3)
                                for k, c in actions.most_common(5)},
           "mean_ball_x": round(float(np.concatenate(ball_x).mean()), 2)}
    if a.gif:
        from soccer2d.render import record_episode
        film = soccer2d.make_vec(a.drill, 1, seed=1_000_000, obs="simple", autoreset=False,
                                 **WORLDS[a.world])
        rec = record_episode(film, held(film), 400, a.gif, every=4,
                             title=f"PPO {a.timesteps // 1000}k, {a.drill}, {a.world}")
        out["gif"] = {"path": str(rec["path"]), "steps": rec["steps"], "score": rec["score"].tolist()}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
