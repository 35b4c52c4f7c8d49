"""The passing drill as a HILA environment: one learning cycle = one pass attempt (section 4.1).

Description
    The soccer2d ``passing_drill`` (4 attackers, players 0-3, the agents, against 2 pressing
    defender bots, players 4-5) with a random start (:func:`random_passing_drill`). A cycle
    runs from "a holder has the ball" to the pass being completed or failed, the ball lost,
    or ``max_decisions`` decisions without a pass (a timeout). A completed pass or a timeout
    lets play go on: the next cycle starts where this one ended (the receiver on the ball);
    anything else (interception, the ball out, the drill's 30 s) restarts the drill at a
    new random placement in the next :meth:`PassingDrillTeam.reset` (HILA step 1, "set the
    external environment state E(t) randomly").
The 11 v 11 match
    :class:`MatchPassingTeam` runs the same adapter inside ``full_match``: E(t) is the
    22-player + ball state, the agents of a cycle are team 0's holder and his three
    nearest outfield teammates, the bots play everyone else (see its docstring).
Observation
    E(t) is the drill's ``obs="raw"`` vector: the positions and velocities of every player
    and the ball (the paper's 22-player state, here 6 players). Each agent's local state is a
    small discretisation of it (:func:`local_states`, ``N_LOCAL_STATES = 42``):
    the holder: ``pressure * 8 + sum_k available_k 2^k`` (pressure: nearest defender < 3 m,
    3-6 m, >= 6 m; ``available_k``: teammate k, in roster order, free (> ``mark_distance``
    from every defender) with a clear lane (no defender within ``lane_clear`` of the ball's
    line to him)); an off-ball agent: ``24 + (open * 2 + lane) * 3 + dist`` (open: nearest
    defender < 3, 3-6, >= 6 m; lane: the ball's line to him clear; dist: to the ball < 10,
    10-18, >= 18 m).
Actions (4 per agent, the meaning depends on the role)
    Holder: 0 keep (dribble away from the nearest defender), 1 + k pass to teammate k
    (skill ``pass_k``, ``14 + k``). Off the ball: 0 hold, 1 go_home (back to his drill
    spot), 2 get_open (run away from his nearest defender), 3 clear_lane (run across the
    ball's line to him, away from the defender nearest that line); the runs and the keep
    dribble use the ``dribble_<deg>`` skill nearest to the wanted direction.
    A decision lasts ``decision_steps`` env steps (0.5 s); a played pass lasts until it is
    decided (at most ``max_flight`` steps), the receiver running to meet it (``intercept``).
Negotiation (section 3.1 (2))
    A pass is a request of the holder to the receiver (:func:`hila.negotiation.negotiate_pass`)
    with the terms ``receiver_free`` and ``lane_open``; refused, the holder keeps the ball
    this decision and both wait ``decision_steps`` in REFUSAL. Accepted, both operate until
    the pass is decided: ``task_finished`` on a completed pass, ``exception`` then
    ``restore_failed`` on a lost one.
Reinforcement R(t)
    1.0 for a completed pass (a teammate of the passer wins the ball, the drill's own
    ``reward="passing"``), 0 otherwise. With ``failure_reward = f < 0`` (default 0, the
    paper's R), the decision that ends a cycle without a completed pass (``failed``,
    ``lost`` or ``timeout``) gets ``R = f`` instead: an unfavourable response, the signal
    an L_R-P automaton's penalty step needs (f in [-1, 0] keeps ``r_i = W_i R`` in the
    automaton's [-1, 1]).
Memberships (HILA step 7)
    ``M_H``: only the passer's row is observed, and only when he played a pass:
    ``M_H[h, j] = 1`` for the teammate j who received it, 0 for the others (all 0 when the
    pass failed); the diagonal is never observed. So ``H[h, j]`` tracks the probability with
    which holder h passes successfully to j. ``M_H'[i]`` (one team target: keep the ball by
    passing) is 1 for the player on the ball, and for the others the fuzzy "available to
    receive" ``min(near_ball, free, lane)``: ``near_ball = closeness(distance to the ball,
    5, 35)``, ``free = 1 - closeness(distance to the nearest defender, 0, 2 mark_distance)``,
    ``lane = 1 - closeness(lane clearance, 0, 2 lane_clear)`` (0.5 exactly at the
    negotiation thresholds), computed on the state after the step.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

import soccer2d
from hila.fuzzy import closeness_membership
from hila.negotiation import (
    NegotiationEvent,
    NegotiationState,
    Negotiator,
    negotiate_pass,
)
from soccer2d import skills
from soccer2d.bots import bot_controls
from soccer2d.scenarios.base import Scenario
from soccer2d.scenarios.full_match import full_match
from soccer2d.scenarios.passing_drill import passing_drill

__all__ = [
    "HOLDER_ACTIONS",
    "N_ACTIONS",
    "N_ATTACKERS",
    "N_LOCAL_STATES",
    "OUTCOMES",
    "SUPPORT_ACTIONS",
    "MatchPassingTeam",
    "PassingDrillTeam",
    "bot_pass_cycles",
    "lane_clearance",
    "local_states",
    "openness",
    "pass_terms",
    "random_passing_drill",
    "split_raw",
    "target_memberships",
]

N_ATTACKERS = 4
N_DEFENDERS = 2
N_PLAYERS = N_ATTACKERS + N_DEFENDERS
N_HOLDER_STATES = 3 * 2 ** (N_ATTACKERS - 1)          # 24
N_SUPPORT_STATES = 3 * 2 * 3                           # 18
N_LOCAL_STATES = N_HOLDER_STATES + N_SUPPORT_STATES    # 42
N_ACTIONS = 4
HOLDER_ACTIONS = ("keep", "pass_0", "pass_1", "pass_2")
SUPPORT_ACTIONS = ("hold", "go_home", "get_open", "clear_lane")
OUTCOMES = ("completed", "failed", "lost", "timeout", "running")
PRESSURE_EDGES = (3.0, 6.0)      # m, nearest-defender distance bands (holder and off-ball)
BALL_DIST_EDGES = (10.0, 18.0)   # m, an off-ball agent's distance to the ball
JITTER = 2.0                     # m, attackers' jitter around their drill spots
DEFENDER_BOX = 6.0               # m, defenders start uniformly in [-6, 6]^2 ...
DEFENDER_GAP = 4.0               # m, ... at least this far from the holder
SKILL_HOLD, SKILL_GO_HOME, SKILL_INTERCEPT, DRIBBLE_SKILL0 = 0, 1, 2, 3


def random_passing_drill() -> Scenario:
    """``passing_drill`` with a random start (uniforms from the env's own seeded stream).

    Attackers at their drill spots (the square of side 20 m around the centre spot)
    jittered uniformly by up to ``JITTER`` m in x and y; the holder drawn uniformly among
    the four, the ball at his feet; the two defenders uniformly in
    ``[-DEFENDER_BOX, DEFENDER_BOX]^2``, pushed out radially to ``DEFENDER_GAP`` m from the
    holder if closer.
    """
    base = passing_drill()

    def randomize(state, mask, u, pitch) -> None:
        b = np.nonzero(mask)[0]
        home = np.array([[p.x, p.y] for p in base.players[:N_ATTACKERS]])
        att = home[None] + JITTER * (2.0 * u[b, :8].reshape(-1, N_ATTACKERS, 2) - 1.0)
        holder = np.minimum((u[b, 8] * N_ATTACKERS).astype(np.int64), N_ATTACKERS - 1)
        dfn = DEFENDER_BOX * (2.0 * u[b, 9:13].reshape(-1, N_DEFENDERS, 2) - 1.0)
        hp = att[np.arange(b.size), holder][:, None, :]                    # (n, 1, 2)
        off = dfn - hp
        d = np.linalg.norm(off, axis=-1, keepdims=True)
        push = d < DEFENDER_GAP
        unit = np.where(d > 1e-9, off / np.maximum(d, 1e-9), np.array([1.0, 0.0]))
        dfn = np.where(push, hp + unit * DEFENDER_GAP, dfn)
        state.pos[b, :N_ATTACKERS] = att
        state.pos[b, N_ATTACKERS:N_PLAYERS] = dfn
        state.ball_owner[b] = holder
        state.last_touch[b] = holder
        state.ball_pos[b] = att[np.arange(b.size), holder] + state.facing[b, holder] * 0.5

    return dataclasses.replace(base, name="passing_drill_random", randomize=randomize,
                               n_random=13)


# ----------------------------------------------------------------------------- geometry

def split_raw(raw: np.ndarray, n_players: int | None = None):
    """Split one ``obs="raw"`` vector into positions, velocities, ball position, ball velocity.

    Parameters
    ----------
    raw : numpy.ndarray, shape (4 P + 4,)
    n_players : int, optional
        ``P`` (default: from the length of ``raw``, ``(len - 4) / 4``).

    Returns
    -------
    pos (P, 2), vel (P, 2), ball_pos (2,), ball_vel (2,) : numpy.ndarray
    """
    r = np.asarray(raw, dtype=np.float64)
    if n_players is None:
        if r.ndim != 1 or r.size < 8 or (r.size - 4) % 4:
            raise ValueError(f"raw must be a vector of length 4 P + 4, got shape {r.shape}")
        n_players = (r.size - 4) // 4
    if r.shape != (4 * n_players + 4,):
        raise ValueError(f"raw must have shape ({4 * n_players + 4},) for {n_players} players, "
                         f"got {r.shape}")
    P = n_players
    return (r[:2 * P].reshape(P, 2), r[2 * P:4 * P].reshape(P, 2), r[4 * P:4 * P + 2],
            r[4 * P + 2:])


DRILL_AGENTS = np.arange(N_ATTACKERS, dtype=np.int64)
DRILL_DEFENDERS = np.arange(N_ATTACKERS, N_PLAYERS, dtype=np.int64)


def _roles(agents, defenders) -> tuple[np.ndarray, np.ndarray]:
    """The agents' and the defenders' player indices (default: the drill's 0-3 and 4-5)."""
    a = DRILL_AGENTS if agents is None else np.asarray(agents, dtype=np.int64)
    d = DRILL_DEFENDERS if defenders is None else np.asarray(defenders, dtype=np.int64)
    if a.shape != (N_ATTACKERS,):
        raise ValueError(f"agents must be {N_ATTACKERS} player indices, got shape {a.shape}")
    if d.ndim != 1 or d.size < 1:
        raise ValueError(f"defenders must be a non-empty vector of player indices, got {d.shape}")
    return a, d


def openness(pos: np.ndarray, agents: np.ndarray | None = None,
             defenders: np.ndarray | None = None) -> np.ndarray:
    """Each agent's distance to his nearest defender, shape (4,).

    ``pos``: (P, 2); ``agents`` (4,) and ``defenders`` (D,): player indices (default: the
    drill's attackers 0-3 and defenders 4-5).
    """
    a, dfn = _roles(agents, defenders)
    d = np.linalg.norm(pos[a, None, :] - pos[None, dfn, :], axis=-1)
    return d.min(axis=1)


def lane_clearance(ball: np.ndarray, targets: np.ndarray, defenders: np.ndarray) -> np.ndarray:
    """Min distance of the defenders to each segment ball -> target.

    Parameters
    ----------
    ball : numpy.ndarray, shape (2,)
    targets : numpy.ndarray, shape (K, 2)
    defenders : numpy.ndarray, shape (D, 2)

    Returns
    -------
    numpy.ndarray, shape (K,)
    """
    seg = targets - ball                                        # (K, 2)
    rel = defenders[None, :, :] - ball                          # (1, D, 2)
    dd = np.maximum((seg * seg).sum(-1), 1e-12)[:, None]        # (K, 1)
    s = np.clip((rel * seg[:, None, :]).sum(-1) / dd, 0.0, 1.0)  # (K, D)
    q = rel - s[..., None] * seg[:, None, :]
    return np.linalg.norm(q, axis=-1).min(axis=1)


def _band(x: np.ndarray, edges: tuple[float, float]) -> np.ndarray:
    return np.searchsorted(np.asarray(edges), x, side="right")


def _mates(i: int) -> list[int]:
    return [j for j in range(N_ATTACKERS) if j != i]


def local_states(raw: np.ndarray, holder: int, mark_distance: float = 3.0,
                 lane_clear: float = 2.0, agents: np.ndarray | None = None,
                 defenders: np.ndarray | None = None) -> np.ndarray:
    """Each agent's local state (see the module docstring), shape (4,), int64.

    Parameters
    ----------
    raw : numpy.ndarray, shape (4 P + 4,)
        The ``obs="raw"`` vector (P = 6 in the drill, 22 in the match).
    holder : int
        The agent on the ball (0-3, an index into ``agents``), or -1 (then every agent is
        off the ball).
    mark_distance, lane_clear : float
        The thresholds of "free" and "clear lane" (m).
    agents, defenders : numpy.ndarray, optional
        Player indices (4,) of the agents and (D,) of the opponents (default: the drill's).
    """
    if not isinstance(holder, (int, np.integer)) or not -1 <= holder < N_ATTACKERS:
        raise ValueError(f"holder must be an attacker index in [0, {N_ATTACKERS}) or -1, "
                         f"got {holder!r}")
    ag, dfn = _roles(agents, defenders)
    pos, _, ball, _ = split_raw(raw)
    open_ = openness(pos, ag, dfn)
    lane = lane_clearance(ball, pos[ag], pos[dfn]) >= lane_clear
    dist = np.linalg.norm(pos[ag] - ball, axis=1)
    out = N_HOLDER_STATES + (_band(open_, PRESSURE_EDGES) * 2 + lane) * 3 \
        + _band(dist, BALL_DIST_EDGES)
    if holder >= 0:
        mates = _mates(int(holder))
        avail = (open_[mates] > mark_distance) & lane[mates]
        bits = int((avail * (2 ** np.arange(len(mates)))).sum())
        out[holder] = int(_band(open_[holder], PRESSURE_EDGES)) * 2 ** len(mates) + bits
    return out.astype(np.int64)


def pass_terms(raw: np.ndarray, receiver: int, mark_distance: float = 3.0,
               lane_clear: float = 2.0, agents: np.ndarray | None = None,
               defenders: np.ndarray | None = None) -> dict[str, bool]:
    """The receiver's negotiation terms: ``receiver_free`` and ``lane_open``.

    ``receiver``: an index into ``agents`` (0-3); ``agents``, ``defenders``: as in
    :func:`local_states`. ``receiver_free``: his nearest defender is farther than
    ``mark_distance``; ``lane_open``: no defender within ``lane_clear`` of the ball's line
    to him.
    """
    ag, dfn = _roles(agents, defenders)
    pos, _, ball, _ = split_raw(raw)
    free = bool(openness(pos, ag, dfn)[receiver] > mark_distance)
    lane = bool(lane_clearance(ball, pos[ag[receiver]][None], pos[dfn])[0] >= lane_clear)
    return {"receiver_free": free, "lane_open": lane}


def target_memberships(raw: np.ndarray, holder: int, mark_distance: float = 3.0,
                       lane_clear: float = 2.0, agents: np.ndarray | None = None,
                       defenders: np.ndarray | None = None) -> np.ndarray:
    """``M_H'`` (4, 1): 1 on the ball, else ``min(near_ball, free, lane)`` (module docstring).

    ``holder`` (an index into ``agents``, or -1), ``agents``, ``defenders``: as in
    :func:`local_states`.
    """
    ag, dfn = _roles(agents, defenders)
    pos, _, ball, _ = split_raw(raw)
    att, defenders = pos[ag], pos[dfn]
    near_ball = closeness_membership(np.linalg.norm(att - ball, axis=1), 5.0, 35.0)
    free = 1.0 - closeness_membership(openness(pos, ag, dfn), 0.0, 2.0 * mark_distance)
    lane = 1.0 - closeness_membership(lane_clearance(ball, att, defenders), 0.0,
                                      2.0 * lane_clear)
    m = np.minimum(np.minimum(near_ball, free), lane)
    if holder >= 0:
        m[holder] = 1.0
    return m[:, None]


# ----------------------------------------------------------------------------- the adapter

class PassingDrillTeam:
    """The four attackers of the passing drill as a :class:`hila.mas.HilaEnvironment`.

    See the module docstring for the cycle, states, actions, negotiation, R and memberships.

    Parameters
    ----------
    decision_steps : int
        Env steps (0.1 s each) a decision lasts; also the refusal time.
    max_decisions : int
        Decisions without a pass after which a cycle ends (a timeout).
    max_flight : int
        Env steps a played pass may take before it counts as failed.
    mark_distance, lane_clear : float
        Negotiation thresholds (m).
    negotiation : bool
        False: every pass request is played (no terms checked).
    bots : bool
        All four attackers played by the built-in bots (no agent actions; used by
        :func:`bot_pass_cycles`).
    noise : bool
        The simulator's kick and contest noise (off: deterministic physics, for tests).
    failure_reward : float
        ``R`` in [-1, 0] of the decision that ends a cycle without a completed pass
        (default 0; see the module docstring).
    """

    n_agents = N_ATTACKERS
    n_targets = 1
    n_local_states = (N_LOCAL_STATES,) * N_ATTACKERS
    n_actions = (N_ACTIONS,) * N_ATTACKERS

    def __init__(self, *, decision_steps: int = 5, max_decisions: int = 10, max_flight: int = 30,
                 mark_distance: float = 3.0, lane_clear: float = 2.0,
                 negotiation: bool = True, bots: bool = False, noise: bool = True,
                 failure_reward: float = 0.0) -> None:
        _check_counts(decision_steps=decision_steps, max_decisions=max_decisions,
                      max_flight=max_flight)
        if isinstance(failure_reward, (bool, np.bool_)) or not isinstance(
                failure_reward, (int, float, np.integer, np.floating)) \
                or not -1.0 <= failure_reward <= 0.0:
            raise ValueError(f"failure_reward must be a number in [-1, 0], got {failure_reward!r}")
        self.failure_reward = float(failure_reward)
        for name, v in (("mark_distance", mark_distance), ("lane_clear", lane_clear)):
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0 (m), got {v!r}")
        self.decision_steps, self.max_decisions = int(decision_steps), int(max_decisions)
        self.max_flight = int(max_flight)
        self.mark_distance, self.lane_clear = float(mark_distance), float(lane_clear)
        self.negotiation = bool(negotiation)
        self.vec = self._make_vec(bots=bool(bots), noise=bool(noise))
        self.geo = self.vec.geo
        self.players = np.arange(N_ATTACKERS, dtype=np.int64)
        self.agents = DRILL_AGENTS.copy()          # the agents' player indices (4,)
        self.defenders = DRILL_DEFENDERS.copy()    # the opponents' player indices (D,)
        self.n_team = N_ATTACKERS                  # team 0 = players [0, n_team)
        self.negotiators = [Negotiator(float(decision_steps), keep_log=False)
                            for _ in range(N_ATTACKERS)]
        self._restart = True
        self._decisions = 0
        self._M_H: np.ma.MaskedArray | None = None
        self._M_Hp: np.ndarray | None = None
        self.last_outcome = "running"

    def _make_vec(self, *, bots: bool, noise: bool):
        return soccer2d.make_vec(random_passing_drill(), 1, action_mode="skills", obs="raw",
                                 autoreset=False, controlled=() if bots else None, noise=noise)

    def _env_action(self, agent_skills: np.ndarray) -> np.ndarray:
        """The env's action for one step from the agents' skills (1, 4)."""
        return agent_skills

    # --- HilaEnvironment ----------------------------------------------------
    def reset(self, rng: np.random.Generator) -> None:
        """Start a cycle: a new random drill if the last cycle lost the ball, else go on."""
        if not isinstance(rng, np.random.Generator):
            raise TypeError("rng must be a numpy.random.Generator")
        fresh = self._restart
        if fresh:
            self.vec.reset(seed=int(rng.integers(0, 2 ** 62)))
            self._restart = False
        self._new_cycle(fresh_negotiators=fresh)

    def _new_cycle(self, fresh_negotiators: bool) -> None:
        """Cycle bookkeeping: no decisions, no memberships yet; new negotiators if asked."""
        if fresh_negotiators:
            self.negotiators = [Negotiator(float(self.decision_steps), keep_log=False)
                                for _ in range(N_ATTACKERS)]
        self._decisions = 0
        self._M_H, self._M_Hp = None, None

    def raw(self) -> np.ndarray:
        """E(t): the raw state vector (4 P + 4,): positions and velocities of players and ball.

        P = 6 in the drill (28 values), 22 in the match (92 values).
        """
        s = self.vec.state
        return np.concatenate([s.pos[0].ravel(), s.vel[0].ravel(), s.ball_pos[0],
                               s.ball_vel[0]])

    def holder(self) -> int:
        """The agent (index into ``agents``) on the ball, -1 if none."""
        hit = np.nonzero(self.agents == int(self.vec.state.ball_owner[0]))[0]
        return int(hit[0]) if hit.size else -1

    def _geo_kw(self) -> dict:
        return {"mark_distance": self.mark_distance, "lane_clear": self.lane_clear,
                "agents": self.agents, "defenders": self.defenders}

    def observe(self) -> np.ndarray:
        """Each agent's local state (4,) (:func:`local_states`)."""
        return local_states(self.raw(), self.holder(), **self._geo_kw())

    def interaction_memberships(self) -> np.ma.MaskedArray | None:
        return self._M_H

    def target_memberships(self) -> np.ndarray | None:
        return self._M_Hp

    def step(self, joint_action: np.ndarray) -> tuple[float, bool, dict]:
        """One decision of all four agents (HILA step 4); see the module docstring.

        Returns
        -------
        (R, done, info)
            ``info``: ``outcome`` (one of ``OUTCOMES``), ``holder``, ``requested`` (the
            receiver asked, -1), ``negotiation`` (``"accepted"``, ``"refused"`` or None),
            ``failed_terms``, ``ended`` (the scenario's episode is over), ``kicked`` (a pass
            was played), ``receiver`` (the agent who won it, -1), ``receiver_player`` (the
            player index of the teammate who won it, -1).
        """
        a = np.asarray(joint_action)
        if a.shape != (N_ATTACKERS,) or a.dtype.kind not in "iu":
            raise ValueError(f"joint_action must be {N_ATTACKERS} ints, got {a.dtype} {a.shape}")
        if np.any(a < 0) or np.any(a >= N_ACTIONS):
            raise ValueError(f"actions must be in [0, {N_ACTIONS}), got {a.tolist()}")
        s = self.vec.state
        h = self.holder()
        t = float(s.step[0])
        for neg in self.negotiators:
            neg.tick(t)
        raw = self.raw()
        info = {"holder": h, "requested": -1, "negotiation": None, "failed_terms": (),
                "kicked": False, "receiver": -1}
        receiver = -1
        if h >= 0 and a[h] >= 1:
            r = _mates(h)[int(a[h]) - 1]
            info["requested"] = r
            terms = pass_terms(raw, r, **self._geo_kw()) if self.negotiation else {}
            if self.negotiators[h].state is NegotiationState.WAITING and \
                    self.negotiators[r].state is NegotiationState.WAITING:
                res = negotiate_pass(self.negotiators[h], self.negotiators[r], terms, t)
                info["negotiation"] = "accepted" if res.accepted else "refused"
                info["failed_terms"] = res.failed_terms
                receiver = r if res.accepted else -1
            else:
                info["negotiation"] = "refused"
                info["failed_terms"] = ("busy",)

        def act(kicked: bool) -> np.ndarray:
            return self._env_action(self._skill_actions(a, h, receiver, kicked))

        outcome, winner_p, kicked, ended = _play(
            self.vec, act, int(self.agents[h]) if h >= 0 else -1, self.decision_steps,
            self.max_flight, pass_planned=receiver >= 0, n_team=self.n_team)
        hit = np.nonzero(self.agents == winner_p)[0]
        winner = int(hit[0]) if winner_p >= 0 and hit.size else -1
        info["kicked"], info["receiver"], info["receiver_player"] = kicked, winner, winner_p
        if receiver >= 0:
            ev = (NegotiationEvent.TASK_FINISHED if outcome == "completed"
                  else NegotiationEvent.EXCEPTION)
            t_end = float(self.vec.state.step[0])
            for ag in (self.negotiators[h], self.negotiators[receiver]):
                ag.fire(ev, t_end)
                if ev is NegotiationEvent.EXCEPTION:
                    ag.fire(NegotiationEvent.RESTORE_FAILED, t_end)
        self._decisions += 1
        if ended and outcome == "running":
            outcome = "lost"
        if outcome == "running" and self._decisions >= self.max_decisions:
            outcome = "timeout"
        info["outcome"], info["ended"] = outcome, ended
        self.last_outcome = outcome
        # memberships of step (7)
        if kicked and h >= 0:
            row = np.zeros((N_ATTACKERS, N_ATTACKERS))
            mask = np.ones((N_ATTACKERS, N_ATTACKERS), dtype=bool)
            mask[h, :] = False            # only the passer's row is observed ...
            mask[h, h] = True             # ... without the diagonal
            if outcome == "completed" and winner >= 0:
                row[h, winner] = 1.0
            self._M_H = np.ma.MaskedArray(row, mask=mask)
        else:
            self._M_H = None
        self._M_Hp = target_memberships(self.raw(), self.holder(), **self._geo_kw())
        self._restart = ended or outcome in ("failed", "lost")
        R = 1.0 if outcome == "completed" else 0.0 if outcome == "running" \
            else self.failure_reward
        return R, outcome != "running", info

    # --- skills -------------------------------------------------------------
    def _skill_actions(self, a: np.ndarray, h: int, receiver: int, kicked: bool) -> np.ndarray:
        """The attackers' discrete skills (1, 4) for one env step of the current decision.

        Directions (keep, get_open, clear_lane) are snapped to the nearest of the eight
        ``dribble_<deg>`` skills (team 0's attacking frame is the pitch's own frame).
        """
        s = self.vec.state
        pos = s.pos[0, self.agents]
        ball = s.ball_pos[0]
        defenders = s.pos[0, self.defenders]
        out = np.zeros((1, N_ATTACKERS), dtype=np.int64)
        for i in range(N_ATTACKERS):
            if i == h:
                if kicked:
                    out[0, i] = SKILL_HOLD                      # the passer after his kick
                elif receiver >= 0:                 # pass_k: k = receiver's roster rank
                    ph, pr = int(self.agents[h]), int(self.agents[receiver])
                    out[0, i] = skills.N_FIXED_SKILLS + pr - (pr > ph)
                else:
                    out[0, i] = _dribble_skill(pos[i] - _nearest(defenders, pos[i]))
            elif kicked and i == receiver:
                out[0, i] = SKILL_INTERCEPT
            else:
                act = int(a[i])
                if act == 0:
                    out[0, i] = SKILL_HOLD
                elif act == 1:
                    out[0, i] = SKILL_GO_HOME
                elif act == 2:                                  # get_open
                    out[0, i] = _dribble_skill(pos[i] - _nearest(defenders, pos[i]))
                else:                                           # clear_lane
                    seg = pos[i] - ball
                    n = np.array([-seg[1], seg[0]])
                    j = int(np.argmin([lane_clearance(ball, pos[i:i + 1], defenders[k:k + 1])[0]
                                       for k in range(len(defenders))]))
                    out[0, i] = _dribble_skill(-n if (defenders[j] - ball) @ n > 0 else n)
        return out


class MatchPassingTeam(PassingDrillTeam):
    """The passing learner inside the full 11 v 11 match (``full_match``).

    E(t) is the match's raw state: positions and velocities of the 22 players and the ball
    (92 values, :meth:`raw`). The agents of a cycle are team 0's outfield player on the ball
    (agent 0, the holder) and his three nearest outfield teammates (agents 1-3, nearest
    first), chosen in :meth:`reset`; everyone else is played by the bots (team 1 entirely,
    team 0's other seven players and its keeper). The opponents of the local states and the
    negotiation terms are the eleven players of team 1. A cycle, the actions, the
    negotiation, R and the memberships are the drill's (:class:`PassingDrillTeam`); an
    agent slot keeps its role from cycle to cycle (H[0, j]: the holder's passes to his
    j-th nearest teammate). Between cycles the bots play on until a team-0 outfield
    player has the ball; the match restarts (new seed from the cycle's ``rng``) only when
    its ``length_steps`` are over.

    Parameters
    ----------
    length_steps : int
        Steps of one match (0.1 s each).
    max_wait : int
        Env steps the bots may play, between cycles, for team 0 to win the ball back
        (a new match after that).
    decision_steps, max_decisions, max_flight, mark_distance, lane_clear, negotiation
        As in :class:`PassingDrillTeam`.
    noise, failure_reward
        As in :class:`PassingDrillTeam`.
    """

    N_TEAM = 11
    KEEPER = 0

    def __init__(self, *, length_steps: int = 3000, max_wait: int = 3000, **kw) -> None:
        _check_counts(length_steps=length_steps, max_wait=max_wait)
        if "bots" in kw:
            raise TypeError("MatchPassingTeam has no bots option (the bots play the others)")
        self.length_steps, self.max_wait = int(length_steps), int(max_wait)
        super().__init__(**kw)
        self.team0 = np.arange(self.N_TEAM, dtype=np.int64)
        self.outfield = self.team0[self.team0 != self.KEEPER]
        self.agents = self.outfield[:N_ATTACKERS].copy()
        self.defenders = np.arange(self.N_TEAM, 2 * self.N_TEAM, dtype=np.int64)
        self.n_team = self.N_TEAM

    def _make_vec(self, *, bots: bool, noise: bool):
        return soccer2d.make_vec(full_match(self.length_steps), 1, action_mode="controls",
                                 obs="raw", autoreset=False,
                                 controlled=tuple(range(self.N_TEAM)), noise=noise)

    def _env_action(self, agent_skills: np.ndarray):
        """Team 0's controls (1, 11): the bots' rules, the agents' skills over them."""
        s = self.vec.state
        c = bot_controls(s, self.geo, self.team0)
        c.overwrite(self.agents, skills.skill_controls(s, self.geo, self.agents, agent_skills))
        return c

    def reset(self, rng: np.random.Generator) -> None:
        """Start a cycle: bots play until a team-0 outfield player has the ball; pick agents."""
        if not isinstance(rng, np.random.Generator):
            raise TypeError("rng must be a numpy.random.Generator")
        s = self.vec.state
        waited = 0
        while True:
            if self._restart or waited >= self.max_wait:
                self.vec.reset(seed=int(rng.integers(0, 2 ** 62)))
                self._restart, waited = False, 0
            owner = int(s.ball_owner[0])
            if owner in self.outfield:
                break
            _, _, term, trunc, _ = self.vec.step(bot_controls(s, self.geo, self.team0))
            self._restart = bool(term[0] or trunc[0])
            waited += 1
        mates = self.outfield[self.outfield != owner]
        d = np.linalg.norm(s.pos[0, mates] - s.pos[0, owner], axis=1)
        self.agents = np.concatenate([[owner], mates[np.argsort(d, kind="stable")[:3]]])
        self._new_cycle(fresh_negotiators=True)      # new agents, new negotiators

    def step(self, joint_action: np.ndarray) -> tuple[float, bool, dict]:
        """One decision (:meth:`PassingDrillTeam.step`); the match goes on after a loss."""
        R, done, info = super().step(joint_action)
        self._restart = bool(info["ended"])
        info["agents"] = self.agents.tolist()
        return R, done, info


def _check_counts(**counts) -> None:
    """Raise ValueError unless every value is an integer >= 1."""
    for name, v in counts.items():
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise ValueError(f"{name} must be an integer >= 1, got {v!r}")


def _nearest(points: np.ndarray, x: np.ndarray) -> np.ndarray:
    return points[int(np.argmin(np.linalg.norm(points - x, axis=1)))]


def _dribble_skill(direction: np.ndarray) -> int:
    """The ``dribble_<deg>`` skill (3-10) nearest to ``direction`` (team 0's frame)."""
    k = int(np.round(np.arctan2(direction[1], direction[0]) / (np.pi / 4))) % 8
    return DRIBBLE_SKILL0 + k


def _play(vec, act: Callable[[bool], np.ndarray], h: int, decision_steps: int,
          max_flight: int, pass_planned: bool,
          n_team: int = N_ATTACKERS) -> tuple[str, int, bool, bool]:
    """Step ``vec`` for one decision; a pass kicked by player ``h`` is followed until decided.

    ``act(kicked)`` gives the env's action for one step. A pass is completed when, after
    ``h`` kicked the ball away, another player of his team (players ``[0, n_team)``) wins
    it (the drill's own passing reward).

    Returns
    -------
    (outcome, winner, kicked, ended)
        ``outcome``: ``"completed"`` (a teammate of ``h`` won the ball), ``"failed"`` (the
        pass was lost, came back to ``h`` or died), ``"lost"`` (the ball was lost without a
        pass, or the drill ended), or ``"running"``; ``winner``: the teammate who received
        it (-1); ``kicked``: whether ``h`` kicked the ball away; ``ended``: the drill's
        episode is over (the next cycle must restart it).
    """
    s = vec.state
    kicked, flight, n = False, 0, 0
    while True:
        prev_owner = int(s.ball_owner[0])
        _, _, term, trunc, _ = vec.step(act(kicked))
        n += 1
        owner = int(s.ball_owner[0])
        ended = bool(term[0] or trunc[0])
        if not kicked and h >= 0 and prev_owner == h and owner != h:
            if owner >= n_team:                  # tackled on the ball
                return "lost", -1, False, ended
            kicked = True
        if kicked and 0 <= owner < n_team and owner != h:
            return "completed", owner, True, ended
        if ended:
            return ("failed" if kicked else "lost"), -1, kicked, True
        if kicked:
            flight += 1
            if owner == h or owner >= n_team or flight >= max_flight:
                return "failed", -1, True, False
        elif n >= decision_steps and not pass_planned or n >= decision_steps + 2:
            return "running", -1, False, False


def bot_pass_cycles(n_cycles: int, rng: np.random.Generator, *, decision_steps: int = 5,
                    max_decisions: int = 10, max_flight: int = 30) -> list[str]:
    """The bots' own passing (all four attackers played by ``bot_controls``), measured per cycle.

    A cycle is cut the same way as :class:`PassingDrillTeam`'s: from a holder on the ball to
    his pass being decided, the ball lost, or ``max_decisions * decision_steps`` env steps
    without a pass; the drill restarts at a random placement after a failure or loss.

    Returns
    -------
    list of str, length ``n_cycles``
        Each cycle's outcome: ``"completed"``, ``"failed"``, ``"lost"`` or ``"timeout"``.
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator")
    env = PassingDrillTeam(decision_steps=decision_steps, max_decisions=max_decisions,
                           max_flight=max_flight, bots=True)
    vec, none = env.vec, np.zeros((1, 0), dtype=np.int64)
    out = []
    for _ in range(n_cycles):
        env.reset(rng)
        outcome = "running"
        for _ in range(max_decisions):
            h = env.holder()
            outcome, _, _, ended = _play(
                vec, lambda kicked: none, h,
                decision_steps, max_flight, pass_planned=False)
            if outcome != "running":
                break
        outcome = "timeout" if outcome == "running" else outcome
        env._restart = ended or outcome in ("failed", "lost")
        out.append(outcome)
    return out
