"""A layered option team: the ball holder picks an option, improved over the bots by Monte Carlo.

HILA's layered learning (section 4) on the coordination drills, this library's addition:

* layer 1, individual skills: soccer2d's skills (``action_mode="skills"``), scripted, and
  the ``bot`` skill (``bot_skill=True``: play this step as the bots would);
* layer 2, the decision: whenever a controlled attacker owns the ball he picks one of
  :data:`OPTIONS` (bot, the three shots, dribbles ahead and diagonally ahead, a ground
  pass to each teammate) and keeps it for ``decision_steps`` steps or until he no longer
  owns the ball; everyone else plays as the bots. The decision state is the holder's
  (x-zone, y-zone, pressure) of soccer2d's ``tabular`` state (:func:`holder_state`,
  100 states; for a holder the possession and ball-direction features are constant).

Learning is approximate policy iteration that starts from the bots (every state: ``bot``):
a round plays ``frames`` env frames with the current policy, a uniformly random option
instead with probability ``explore`` at each decision, credits each (state, option) an
episode chose with that episode's scoring return G in {-1, 0, 1} (first-visit Monte Carlo,
undiscounted: all rewards come at the end; once per episode, so that the samples are
independent), then applies :func:`improve_policy`. Because the step only
changes a state's option when the new one is better by a lower confidence bound, each
round keeps the bots wherever the evidence is thin.
"""

from __future__ import annotations

import time
from typing import Any, Optional

import numpy as np

from soccer2d.observations import N_BALL_DIR, N_POSSESSION, N_PRESSURE, N_X, N_Y

__all__ = ["OPTIONS", "N_HOLDER_STATES", "improve_policy", "holder_state", "option_skills",
           "collect", "evaluate_options", "train_option_team"]

#: The holder's options: names of soccer2d skills (``soccer2d.skills``), ``pass_k`` for each
#: teammate k (roster order, himself excluded) appended by :func:`option_skills`.
OPTIONS = ("bot", "shoot_centre", "shoot_near_post", "shoot_far_post", "dribble_0",
           "dribble_45", "dribble_315")
_FIXED_SKILL = {"shoot_centre": 11, "shoot_near_post": 12, "shoot_far_post": 13, "dribble_0": 3,
                "dribble_45": 4, "dribble_315": 10}
_FIRST_PASS = 14
#: Decision states: x-zone x y-zone x pressure of the holder.
N_HOLDER_STATES = N_X * N_Y * N_PRESSURE


def improve_policy(total: np.ndarray, total_sq: np.ndarray, count: np.ndarray, policy: np.ndarray,
                   *, z: float = 3.0, min_count: int = 50) -> np.ndarray:
    """One conservative Monte Carlo policy-improvement step over options.

        Q(s, o)   = total / count                  (mean return after choosing o in s)
        sd(s, o)  = sqrt(total_sq / count - Q^2)
        LCB(s, o) = Q(s, o) - z sd(s, o) / sqrt(count)     (-inf if count < min_count)
        pi'(s)    = argmax_o LCB(s, o)  if  max_o LCB(s, o) > Q(s, pi(s)),  else pi(s)

    Parameters
    ----------
    total, total_sq, count : float arrays (S, O)
        Sums of the returns that followed each (state, option), of their squares, and how many.
    policy : int array (S,)
        The current option of each state.
    z : float > 0
        Width of the bound in standard errors.
    min_count : int >= 2
        Fewest samples an option needs to be considered.

    Returns
    -------
    int array (S,): the improved policy (a new array).
    """
    total, total_sq, count, policy = _checked_stats(total, total_sq, count, policy, z, min_count)
    n = np.maximum(count, 1.0)
    q = total / n
    sd = np.sqrt(np.maximum(total_sq / n - q * q, 0.0))
    lcb = np.where(count >= min_count, q - z * sd / np.sqrt(n), -np.inf)
    best = lcb.argmax(axis=1)
    rows = np.arange(policy.size)
    better = lcb[rows, best] > q[rows, policy]
    return np.where(better, best, policy).astype(policy.dtype)


def _checked_stats(total, total_sq, count, policy, z, min_count):
    """:func:`improve_policy`'s arguments as arrays, or ValueError saying what is allowed."""
    total, total_sq, count = (np.asarray(x, dtype=np.float64) for x in (total, total_sq, count))
    policy = np.asarray(policy)
    if total.ndim != 2 or total.shape != total_sq.shape or total.shape != count.shape:
        raise ValueError(f"total, total_sq and count must be (S, O) arrays of one shape, got "
                         f"{total.shape}, {total_sq.shape}, {count.shape}")
    S, O = total.shape
    if policy.shape != (S,) or policy.dtype.kind not in "iu" or policy.size and (
            policy.min() < 0 or policy.max() >= O):
        raise ValueError(f"policy must be an int array ({S},) of options in [0, {O}), got "
                         f"{policy.dtype} {policy.shape}")
    if np.any(count < 0) or not np.all(np.isfinite(total)) or not np.all(np.isfinite(total_sq)):
        raise ValueError("count must be >= 0 and total, total_sq finite")
    if isinstance(z, bool) or not isinstance(z, (int, float)) or not z > 0:
        raise ValueError(f"z must be a number > 0, got {z!r}")
    if isinstance(min_count, bool) or not isinstance(min_count, (int, np.integer)) or min_count < 2:
        raise ValueError(f"min_count must be an integer >= 2, got {min_count!r}")
    return total, total_sq, count, policy


