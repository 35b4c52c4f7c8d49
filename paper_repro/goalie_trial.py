"""One learning stream of the HILA goalie (section 4.1 "Goaltending", steps (1)-(5)).

A *learning cycle* is one ``goalie_drill`` episode:

(1) ``env.reset``: the forwards are placed at random 14-35 m from the goal, one
    on the ball; the goalie is at his home position (1 m off his line).
(2) The forwards dribble and shoot with the scripted layer-1 skill of
    :mod:`soccer2d.bots`, tilted by their *shooting habit* (below).
(3) At the start of the cycle the goalie chooses one of the four geometric
    strategies of :mod:`soccer2d.goalkeeping` from his learning automaton's
    present probabilities ``probs[s]`` and holds it for the whole episode
    (``strategy_controls(..., react=True)``: the positioning is the strategy,
    the reaction to a shot on target is the same for all four). PREDICT
    aims at ``predicted_y`` of the forward now on the ball (while the ball is
    free: of the last forward who had it), from the goalie's habit statistics
    (:class:`hila.habits.ShotHabits`, updated after every observed shot).
(4) ``R = +1`` for a catch, ``-1`` for a goal, ``0`` otherwise (a miss, the
    ball out, the 20 s time limit).
(5) ``r = W R`` with the HILA weight of the single goalie, ``W = 1``
    (:func:`hila.cycle.step5_weights` on H(0), H'(0) of one agent), then the
    L_R-P / L_R-I update of :class:`hila.learners.LearningAutomaton`.

Batching: ``n_envs`` episodes run side by side in one ``VecEnv``; the learning
is still one sequential stream: each finished episode is one cycle, in
completion order (envs finishing in the same step in env order), the
automaton is updated as the episodes finish and a restarted env draws its
strategy from the probabilities after those updates. The feedback of a cycle
therefore arrives up to ``n_envs`` cycles late; ``n_envs = 1`` is the strict
sequential procedure.

Habits (needed, or PREDICT could not help): forward ``i`` has a habitual side
``side_i = +-1`` (drawn per seed). When the bot decides to shoot (a kick of the
ball owner whose line crosses the goal mouth within 1 m of a post), with
probability ``habit_strength`` the kick is re-aimed, at the same speed, at
``(goal line, side_i * (goal_width / 2 - POST_INSET))``; otherwise the bot's
own choice of post/centre stands. The physics adds its kick noise to both.
What the goalie observes: a shot is a ball that left a forward's feet this
step at >= ``SHOT_SPEED`` towards the goal; its crossing ``y`` is the
straight-line extrapolation of the ball's velocity to the goal line. Shots
extrapolating within ``SHOT_MARGIN`` outside the mouth count, clipped to the
nearer post; wider ones are not shots on goal.

Curriculum ("in the beginning, only one forward is used ... then add the
number of the opponent forwards"): the cycles are split evenly over the
stages ``curriculum`` (default ``[1, 2]`` forwards; the remainder goes to the
last stage). Each stage is a fresh env of that size; episodes still running
when a stage's cycle count is reached are abandoned (not counted, no update).
The automaton and the habit statistics carry over (forward ``i`` is the same
player with the same habit in every stage).
"""

from __future__ import annotations

from typing import Any

import numpy as np

import soccer2d
from hila.cycle import step5_weights
from hila.fuzzy import initial_H, initial_H_prime
from hila.habits import ShotHabits
from hila.learners import LearningAutomaton
from soccer2d import goalkeeping as gk
from soccer2d.bots import bot_controls_into
from soccer2d.controls import Controls
from soccer2d.skills import POST_INSET

POLICIES = ("learned", "random") + gk.STRATEGY_NAMES
STATES = ("single", "shooter", "distance")
SHOT_SPEED = 15.0      # m/s: a kick at least this fast towards the goal is a shot
SHOT_MARGIN = 1.0      # m outside a post: still a shot on goal
NEAR_DISTANCE = 24.5   # m: "distance" state, the holder nearer than this to the goal centre
MAX_FORWARDS = 5


