"""Team B of Table 1: the bots plus HILA's group learning on top of the same skills.

Source: "A Hybrid Intelligent Learning Algorithm in MAS", section 4.2: "we use
simulator team A without the new algorithm to play against simulator team B
adopted HILA".  Team A is :mod:`soccer2d.bots` (the individual skills and the
scripted rules).  Team B is the same bots, plus two group behaviours learned
with HILA (section 4.1), plus the fuzzy knowledge H(t), H'(t) of section 3.2:

Passing (a cooperative behaviour, section 4.1 "Passing")
    When a B player has the ball a decision is due (he has just got it, or
    ``DECISION_EVERY`` steps have passed since his last one).  His learner
    chooses one of :data:`ACTION_NAMES`: ``bot`` (what the bot would do),
    ``shoot`` (``skills.shoot_at`` the clearest of centre / near / far post),
    ``dribble`` (``skills.dribble`` at the goal centre) or ``pass``
    (``skills.pass_to`` the receiver ``argmax_k min(H[h, k], H'_k)``, ties to
    the larger ``H'_k``, among teammates 4-35 m away, keeper excluded).  A
    pass is negotiated (section 3.1 (2), :func:`hila.negotiation.negotiate_pass`):
    the receiver accepts if he is free (nearest opponent > ``FREE_DIST``) and
    the lane is open (no opponent within ``LANE_DIST`` of the ball-receiver
    segment) and neither is still in REFUSAL / OPERATION; refused, the holder
    plays the bot action.  A chosen macro is played while the holder keeps the
    ball, until his next decision.
    State (step 2): ``S = (zone * 2 + pressed) * 3 + level``: the holder's
    x-zone in his attacking frame (5 zones, edges -17.5, 0, 17.5, 35 m),
    pressed (an opponent within ``PRESS_DIST``) and the fuzzy level (low /
    medium / high) of his relevance ``rho_h`` (:func:`hila.weights.relevance`).
    Each of the 11 agents has his own rows of one Q table (rows
    ``agent * N_STATES + S``), so a decision bootstraps from the next
    decision of whichever teammate has the ball then (step 8, the team's
    discounted return): ``Q[s, a] += alpha (r + gamma max Q[s'] - Q[s, a])``.
    Reinforcement (step 4), summed over the decision: ``R_PASS`` when a
    teammate takes the ball next, ``R_GOAL`` when B scores, ``R_TURNOVER``
    (terminal) when A gets the ball (tackle, interception, restart for A).
    Step (6): the holder learns from ``r_h = W_h R`` with ``W`` from step (5)
    on the team's H and his env's H'.
Goalkeeping (an adversarial behaviour, section 4.1 "Goaltending")
    When A gets the ball B's keeper samples a strategy (LINE, BISECTOR,
    NARROW of :mod:`soccer2d.goalkeeping`; PREDICT needs the shooter
    statistics of the goalie experiment) from a learning automaton (L_R-P),
    rewarded +1 on a save (catch), -1 on a goal conceded, no update when B
    wins the ball back otherwise.  He is the only agent of this behaviour, so
    W = 1 and r = R (as in the goalie drill).
H and H' (step 7)
    ``H`` (11, 11), shared by the team: after every learned pass h -> r,
    ``H[h, r] <- (1 - eta) H[h, r] + eta * success`` (success: a teammate
    took the ball next; failure: A did) - the pass-success probability of
    section 4.1.  ``H'`` (B, 11, 1), per env: every step
    ``H'_i <- (1 - eta') H'_i + eta' M_i`` with
    ``M_i = closeness_membership(|x_i - opponents' goal|, 11 m, 60 m)``
    (1 for the ball holder): the relation of each agent to the team target.

Ablations (``variant``): ``"no_H_prime"`` keeps H' at its initial 0.5 (no step 7
for H'; the receiver is chosen by H alone and the level is constant; with every
``H'_i = 0.5`` the max-min relevance is 0.5 for everyone, so W is uniform too);
``"uniform_W"`` uses ``W_i = 1/n`` (``hila.cycle.step5_weights(weighting="equal")``);
``"no_negotiation"`` plays every chosen pass; ``"no_layers"`` replaces the
skills by raw kicks: a pass is a ground kick at the receiver's *current*
position (``soccer2d.kicking.ground_kick``, no lead), a shot a full-power kick
at the goal centre (no choice of the clearest post), a dribble a plain run
at the goal (dribble mode off).  ``"bots"`` is team B = the bots (a control:
the side and kick-off bias).

Acting and learning are separate calls: :meth:`TeamB.act` chooses and closes
decisions, :meth:`TeamB.observe` (after the env step) applies the Q-updates,
H, H' and the automaton.  Decisions still open at the final whistle are
dropped (a truncation).  The frozen policy (``learn=False``) is greedy; an
action tried fewer than ``min_visits`` times in a state is not chosen (the bot
action is the default), the keeper plays his most probable strategy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hila.cycle import step5_weights
from hila.fuzzy import closeness_membership, fuzzy_level, initial_H
from hila.learners.automata import LearningAutomaton
from hila.learners.q_learning import q_learning_update
from hila.negotiation import (
    NegotiationEvent,
    NegotiationState,
    Negotiator,
    negotiate_pass,
)
from hila.selection import epsilon_greedy
from hila.weights import interaction_closure
from soccer2d import goalkeeping as gk
from soccer2d import kicking, skills
from soccer2d.bots import bot_controls
from soccer2d.controls import Controls
from soccer2d.physics import Geometry
from soccer2d.state import GOALKEEPER, WorldState

VARIANTS = ("hila", "no_H_prime", "uniform_W", "no_negotiation", "no_layers", "bots")
ACTION_NAMES = ("bot", "shoot", "dribble", "pass")
BOT, SHOOT, DRIBBLE, PASS = range(4)
N_ACTIONS = len(ACTION_NAMES)
ZONE_EDGES = np.array([-17.5, 0.0, 17.5, 35.0])   # attacking-frame x (m)
N_ZONES, N_LEVELS = len(ZONE_EDGES) + 1, 3
N_STATES = N_ZONES * 2 * N_LEVELS                # per agent
KEEPER_STRATEGIES = (gk.LINE, gk.BISECTOR, gk.NARROW)
N_TEAM = 11
DECISION_EVERY = 5      # steps (0.5 s)
PRESS_DIST = 5.0        # m
FREE_DIST = 4.0         # m: negotiation term "receiver_free"
LANE_DIST = 2.0         # m: negotiation term "lane_open"
PASS_MIN, PASS_MAX = 4.0, 35.0
NEAR_GOAL, FAR_GOAL = 11.0, 60.0
REFUSAL_STEPS = 10      # a refusing receiver waits 1 s before he negotiates again


@dataclass
class TeamParams:
    """Learning constants of team B (documented defaults; see the module docstring)."""

    alpha: float = 0.1
    gamma: float = 0.95
    epsilon: float = 0.2
    eta: float = 0.2          # step (7) rate of H
    eta_prime: float = 0.3    # step (7) rate of H'
    r_pass: float = 0.2
    r_goal: float = 1.0
    r_turnover: float = -1.0
    gk_reward_rate: float = 0.05
    gk_penalty_rate: float = 0.05
    min_visits: int = 5       # frozen policy: an action tried fewer times in a state is not chosen


def check_variant(variant: str) -> str:
    if variant not in VARIANTS:
        raise ValueError(f"variant must be one of {VARIANTS}, got {variant!r}")
    return variant


def batched_relevance(H: np.ndarray, H_prime: np.ndarray) -> np.ndarray:
    """``rho[b, i] = max_j min(I[i, j], H'[b, j])`` for every env (max-min step 5).

    Equals :func:`hila.weights.relevance` (one target) applied env by env.

    Parameters
    ----------
    H : (n, n) shared interaction matrix.
    H_prime : (B, n) target relation per env.

    Returns
    -------
    (B, n) relevances in [0, 1]
    """
    I = interaction_closure(H)
    return np.minimum(I[None, :, :], H_prime[:, None, :]).max(axis=2)


class TeamKnowledge:
    """What team B learns and keeps between matches: Q, visit counts, H, the keeper automaton.

    Parameters
    ----------
    variant : one of :data:`VARIANTS`
    params : TeamParams
    rng : numpy.random.Generator
    """

    def __init__(self, variant: str, params: TeamParams, rng: np.random.Generator) -> None:
        self.variant = check_variant(variant)
        self.params = params
        self.rng = rng
        self.Q = np.zeros((N_TEAM * N_STATES, N_ACTIONS))
        self.visits = np.zeros((N_TEAM * N_STATES, N_ACTIONS), dtype=np.int64)
        self.H = initial_H(N_TEAM)
        self.keeper = LearningAutomaton(1, len(KEEPER_STRATEGIES), reward_rate=params.gk_reward_rate,
                                        penalty_rate=params.gk_penalty_rate, rng=rng)

    @property
    def weighting(self) -> str:
        return "equal" if self.variant == "uniform_W" else "hila"

    def weights(self, H_prime_env: np.ndarray) -> np.ndarray:
        """Step (5) W (n,) for one env's H' (n,)."""
        return step5_weights(self.H, H_prime_env[:, None], "maxmin", self.weighting)


class TeamB:
    """Team B's controls in a batch of matches (acting and learning are separate calls).

    Parameters
    ----------
    knowledge : TeamKnowledge
    geo : Geometry of the env
    side : 0 or 1, the team B plays for
    n_envs : int
    learn : bool
        Explore and update (training) or play the frozen greedy policy.
    """

    def __init__(self, knowledge: TeamKnowledge, geo: Geometry, side: int, n_envs: int,
                 learn: bool) -> None:
        if side not in (0, 1):
            raise ValueError(f"side must be 0 or 1, got {side!r}")
        self.k, self.geo, self.side, self.learn = knowledge, geo, side, learn
        self.players = geo.roster.players_of(side)
        self.opponents = geo.roster.players_of(1 - side)
        if self.players.size != N_TEAM:
            raise ValueError(f"team B needs {N_TEAM} players, the roster has {self.players.size}")
        self.offset = int(self.players[0])
        self.gk_local = int(np.flatnonzero(geo.roster.role[self.players] == GOALKEEPER)[0])
        self.sign = 1.0 if side == 0 else -1.0
        self.goal = np.array([self.sign * geo.pitch.half_length, 0.0])
        B = self.B = n_envs
        self.t = 0
        self.H_prime = np.full((B, N_TEAM), 0.5)
        # The open holder decision per env: agent, state row, action, reward so far.
        self.dec_agent = np.full(B, -1)
        self.dec_row = np.zeros(B, dtype=np.int64)
        self.dec_action = np.zeros(B, dtype=np.int64)
        self.dec_R = np.zeros(B)
        self.dec_W = np.zeros(B)
        self.dec_time = np.zeros(B, dtype=np.int64)
        self.exec_action = np.zeros(B, dtype=np.int64)   # BOT when a pass was refused
        self.receiver = np.zeros(B, dtype=np.int64)       # local index
        self.pass_from = np.full(B, -1)                   # learned pass in flight: passer ...
        self.pass_to = np.full(B, -1)                     # ... and intended receiver
        self.strategy = np.full(B, 1)                     # index into KEEPER_STRATEGIES
        self.defending = np.zeros(B, dtype=bool)
        self._backups: list[tuple[np.ndarray, ...]] = []
        self.negotiators = [[Negotiator(REFUSAL_STEPS, keep_log=False) for _ in range(N_TEAM)]
                            for _ in range(B)]
        self.counts = {"decisions": np.zeros((B, N_ACTIONS), dtype=np.int64),
                       "negotiated": np.zeros(B, dtype=np.int64),
                       "refused": np.zeros(B, dtype=np.int64)}

    # ------------------------------------------------------------------ acting
    def _local_owner(self, state: WorldState) -> np.ndarray:
        o = state.ball_owner
        mine = (o >= 0) & (self.geo.team[np.maximum(o, 0)] == self.side)
        return np.where(mine, o - self.offset, -1)

    def _state_rows(self, state: WorldState, envs: np.ndarray, agent: np.ndarray) -> np.ndarray:
        pos = state.pos[envs, agent + self.offset]
        x_att = self.sign * pos[:, 0]
        zone = np.searchsorted(ZONE_EDGES, x_att)
        opp = state.pos[envs][:, self.opponents]
        d_opp = np.linalg.norm(opp - pos[:, None, :], axis=-1).min(axis=1)
        pressed = (d_opp < PRESS_DIST).astype(np.int64)
        if self.k.variant == "no_H_prime":
            level = np.ones(envs.size, dtype=np.int64)     # H' = 0.5 everywhere: constant level
        else:
            rho = batched_relevance(self.k.H, self.H_prime[envs])[np.arange(envs.size), agent]
            level = fuzzy_level(rho, N_LEVELS)
        return agent * N_STATES + (zone * 2 + pressed) * N_LEVELS + level

    def _choose(self, rows: np.ndarray) -> np.ndarray:
        q = self.k.Q[rows]
        if self.learn:
            return np.asarray(epsilon_greedy(q, self.k.params.epsilon, self.k.rng), dtype=np.int64)
        ok = self.k.visits[rows] >= self.k.params.min_visits
        ok[:, BOT] = True
        return np.where(ok, q, -np.inf).argmax(axis=1)

    def _lane_clearance(self, state: WorldState, envs: np.ndarray, dst: np.ndarray) -> np.ndarray:
        """Min distance of the opponents to the segments ball -> dst (E, K, 2); shape (E, K)."""
        a = state.ball_pos[envs][:, None, None, :]
        d = dst[:, :, None, :] - a
        r = state.pos[envs][:, self.opponents][:, None, :, :] - a
        s = np.clip((r * d).sum(-1) / np.maximum((d * d).sum(-1), 1e-12), 0.0, 1.0)
        return np.linalg.norm(r - s[..., None] * d, axis=-1).min(axis=2)

    def _pick_receivers(self, state: WorldState, envs: np.ndarray, agent: np.ndarray):
        mates = state.pos[envs][:, self.players]                       # (E, 11, 2)
        holder = mates[np.arange(envs.size), agent]
        dist = np.linalg.norm(mates - holder[:, None, :], axis=-1)
        ok = (dist >= PASS_MIN) & (dist <= PASS_MAX)
        ok[:, self.gk_local] = False
        ok[np.arange(envs.size), agent] = False
        Hp = self.H_prime[envs] if self.k.variant != "no_H_prime" else np.full((envs.size, N_TEAM), .5)
        score = np.minimum(self.k.H[agent], Hp) + 1e-3 * Hp
        score = np.where(ok, score, -np.inf)
        recv = score.argmax(axis=1)
        return recv, np.isfinite(score.max(axis=1))

    def _negotiate(self, state: WorldState, envs: np.ndarray, agent: np.ndarray,
                   recv: np.ndarray, has: np.ndarray) -> np.ndarray:
        """Negotiation of the chosen passes (section 3.1 (2)); True where the pass is played."""
        if self.k.variant == "no_negotiation":
            return has.copy()
        rpos = state.pos[envs, recv + self.offset]
        free = np.linalg.norm(state.pos[envs][:, self.opponents] - rpos[:, None, :],
                              axis=-1).min(axis=1) > FREE_DIST
        lane = self._lane_clearance(state, envs, rpos[:, None, :])[:, 0] >= LANE_DIST
        out = np.zeros(envs.size, dtype=bool)
        for i in np.flatnonzero(has):
            b = int(envs[i])
            h, r = self.negotiators[b][agent[i]], self.negotiators[b][recv[i]]
            for ag in (h, r):
                ag.tick(self.t)
                if ag.state is NegotiationState.OPERATION and self.pass_from[b] < 0:
                    # A pass agreed but never kicked (the holder lost the ball first).
                    ag.fire(NegotiationEvent.EXCEPTION, self.t)
                    ag.fire(NegotiationEvent.RESTORE_FAILED, self.t)
            self.counts["negotiated"][b] += 1
            if h.state is not NegotiationState.WAITING or r.state is not NegotiationState.WAITING:
                self.counts["refused"][b] += 1
                continue
            res = negotiate_pass(h, r, {"receiver_free": bool(free[i]), "lane_open": bool(lane[i])},
                                 self.t)
            out[i] = res.accepted
            self.counts["refused"][b] += not res.accepted
            if not res.accepted:
                h.fire(NegotiationEvent.REFUSAL_TIMEOUT, self.t)   # the holder plays on at once
        return out

    def _finish_negotiation(self, b: int, ok: bool) -> None:
        """End the OPERATION of a played pass: task finished, or exception not restored."""
        for ag in (self.negotiators[b][self.pass_from[b]], self.negotiators[b][self.pass_to[b]]):
            if ag.state is NegotiationState.OPERATION:
                if ok:
                    ag.fire(NegotiationEvent.TASK_FINISHED, self.t)
                else:
                    ag.fire(NegotiationEvent.EXCEPTION, self.t)
                    ag.fire(NegotiationEvent.RESTORE_FAILED, self.t)

    def act(self, state: WorldState) -> Controls:
        """Controls (B, 11) of team B for this step.

        Returns
        -------
        Controls of shape (B, 11), columns in the order of ``players``.
        """
        c = bot_controls(state, self.geo, self.players)
        if self.k.variant == "bots":
            return c
        self._keeper(state, c)
        owner = self._local_owner(state)
        due = (owner >= 0) & ((owner != self.dec_agent) | (self.t - self.dec_time >= DECISION_EVERY))
        envs = np.flatnonzero(due)
        if envs.size:
            agent = owner[envs]
            rows = self._state_rows(state, envs, agent)
            self._close_decisions(envs, rows, terminal=False)
            a = self._choose(rows)
            execute = a.copy()
            recv, has = self._pick_receivers(state, envs, agent)
            is_pass = a == PASS
            if is_pass.any():
                played = np.zeros(envs.size, dtype=bool)
                played[is_pass] = self._negotiate(state, envs[is_pass], agent[is_pass],
                                                  recv[is_pass], has[is_pass])
                execute[is_pass & ~played] = BOT
            self.dec_agent[envs], self.dec_row[envs], self.dec_action[envs] = agent, rows, a
            self.dec_R[envs], self.dec_time[envs] = 0.0, self.t
            self.dec_W[envs] = [self.k.weights(self.H_prime[b])[g] for b, g in zip(envs, agent)] \
                if self.learn else 0.0
            self.exec_action[envs], self.receiver[envs] = execute, recv
            np.add.at(self.counts["decisions"], (envs, a), 1)
        self._play_macros(state, owner, c)
        return c

    def _keeper(self, state: WorldState, c: Controls) -> None:
        g = np.array([self.players[self.gk_local]])
        for k, strat in enumerate(KEEPER_STRATEGIES):
            sel = self.strategy == k
            if sel.any() and strat != gk.BISECTOR:       # the bots' own keeper is BISECTOR
                kc = bot_controls(state, self.geo, g, keeper_strategy=strat)
                for name in ("move", "sprint", "dribble", "face", "kick", "kick_vel", "kick_loft",
                             "tackle", "catch"):
                    getattr(c, name)[sel, self.gk_local] = getattr(kc, name)[sel, 0]

    def _play_macros(self, state: WorldState, owner: np.ndarray, c: Controls) -> None:
        active = (owner >= 0) & (owner == self.dec_agent)
        raw = self.k.variant == "no_layers"
        for action in (SHOOT, DRIBBLE, PASS):
            envs = np.flatnonzero(active & (self.exec_action == action))
            if not envs.size:
                continue
            agent = owner[envs]
            if action == PASS:
                self.pass_from[envs], self.pass_to[envs] = agent, self.receiver[envs]
                self.exec_action[envs] = BOT        # one kick; afterwards he is a bot again
            if raw:
                self._raw(state, envs, agent, action, c)
                continue
            sub = state.take(envs)
            cols = np.arange(N_TEAM)
            if action == SHOOT:
                pts = skills.goal_targets(sub, self.geo, self.players)[:, 0]      # (E, 3, 2)
                best = self._lane_clearance(state, envs, pts).argmax(axis=1)
                tgt = np.repeat(pts[np.arange(envs.size), best][:, None, :], N_TEAM, axis=1)
                kc = skills.shoot_at(sub, self.geo, self.players, tgt)
            elif action == DRIBBLE:
                d = self.goal[None, :] - sub.pos[:, self.players]
                d /= np.maximum(np.linalg.norm(d, axis=-1, keepdims=True), 1e-9)
                kc = skills.dribble(sub, self.geo, self.players, d)
            else:
                r = np.repeat(self.receiver[envs][:, None] + self.offset, N_TEAM, axis=1)
                r[:, self.gk_local] = self.offset + (self.gk_local + 1) % N_TEAM  # unused columns
                r = np.where(r == self.players[None, :], self.offset + self.gk_local, r)
                kc = skills.pass_to(sub, self.geo, self.players, r)
            self._copy(c, kc, envs, agent, cols)

    @staticmethod
    def _copy(c: Controls, kc: Controls, envs: np.ndarray, agent: np.ndarray, cols) -> None:
        e = np.arange(envs.size)
        for name in ("move", "sprint", "dribble", "face", "kick", "kick_vel", "kick_loft",
                     "tackle", "catch"):
            getattr(c, name)[envs, agent] = getattr(kc, name)[e, agent]

    def _raw(self, state: WorldState, envs: np.ndarray, agent: np.ndarray, action: int,
             c: Controls) -> None:
        """The ablation without layered skills: raw kicks and runs (no lead, no aim, no dribble)."""
        ph = self.geo.physics
        ball = state.ball_pos[envs]
        me = state.pos[envs, agent + self.offset]
        if action == DRIBBLE:
            u = kicking.unit(self.goal[None, :] - me)
            c.move[envs, agent], c.face[envs, agent] = u, u
            c.dribble[envs, agent] = False
            c.kick[envs, agent] = False
            return
        if action == SHOOT:
            v = kicking.shot(ball, np.broadcast_to(self.goal, ball.shape), ph)
        else:
            v = kicking.ground_kick(ball, state.pos[envs, self.receiver[envs] + self.offset], ph)
        c.kick[envs, agent], c.kick_vel[envs, agent], c.kick_loft[envs, agent] = True, v, False
        c.move[envs, agent] = 0.0

    # ------------------------------------------------------------------ learning
    def _close_decisions(self, envs: np.ndarray, next_rows: np.ndarray | None,
                         terminal: bool) -> None:
        """Close the open decisions of ``envs``; their Q-updates wait for :meth:`observe`."""
        open_ = self.dec_agent[envs] >= 0
        envs = envs[open_]
        if not envs.size:
            return
        if self.learn:
            s = self.dec_row[envs]
            self._backups.append((s, self.dec_action[envs], self.dec_W[envs] * self.dec_R[envs],
                                  s if next_rows is None else next_rows[open_],
                                  np.full(envs.size, terminal)))
        self.dec_agent[envs] = -1

    def _learn(self) -> None:
        """Q-learning on the closed decisions (steps 6 and 8): ``r_h = W_h R``, bootstrap
        from the next decision's state (terminal on a turnover or a goal)."""
        if not self._backups:
            return
        s, a, r, nxt, done = (np.concatenate(x) for x in zip(*self._backups))
        self._backups.clear()
        for idx in _distinct_rounds(s * N_ACTIONS + a):
            q_learning_update(self.k.Q, s[idx], a[idx], r[idx], nxt[idx], done[idx],
                              self.k.params.alpha, self.k.params.gamma)
        np.add.at(self.k.visits, (s, a), 1)

    def observe(self, prev_touch: np.ndarray, state: WorldState, info: dict) -> None:
        """Steps (4) and (7) after an env step: rewards, H, H', the keeper's automaton.

        Parameters
        ----------
        prev_touch : int (B,), ``state.last_touch`` before the step.
        state : the world after the step (restarts applied).
        info : the env's step info (``goal``, ``caught``).
        """
        self.t += 1
        if self.k.variant == "bots":
            return
        p = self.k.params
        self._learn()                          # the decisions closed by act()
        team = self.geo.team
        touch = state.last_touch
        t_now = np.where(touch >= 0, team[np.maximum(touch, 0)], -1)
        t_prev = np.where(prev_touch >= 0, team[np.maximum(prev_touch, 0)], -1)
        goal_for = info["goal"] == self.side
        goal_against = (info["goal"] >= 0) & ~goal_for
        lost = (t_now == 1 - self.side) & (t_prev == self.side) & ~goal_for
        mate = (t_now == self.side) & (touch != prev_touch) & (t_prev == self.side) \
            & ~goal_for & ~goal_against
        # Holder decisions.
        opened = self.dec_agent >= 0
        self.dec_R += np.where(opened & goal_for, p.r_goal, 0.0)
        self.dec_R += np.where(opened & mate & (touch - self.offset != self.dec_agent), p.r_pass, 0.0)
        self.dec_R += np.where(opened & lost, p.r_turnover, 0.0)
        end = np.flatnonzero(opened & (goal_for | goal_against | lost))
        if end.size:
            self._close_decisions(end, None, terminal=True)
            self._learn()
        # Learned passes in flight: H (step 7) and the negotiation's end.
        flying = self.pass_from >= 0
        resolved = flying & (mate | lost | goal_for | goal_against | (info["out"] != 0))
        for b in np.flatnonzero(resolved):
            ok = bool(mate[b])
            if (mate[b] or lost[b]) and self.learn:
                h, r = self.pass_from[b], self.pass_to[b]
                self.k.H[h, r] = (1.0 - p.eta) * self.k.H[h, r] + p.eta * float(ok)
            self._finish_negotiation(b, ok)
            self.pass_from[b] = self.pass_to[b] = -1
        # H' (step 7): closeness of every B player to the opponents' goal; the holder 1.
        if self.k.variant != "no_H_prime":
            d = np.linalg.norm(state.pos[:, self.players] - self.goal, axis=-1)
            M = closeness_membership(d, NEAR_GOAL, FAR_GOAL)
            owner = self._local_owner(state)
            has = owner >= 0
            M[np.flatnonzero(has), owner[has]] = 1.0
            self.H_prime = (1.0 - p.eta_prime) * self.H_prime + p.eta_prime * M
        # The keeper: a defence begins when A gets the ball.
        start = (t_now == 1 - self.side) & ~self.defending
        saved = self.defending & info["caught"] & (touch == self.players[self.gk_local])
        back = self.defending & (t_now == self.side) & ~saved
        if self.learn:
            r = np.where(saved, 1.0, np.where(goal_against & self.defending, -1.0, 0.0))
            upd = np.flatnonzero(r != 0.0)
            if upd.size:
                self.k.keeper.update(np.zeros(upd.size, dtype=np.int64), self.strategy[upd], r[upd])
        self.defending &= ~(saved | back | goal_against)
        begin = np.flatnonzero(start)
        if begin.size:
            if self.learn:
                self.strategy[begin] = self.k.keeper.act(np.zeros(begin.size, dtype=np.int64))
            else:
                self.strategy[begin] = int(np.argmax(self.k.keeper.probs[0]))
            self.defending[begin] = True

    def end_match(self) -> None:
        """Drop the open decisions at the final whistle (a truncation, no terminal value)."""
        self._backups.clear()
        self.dec_agent[:] = -1


def _distinct_rounds(keys: np.ndarray) -> list[np.ndarray]:
    """Index groups in which every key occurs at most once (batch order kept)."""
    order = np.argsort(keys, kind="stable")
    k = keys[order]
    rank = np.zeros(k.size, dtype=np.int64)
    if k.size > 1:
        same = k[1:] == k[:-1]
        run = np.zeros(k.size, dtype=np.int64)
        for i in range(1, k.size):
            run[i] = run[i - 1] + 1 if same[i - 1] else 0
        rank = run
    out = []
    for r in range(int(rank.max(initial=-1)) + 1):
        out.append(np.sort(order[rank == r]))
    return out