def holder_state(tabular: np.ndarray) -> np.ndarray:
    """The decision state (x-zone * N_Y + y-zone) * N_PRESSURE + pressure of soccer2d's tabular ints."""
    t = np.asarray(tabular, dtype=np.int64) // N_BALL_DIR
    pressure = t % N_PRESSURE
    xy = t // (N_PRESSURE * N_POSSESSION)
    return xy * N_PRESSURE + pressure


def option_skills(n_teammates: int) -> tuple[tuple[str, ...], np.ndarray]:
    """Option names and the skill index of each for a holder with ``n_teammates`` teammates;
    ``bot`` gets -1 (played as the env's last skill index, ``bot_skill=True``)."""
    names = OPTIONS + tuple(f"pass_{k}" for k in range(n_teammates))
    idx = [-1] + [_FIXED_SKILL[n] for n in OPTIONS[1:]] + [_FIRST_PASS + k for k in range(n_teammates)]
    return names, np.array(idx, dtype=np.int64)


def _env(drill: str, n: int, seed: int, env_kwargs: Optional[dict]) -> Any:
    import soccer2d
    return soccer2d.make_vec(drill, n, seed=seed, obs="tabular", action_mode="skills", bot_skill=True,
                             rewards="scoring", **(env_kwargs or {}))


def _holder_column(owner: np.ndarray, controlled: np.ndarray) -> np.ndarray:
    col = np.full(owner.shape[0], -1, dtype=np.int64)
    for n, p in enumerate(controlled.tolist()):
        col[owner == p] = n
    return col


class _Driver:
    """The per-step bookkeeping of the holders' options over a batch (shared by training and
    evaluation): which agent's option is running in each env, and since when."""

    def __init__(self, env: Any, decision_steps: int) -> None:
        self.env, self.K = env, int(decision_steps)
        B, N = env.num_envs, env.n_agents
        self.bot = int(env.n_actions[0]) - 1
        _, skills = option_skills(N - 1)
        self.skills = np.where(skills < 0, self.bot, skills)
        self.option = np.zeros(B, dtype=np.int64)
        self.age = np.zeros(B, dtype=np.int64)
        self.col = np.full(B, -1, dtype=np.int64)

    def decide(self, obs: np.ndarray, choose) -> tuple[np.ndarray, np.ndarray]:
        """Envs that decide now and their states; ``choose(states) -> options`` is applied."""
        hc = _holder_column(self.env.state.ball_owner, self.env.controlled)
        idx = np.flatnonzero((hc >= 0) & ((hc != self.col) | (self.age >= self.K)))
        s = holder_state(obs[idx, hc[idx]])
        if idx.size:
            self.option[idx], self.age[idx], self.col[idx] = choose(s), 0, hc[idx]
        self.col[hc < 0] = -1
        return idx, s

    def actions(self) -> np.ndarray:
        B, N = self.env.num_envs, self.env.n_agents
        a = np.full((B, N), self.bot, dtype=np.int64)
        has = np.flatnonzero(self.col >= 0)
        a[has, self.col[has]] = self.skills[self.option[has]]
        return a

    def stepped(self, done: np.ndarray) -> None:
        self.age += 1
        self.col[done] = -1