def curriculum_schedule(n_cycles: int, curriculum: list[int]) -> list[tuple[int, int]]:
    """Stages ``(n_forwards, n_cycles_of_stage)``: an even split, the remainder to the last stage.

    >>> curriculum_schedule(1001, [1, 2])
    [(1, 500), (2, 501)]
    """
    if isinstance(n_cycles, bool) or not isinstance(n_cycles, (int, np.integer)) or n_cycles < 1:
        raise ValueError(f"n_cycles must be an integer >= 1, got {n_cycles!r}")
    if not isinstance(curriculum, (list, tuple)) or not curriculum:
        raise ValueError(f"curriculum must be a non-empty list of forward counts, got {curriculum!r}")
    for k in curriculum:
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 1 <= k <= MAX_FORWARDS:
            raise ValueError(f"curriculum entries must be integers in 1..{MAX_FORWARDS}, got {curriculum!r}")
    if n_cycles < len(curriculum):
        raise ValueError(f"n_cycles ({n_cycles}) must be at least the number of stages ({len(curriculum)})")
    per = int(n_cycles) // len(curriculum)
    sizes = [per] * len(curriculum)
    sizes[-1] += int(n_cycles) - per * len(curriculum)
    return [(int(k), n) for k, n in zip(curriculum, sizes)]


