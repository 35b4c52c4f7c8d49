"""Train a team on a soccer2d batch and evaluate it, as the coordination paper's Tables 2-5.

Bootstrapping with soccer2d's same-step auto-reset: the observation ``step``
returns for an env that just ended is the first one of its *next* episode, so
the transition is learnt with the true last observation ``info["final_obs"]``
(:func:`successor_obs`). A terminated episode (goal, ball out) does not
bootstrap; a truncated one (time limit) does, from that last observation: the
tabular state holds no clock, so the time limit is not part of the task
(partial-episode bootstrapping, Pardo et al. 2018).
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np
import soccer2d

from hila.coordination.team import Team, team_reward

__all__ = ["successor_obs", "train", "evaluate", "EVAL_EPISODES"]

#: Episodes per evaluation in the coordination paper's Tables 2-5 ("Iterations 200").
EVAL_EPISODES = 200


def successor_obs(next_obs: np.ndarray, info: dict) -> np.ndarray:
    """The true successor observation of each env: ``info["final_obs"]`` where it ended.

    Parameters
    ----------
    next_obs : array, shape (B, N)
        Observation returned by ``env.step`` (auto-reset rows start a new episode).
    info : dict
        ``env.step``'s info, with ``"done"`` (B,) and, when any env ended, ``"final_obs"`` (B, N).

    Returns
    -------
    numpy.ndarray, shape (B, N)
    """
    done = np.asarray(info["done"], dtype=bool)
    if not done.any():
        return next_obs
    out = np.array(next_obs, copy=True)
    out[done] = np.asarray(info["final_obs"])[done]
    return out


def _scoring(goal: np.ndarray, team: int) -> np.ndarray:
    """+1 where the team scored this step, -1 where the other team did, else 0."""
    return np.where(goal == team, 1.0, np.where(goal >= 0, -1.0, 0.0))


def _check_steps(name: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


def train(team: Team, env: soccer2d.VecEnv, steps: int, *,
          seed: Optional[int] = None) -> dict[str, np.ndarray]:
    """Run ``steps`` batched env steps, updating the team after each.

    Off-policy learners: act, step, update, act. On-policy (SARSA): the next
    actions are chosen on the successor observations before the update; envs
    that auto-reset then act again on their new first observation.

    Parameters
    ----------
    team : Team
    env : soccer2d.VecEnv
        Built by ``team.make_env(...)`` (tabular obs, the team's players controlled).
    steps : int
        Number of ``env.step`` calls; ``steps * env.num_envs`` timesteps.
    seed : int, optional
        Passed to ``env.reset(seed=...)`` (default: the env's own seed).

    Returns
    -------
    dict of numpy.ndarray, each of shape (E,) for the E episodes that ended
        ``timestep``: timesteps of this call (env steps summed over the batch,
        the paper's and Stable-Baselines' count) when the episode ended;
        ``returns``: sum of the team reward (with checkpoint rewards if the env
        pays them); ``scoring``: the goal difference in {-1, 0, 1}; ``env``:
        batch row; ``length``: env steps in the episode.
    """
    team.check_env(env)
    steps = _check_steps("steps", steps)
    B, N = env.num_envs, env.n_agents
    side = int(env.agent_team[0])
    obs, _ = env.reset(seed=seed)
    ret, score, length = np.zeros(B), np.zeros(B), np.zeros(B, dtype=np.int64)
    rows: dict[str, list] = {"timestep": [], "returns": [], "scoring": [], "env": [], "length": []}
    actions = team.act(obs)
    for t in range(steps):
        next_obs, rewards, terminated, _truncated, info = env.step(actions)
        succ = successor_obs(next_obs, info)
        done = info["done"]
        if team.on_policy:
            next_actions = team.act(succ)
            team.update(obs, actions, rewards, succ, terminated, next_actions)
            if done.any():
                next_actions[done] = team.act(next_obs[done])
        else:
            team.update(obs, actions, rewards, succ, terminated)
            next_actions = team.act(next_obs)
        ret += team_reward(rewards, N)
        score += _scoring(info["goal"], side)
        length += 1
        if done.any():
            idx = np.flatnonzero(done)
            rows["timestep"].append(np.full(idx.size, (t + 1) * B, dtype=np.int64))
            rows["returns"].append(ret[idx])
            rows["scoring"].append(score[idx])
            rows["env"].append(idx)
            rows["length"].append(length[idx])
            ret[idx], score[idx], length[idx] = 0.0, 0.0, 0
        obs, actions = next_obs, next_actions
    dtypes = {"timestep": np.int64, "returns": np.float64, "scoring": np.float64, "env": np.int64,
              "length": np.int64}
    return {k: (np.concatenate(v).astype(dtypes[k]) if v else np.zeros(0, dtype=dtypes[k]))
            for k, v in rows.items()}


def evaluate(team: Team, scenario: Optional[str] = None, episodes: int = EVAL_EPISODES, seed: int = 0, *,
             explore: bool = False, batch_size: int = 200, **env_kwargs: Any) -> dict[str, Any]:
    """Mean, std, max and min of the scoring return over ``episodes`` episodes.

    Episode ``e`` is the first episode of an env reset with seed ``seed + e``
    (batches of ``batch_size``), so every episode counts once whatever its
    length, and the same seed gives the same episodes to any team. The team acts
    greedily unless ``explore`` (ties are still broken with the learners' rngs,
    so evaluating advances them). No learning happens.

    Parameters
    ----------
    team : Team
    scenario : str, optional
        Default ``team.scenario``.
    episodes : int
        Default 200, the paper's Tables 2-5.
    seed : int
    explore : bool
    batch_size : int
    **env_kwargs
        Extra :func:`soccer2d.make_vec` arguments (rewards stay ``"scoring"`` unless given).

    Returns
    -------
    dict
        ``mean``, ``std`` (population, ``ddof=0``: this reproduces the paper's
        Tables 2-5 from their means), ``max``, ``min`` (floats), ``episodes`` (int)
        and ``returns`` (float64 array, shape (episodes,)).
    """
    episodes = _check_steps("episodes", episodes)
    batch_size = _check_steps("batch_size", batch_size)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    scenario = team.scenario if scenario is None else scenario
    if scenario != team.scenario:
        raise ValueError(f"team was built for {team.scenario!r}, not {scenario!r}")
    returns = np.zeros(episodes)
    for start in range(0, episodes, batch_size):
        B = min(batch_size, episodes - start)
        env = team.make_env(B, seed=int(seed) + start, **env_kwargs)
        obs, _ = env.reset()
        N, ret = env.n_agents, np.zeros(B)
        running = np.ones(B, dtype=bool)
        while running.any():
            obs, rewards, _term, _trunc, info = env.step(team.act(obs, explore=explore))
            ret += np.where(running, team_reward(rewards, N), 0.0)
            running &= ~info["done"]
        returns[start:start + B] = ret
    return {"mean": float(returns.mean()), "std": float(returns.std()), "max": float(returns.max()),
            "min": float(returns.min()), "episodes": episodes, "returns": returns}