def collect(env: Any, policy: np.ndarray, rng: np.random.Generator, *, explore: float,
            decision_steps: int, steps: int) -> dict:
    """Play ``steps`` batched steps; sums of the episode returns after each (state, option).

    Returns ``{"total", "total_sq", "count"}`` (S, O) over the first decision of each
    (state, option) in each episode that ended within the steps, and ``"returns"`` (their
    scoring returns, in order of ending).
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator")
    drv = _Driver(env, decision_steps)
    O = drv.skills.size
    B = env.num_envs
    obs, _ = env.reset(seed=int(rng.integers(2 ** 31)))
    episode = np.arange(B)
    next_episode, ret = B, np.zeros(B)
    dec_ep, dec_s, dec_o, ended_ep, ended_ret = [], [], [], [], []

    def choose(s):
        o = policy[s].copy()
        dev = rng.random(s.size) < explore
        o[dev] = rng.integers(0, O, int(dev.sum()))
        return o

    for _ in range(int(steps)):
        idx, s = drv.decide(obs, choose)
        if idx.size:
            dec_ep.append(episode[idx])
            dec_s.append(s)
            dec_o.append(drv.option[idx].copy())
        obs, r, term, trunc, _info = env.step(drv.actions())
        ret += r[:, 0]
        done = term | trunc
        if done.any():
            d = np.flatnonzero(done)
            ended_ep.append(episode[d])
            ended_ret.append(ret[d].copy())
            ret[d] = 0.0
            episode[d] = next_episode + np.arange(d.size)
            next_episode += d.size
        drv.stepped(done)
    G = np.full(next_episode, np.nan)
    if ended_ep:
        G[np.concatenate(ended_ep)] = np.concatenate(ended_ret)
    out = {k: np.zeros((N_HOLDER_STATES, O)) for k in ("total", "total_sq", "count")}
    if dec_ep:
        e, s, o = (np.concatenate(x) for x in (dec_ep, dec_s, dec_o))
        # first visit: an episode counts once per (state, option), so that the samples
        # behind a mean are independent episodes and its standard error is honest
        _, first = np.unique((e * N_HOLDER_STATES + s) * O + o, return_index=True)
        e, s, o = e[first], s[first], o[first]
        g = G[e]
        keep = np.isfinite(g)
        np.add.at(out["total"], (s[keep], o[keep]), g[keep])
        np.add.at(out["total_sq"], (s[keep], o[keep]), g[keep] ** 2)
        np.add.at(out["count"], (s[keep], o[keep]), 1.0)
    out["returns"] = np.concatenate(ended_ret) if ended_ret else np.zeros(0)
    return out


def evaluate_options(drill: str, policy: np.ndarray, *, episodes: int, seed: int,
                     decision_steps: int, env_kwargs: Optional[dict] = None) -> np.ndarray:
    """Scoring returns of the greedy option policy; episode e is the first episode of the env
    seeded ``seed + e`` (the starts of ``paper_repro.coordination_trial.evaluate_bots``)."""
    env = _env(drill, int(episodes), int(seed), env_kwargs)
    obs, _ = env.reset()
    drv = _Driver(env, decision_steps)
    out, running = np.zeros(episodes), np.ones(episodes, dtype=bool)
    while running.any():
        drv.decide(obs, lambda s: policy[s])
        obs, r, term, trunc, _info = env.step(drv.actions())
        out += np.where(running, r[:, 0], 0.0)
        done = term | trunc
        running &= ~done
        drv.stepped(done)
    return out


def train_option_team(drill: str, *, seed: int, rounds: int = 2, frames: int = 3_000_000,
                      n_envs: int = 512, decision_steps: int = 8, explore: float = 0.2, z: float = 3.0,
                      min_count: int = 50, eval_episodes: int = 200, eval_seed: int = 1_000_000,
                      env_kwargs: Optional[dict] = None) -> dict:
    """Train the option policy from the bots for ``rounds`` rounds of ``frames`` env frames each,
    then evaluate it greedily.

    Returns the coordination record (``curve_t``: frames at the end of each round;
    ``curve_reward``: mean scoring return of its training episodes; ``eval_returns``; ...)
    plus ``policy`` (option index per decision state), ``options`` (their names) and
    ``changed`` (states whose option a round changed).
    """
    for name, v, lo in (("rounds", rounds, 1), ("frames", frames, 1), ("n_envs", n_envs, 1),
                        ("decision_steps", decision_steps, 1), ("eval_episodes", eval_episodes, 1),
                        ("seed", seed, 0), ("eval_seed", eval_seed, 0)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise ValueError(f"{name} must be an integer >= {lo}, got {v!r}")
    if isinstance(explore, bool) or not isinstance(explore, (int, float)) or not 0 <= explore <= 1:
        raise ValueError(f"explore must be a probability in [0, 1], got {explore!r}")
    rng = np.random.default_rng(seed)
    env = _env(drill, int(n_envs), int(seed), env_kwargs)
    names, _ = option_skills(env.n_agents - 1)
    policy = np.zeros(N_HOLDER_STATES, dtype=np.int64)
    steps = max(1, int(frames) // int(n_envs))
    curve_t, curve_reward, changed = [], [], []
    t0 = time.perf_counter()
    for k in range(int(rounds)):
        got = collect(env, policy, rng, explore=explore, decision_steps=decision_steps, steps=steps)
        new = improve_policy(got["total"], got["total_sq"], got["count"], policy, z=z,
                             min_count=min_count)
        changed.append(int((new != policy).sum()))
        policy = new
        curve_t.append((k + 1) * steps * int(n_envs))
        curve_reward.append(float(got["returns"].mean()) if got["returns"].size else None)
    seconds = time.perf_counter() - t0
    returns = evaluate_options(drill, policy, episodes=eval_episodes, seed=eval_seed,
                               decision_steps=decision_steps, env_kwargs=env_kwargs)
    return {"curve_t": curve_t, "curve_reward": curve_reward, "player_curves": {},
            "eval_returns": [float(x) for x in returns], "timesteps": curve_t[-1],
            "train_seconds": seconds, "timesteps_per_s": curve_t[-1] / max(seconds, 1e-9),
            "obs": "tabular", "learner": "options", "policy": policy.tolist(), "options": list(names),
            "changed": changed}