def goalie_reward(caught: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Step (4): ``R = +1`` catch, ``-1`` goal, ``0`` otherwise; float (B,).

    ``caught`` bool (B,) (the goalie caught the ball this step), ``goal`` int (B,)
    (the scoring team, ``-1`` for none).
    """
    caught = np.asarray(caught, dtype=bool)
    goal = np.asarray(goal)
    return np.where(caught, 1.0, np.where(goal >= 0, -1.0, 0.0))


def habit_targets(habit_sides: np.ndarray, half_goal: float) -> np.ndarray:
    """Each forward's habitual aim ``y`` (K,): ``side * (half_goal - POST_INSET)``."""
    return np.asarray(habit_sides, dtype=float) * (half_goal - POST_INSET)


def apply_habits(c: Controls, state, forwards: np.ndarray, goal_x: float, half_goal: float,
                 target_y: np.ndarray, habit_strength: float, rng: np.random.Generator) -> np.ndarray:
    """Re-aim the forwards' shots at their habitual side, in place; returns the re-aimed envs.

    ``c`` (B, K + 1) holds the forwards' bot controls in columns ``forwards``
    (K,) = ``0 .. K-1``. A shot is the ball owner's kick whose line crosses the
    goal line ``x = goal_x`` (attacked towards +x) within ``half_goal +
    SHOT_MARGIN``; with probability ``habit_strength`` (one uniform draw per
    such shot, in env order) it is aimed at ``(goal_x, target_y[owner])`` at
    the same speed. Returns bool (B,).
    """
    B = state.n_envs
    out = np.zeros(B, dtype=bool)
    if not c.kick[:, forwards].any():
        return out
    owner = state.ball_owner
    rows = np.flatnonzero((owner >= 0) & (owner < forwards.shape[0]))
    if rows.size == 0:
        return out
    o = owner[rows]
    kick = c.kick[rows, o]
    kv = c.kick_vel[rows, o]
    bx, by = state.ball_pos[rows, 0], state.ball_pos[rows, 1]
    ahead = kv[:, 0] > 1e-6
    y_cross = by + kv[:, 1] * (goal_x - bx) / np.where(ahead, kv[:, 0], 1.0)
    shot = kick & ahead & (np.abs(y_cross) <= half_goal + SHOT_MARGIN) & ~c.kick_loft[rows, o]
    if not shot.any():
        return out
    r_s, o_s = rows[shot], o[shot]
    tilt = rng.random(r_s.size) < habit_strength
    r_t, o_t = r_s[tilt], o_s[tilt]
    if r_t.size:
        speed = np.hypot(c.kick_vel[r_t, o_t, 0], c.kick_vel[r_t, o_t, 1])
        dx = goal_x - state.ball_pos[r_t, 0]
        dy = target_y[o_t] - state.ball_pos[r_t, 1]
        n = np.maximum(np.hypot(dx, dy), 1e-9)
        c.kick_vel[r_t, o_t, 0] = speed * dx / n
        c.kick_vel[r_t, o_t, 1] = speed * dy / n
        out[r_t] = True
    return out


def observed_shots(state, prev_owner: np.ndarray, n_forwards: int, goal_x: float,
                   half_goal: float, skip: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What the goalie sees this step: shots that just left a forward's feet.

    A shot: the ball was owned by forward ``prev_owner`` before the step, is
    free now with ``last_touch`` that forward, moves towards the goal at
    ``>= SHOT_SPEED`` and its line crosses the goal line within
    ``half_goal + SHOT_MARGIN``; envs in ``skip`` (bool (B,), e.g. just reset)
    are ignored. Returns (env rows (M,), shooter (M,), crossing y clipped to the
    mouth (M,)).
    """
    o = prev_owner
    vx, vy = state.ball_vel[:, 0], state.ball_vel[:, 1]
    cand = ((o >= 0) & (o < n_forwards) & (state.ball_owner < 0) & (state.last_touch == o)
            & (vx > 1e-6) & (np.hypot(vx, vy) >= SHOT_SPEED) & ~skip)
    rows = np.flatnonzero(cand)
    if rows.size == 0:
        return rows, rows, np.zeros(0)
    y = state.ball_pos[rows, 1] + vy[rows] * (goal_x - state.ball_pos[rows, 0]) / vx[rows]
    on = np.abs(y) <= half_goal + SHOT_MARGIN
    rows = rows[on]
    return rows, o[rows], np.clip(y[on], -half_goal, half_goal)


def learning_states(state, kind: str, n_forwards: int, goal_x: float) -> np.ndarray:
    """The goalie's automaton state at the start of each cycle, int (B,) (see ``STATES``).

    ``single``: 0. ``shooter``: the index of the forward on the ball.
    ``distance``: 0 if the ball is nearer than ``NEAR_DISTANCE`` to the goal centre, else 1.
    """
    B = state.n_envs
    if kind == "single":
        return np.zeros(B, dtype=np.int64)
    if kind == "shooter":
        return np.clip(state.ball_owner, 0, n_forwards - 1).astype(np.int64)
    if kind == "distance":
        d = np.hypot(state.ball_pos[:, 0] - goal_x, state.ball_pos[:, 1])
        return (d >= NEAR_DISTANCE).astype(np.int64)
    raise ValueError(f"state must be one of {STATES}, got {kind!r}")


def n_learning_states(kind: str) -> int:
    """Number of automaton states of ``kind``."""
    return {"single": 1, "shooter": MAX_FORWARDS, "distance": 2}[kind]


class _Chooser:
    """The goalie's strategy choice of step (3) for one policy, and its step-(5) update."""

    def __init__(self, cfg: dict, rng: np.random.Generator) -> None:
        self.policy = cfg["policy"]
        self.rng = rng
        self.W = step5_weights(initial_H(1), initial_H_prime(1, 1))   # one goalie: W = [1.]
        self.automaton = None
        if self.policy == "learned":
            self.automaton = LearningAutomaton(n_learning_states(cfg["state"]), gk.N_STRATEGIES,
                                               reward_rate=cfg["reward_rate"],
                                               penalty_rate=cfg["penalty_rate"], rng=rng)

    def choose(self, s: np.ndarray) -> np.ndarray:
        if self.policy == "learned":
            return np.asarray(self.automaton.act(s), dtype=np.int64).reshape(s.shape)
        if self.policy == "random":
            return self.rng.integers(0, gk.N_STRATEGIES, size=s.shape)
        return np.full(s.shape, gk.STRATEGY_NAMES.index(self.policy), dtype=np.int64)

    def update(self, s: np.ndarray, a: np.ndarray, R: np.ndarray) -> None:
        if self.automaton is not None and s.size:
            self.automaton.update(s, a, self.W[0] * R)          # step (6): r = W R


def run_stream(cfg: dict[str, Any], seed: int) -> dict[str, Any]:
    """Run ``cfg["n_cycles"]`` learning cycles of one goalie (module docstring).

    Parameters
    ----------
    cfg : dict
        ``policy`` (one of ``POLICIES``), ``n_cycles``, ``curriculum`` (list of
        forward counts), ``n_envs``, ``habit_strength`` in [0, 1], ``prior``
        (habit prior), ``state`` (one of ``STATES``), ``reward_rate``,
        ``penalty_rate``, ``react`` (bool).
    seed : int
        Everything random derives from ``numpy.random.default_rng(seed)``:
        the habits, the env seeds, the strategy choices, the habit tilts.

    Returns
    -------
    dict with ``R`` (list of int, one per cycle in completion order),
    ``strategy`` (list of int, the strategy of each cycle), ``n_forwards``
    and ``state`` (the automaton state, per cycle), ``habit_sides`` (K,),
    ``probs`` (the automaton's final table, learned only; else None),
    ``habit_counts`` (the goalie's shot counts (K, 3)).
    """
    policy = cfg["policy"]
    if policy not in POLICIES:
        raise ValueError(f"policy must be one of {POLICIES}, got {policy!r}")
    if cfg["state"] not in STATES:
        raise ValueError(f"state must be one of {STATES}, got {cfg['state']!r}")
    if not 0.0 <= cfg["habit_strength"] <= 1.0:
        raise ValueError(f"habit_strength must be in [0, 1], got {cfg['habit_strength']!r}")
    stages = curriculum_schedule(cfg["n_cycles"], list(cfg["curriculum"]))
    n_envs = int(cfg["n_envs"])
    if n_envs < 1:
        raise ValueError(f"n_envs must be >= 1, got {n_envs}")
    root = np.random.default_rng(seed)
    rng_habit, rng_env, rng_policy, rng_tilt = root.spawn(4)
    K = max(k for k, _ in stages)
    habit_sides = rng_habit.choice(np.array([-1, 1]), size=K)
    chooser = _Chooser(cfg, rng_policy)
    habits = None
    R_all, a_all, k_all, s_all = [], [], [], []
    for k, n_stage in stages:
        env = soccer2d.make_vec("goalie_drill", n_envs, seed=int(rng_env.integers(2 ** 31)),
                                n_forwards=k, action_mode="controls", obs="raw",
                                controlled=tuple(range(k + 1)))
        geo = env.geo
        w = geo.pitch.goal_width / 2.0
        gx = geo.pitch.length / 2.0                   # the goalie defends x = +L/2
        if habits is None:
            habits = ShotHabits(K, w, prior=cfg["prior"])
        target_y = habit_targets(habit_sides[:k], w)
        forwards = np.arange(k, dtype=np.int64)
        keeper = np.array([k], dtype=np.int64)
        buf = Controls.idle(n_envs, k + 1)
        env.reset()
        s_cycle = learning_states(env.state, cfg["state"], k, gx)
        strategy = chooser.choose(s_cycle)
        done_cycles = 0
        pred_table = habits.predict()
        holder = np.clip(env.state.ball_owner, 0, k - 1)
        while done_cycles < n_stage:
            st = env.state
            bot_controls_into(st, geo, forwards, buf, forwards)
            apply_habits(buf, st, forwards, gx, w, target_y, cfg["habit_strength"], rng_tilt)
            on_ball = (st.ball_owner >= 0) & (st.ball_owner < k)
            holder[on_ball] = st.ball_owner[on_ball]      # else: the last forward on the ball
            pred = pred_table[holder]
            kc = gk.strategy_controls(st, geo, keeper, strategy[:, None], pred[:, None],
                                      react=bool(cfg["react"]))
            buf.overwrite(slice(k, k + 1), kc)
            prev_owner = st.ball_owner.copy()
            _, _, _, _, info = env.step(buf)
            done = info["done"]
            rows, shooter, y = observed_shots(env.state, prev_owner, k, gx, w, done)
            if rows.size:
                habits.observe(shooter, y)
                pred_table = habits.predict()
            if done.any():
                idx = np.flatnonzero(done)[: n_stage - done_cycles]
                R = goalie_reward(info["caught"][idx], info["goal"][idx])
                chooser.update(s_cycle[idx], strategy[idx], R)
                R_all.append(R)
                a_all.append(strategy[idx].copy())
                k_all.append(np.full(idx.size, k))
                s_all.append(s_cycle[idx].copy())
                done_cycles += idx.size
                new = np.flatnonzero(done)
                holder[new] = np.clip(env.state.ball_owner[new], 0, k - 1)
                s_cycle[new] = learning_states(env.state, cfg["state"], k, gx)[new]
                strategy[new] = chooser.choose(s_cycle[new])
    probs = chooser.automaton.probs.tolist() if chooser.automaton is not None else None
    return {"R": np.concatenate(R_all).astype(int).tolist(),
            "strategy": np.concatenate(a_all).astype(int).tolist(),
            "n_forwards": np.concatenate(k_all).astype(int).tolist(),
            "state": np.concatenate(s_all).astype(int).tolist(),
            "habit_sides": habit_sides.astype(int).tolist(),
            "habit_counts": habits.counts.astype(int).tolist(),
            "probs": probs}
