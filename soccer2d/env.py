"""The native batch API: :func:`make_vec` and :class:`VecEnv`.

A :class:`VecEnv` runs ``num_envs`` copies of one scenario as one struct of
arrays. Agents control the players listed in ``controlled``; the built-in
bots play everyone else.

Auto-reset: with ``autoreset=True`` (the default) an env whose episode ended
in ``step`` is reset at once, in the same call. The returned observation is
then the first observation of the new episode; the last observation of the
finished episode is in ``info["final_obs"]`` (rows of envs that did not end
are the current observation) and ``info["done"]`` marks those envs. This is
Stable-Baselines3's convention ("same-step" reset). With ``autoreset=False``
the finished envs keep their final state and ``step`` refuses to continue
until :meth:`VecEnv.reset` is called.

Seeding follows Gymnasium: ``reset(seed=s)`` gives env ``i`` the seed
``s + i``, so env ``i`` of a batch equals a single env reset with seed
``s + i`` (see :mod:`soccer2d.rng`).
"""

from __future__ import annotations

import inspect
from typing import Any, Optional

import numpy as np

from . import observations as obs_mod
from . import physics, restarts
from . import rng as rng_mod
from ._jit import jit
from .actions import commands, grf
from .actions.grf import _grf_kernel, _magnet_kernel, spend_one_touch
from .bots import _bot_kernel
from .config import make_config
from .controls import FIELDS, Controls, as_index, validate_controls
from .input_checks import check_num_envs, refuse_masked
from .scenarios import SCENARIOS, Scenario, get_scenario, place
from .state import WorldState

ACTION_MODES = ("grf", "commands", "skills", "controls")
REWARD_MODES = ("scoring", "scoring,checkpoints")
N_CHECKPOINTS = 10
#: Largest ``time_limit``: the step counters are int64.
_MAX_TIME_LIMIT = 2**62


def _split_kwargs(scenario: str | Scenario, kwargs: dict[str, Any]):
    scen_kw: dict[str, Any] = {}
    if isinstance(scenario, str) and scenario in SCENARIOS:
        params = inspect.signature(SCENARIOS[scenario]).parameters
        scen_kw = {k: kwargs.pop(k) for k in list(kwargs) if k in params}
    return scen_kw, kwargs



@jit
def _outcome_kernel(ev_int, ev_caught, team, agent_team, end_flags, step_count, time_limit,
                    scoring, rewards, terminated, truncated, done, ball_owner, owned_team):
    """End of episode and scoring reward of every env after a physics step; True if any ended.

    ``ev_int`` / ``ev_caught``: the buffers of :func:`soccer2d.physics.new_events`.
    ``end_flags`` (4,) bool: end on a goal, on the ball out, on a catch, on a change of
    possession: a player winning the ball for the team that did not own it last
    (``owned_team`` (B,), the team of the last player who owned the ball, updated here from
    ``ball_owner``; at reset the scenario's ``kickoff_team``, or -1: nobody, so the first
    possession changes nothing). As GRF's ``prev_ball_owned_team``, which is set only while
    a player owns the ball, a kick by a player who never owned it (a one-touch pass) leaves
    the possession where it was.
    ``truncated`` is the time limit reached without ``terminated``. With ``scoring``,
    ``rewards`` (B, N) gets +1 where the agent's team scored, -1 where the other did, else 0.
    """
    B, N = step_count.shape[0], agent_team.shape[0]
    any_done = False
    for b in range(B):
        goal = ev_int[0, b]
        term = False
        if end_flags[0] and goal >= 0:
            term = True
        if end_flags[1] and ev_int[1, b] != physics.NO_OUT:
            term = True
        if end_flags[2] and ev_caught[b]:
            term = True
        if end_flags[3]:
            w = ev_int[4, b]
            if w >= 0 and owned_team[b] >= 0 and team[w] != owned_team[b]:
                term = True
        if ball_owner[b] >= 0:
            owned_team[b] = team[ball_owner[b]]
        trunc = step_count[b] >= time_limit and not term
        terminated[b] = term
        truncated[b] = trunc
        done[b] = term or trunc
        if term or trunc:
            any_done = True
        if scoring:
            for n in range(N):
                if goal < 0:
                    rewards[b, n] = 0.0
                elif goal == agent_team[n]:
                    rewards[b, n] = 1.0
                else:
                    rewards[b, n] = -1.0
    return any_done


# Segments of the packed constants of :func:`_grf_step_kernel` (see VecEnv._setup_kernels).
(_F_PRM, _F_GRF, _F_BOT, _F_R, _F_G, _F_SIGN, _F_HOME, _F_BOXLO, _F_BOXHI, _F_DIRS, _F_FLIP,
 _F_OBS, _NF) = range(13)
(_I_TEAM, _I_ROLE, _I_CTRL, _I_BOTS, _I_AGENT_TEAM, _I_ACTIVE, _I_SLOT, _I_SCALARS, _NI) = range(9)
_B_IS_GK, _B_IS_DIR, _B_END, _NB = range(4)
_HEADER = (_NF + 1) + (_NI + 1) + (_NB + 1)


def _pack(segments: list, dtype, base: int = 0) -> tuple[np.ndarray, list[int]]:
    """Concatenate 1-D segments; return the array and the segment offsets (plus ``base``)."""
    parts = [np.ascontiguousarray(x, dtype=dtype).ravel() for x in segments]
    offsets = [base]
    for x in parts:
        offsets.append(offsets[-1] + x.size)
    return np.concatenate(parts) if parts else np.zeros(0, dtype), offsets


@jit
def _seg(a, header, k):
    """Segment ``k`` of a packed array whose offsets are ``header[k]``, ``header[k + 1]``."""
    return a[header[k]:header[k + 1]]


@jit
def _grf_step_kernel(actions, pos, vel, facing, ball_pos, ball_vel, ball_owner, ball_air,
                     last_touch, score, step_count, cooldown, stun, pressure, sticky_dir, sprint,
                     dribble, shot_hold, shot_touch, one_touch, one_touch_steps, owned_team, keys,
                     counters, cf, cb, fk, ik, bk, ev_int, ev_caught, rewards, flags, obs, do_outcome,
                     do_obs):
    """One whole ``grf`` step in one call: the bots', then the agents' controls, the physics,
    (``do_outcome``) :func:`_outcome_kernel`, (``do_obs``) the ``simple`` observation.

    It only calls the kernels of :mod:`soccer2d.bots`, :mod:`soccer2d.actions.grf`,
    :mod:`soccer2d.physics` and :mod:`soccer2d.observations` (one copy of every rule). Handing
    arrays from Python to a compiled function costs about 0.2 us each, so the constants come
    packed in ``fk`` (float64), ``ik`` (int64, offsets first) and ``bk`` (bool), the controls in
    ``cf`` (float64 (3, B, P, 2): move, face, kick_vel) and ``cb`` (bool (6, B, P): sprint,
    dribble, kick, kick_loft, tackle, catch) and the flags in ``flags`` (bool (3, B):
    terminated, truncated, done).
    Returns -1 (nothing changed) if an action is outside ``[0, n_actions)``, else 1 if an
    episode ended (``do_outcome``), else 0.
    """
    B, N = actions.shape
    hf = ik[0:_NF + 1]
    hi = ik[_NF + 1:_NF + _NI + 2]
    hb = ik[_NF + _NI + 2:_HEADER]
    P = pos.shape[1]
    isc = _seg(ik, hi, _I_SCALARS)
    n_actions, keeper_strategy, time_limit, scoring = isc[0], isc[1], isc[3], isc[4]
    ai = isc[5]
    for b in range(B):
        for m in range(N):
            if actions[b, m] < 0 or actions[b, m] >= n_actions:
                return -1
    prm, grf_prm, bot_prm = _seg(fk, hf, _F_PRM), _seg(fk, hf, _F_GRF), _seg(fk, hf, _F_BOT)
    R, G, sign = _seg(fk, hf, _F_R), _seg(fk, hf, _F_G), _seg(fk, hf, _F_SIGN)
    home = _seg(fk, hf, _F_HOME).reshape((P, 2))
    box_x_lo, box_x_hi = _seg(fk, hf, _F_BOXLO), _seg(fk, hf, _F_BOXHI)
    directions = _seg(fk, hf, _F_DIRS).reshape((-1, 2))
    team, role, ctrl = _seg(ik, hi, _I_TEAM), _seg(ik, hi, _I_ROLE), _seg(ik, hi, _I_CTRL)
    bots = _seg(ik, hi, _I_BOTS)
    is_gk, is_dir = _seg(bk, hb, _B_IS_GK), _seg(bk, hb, _B_IS_DIR)
    move, face, kick_vel = cf[0], cf[1], cf[2]
    c_sprint, c_dribble, kick, kick_loft, tackle, catch = cb[0], cb[1], cb[2], cb[3], cb[4], cb[5]
    if bots.shape[0] > 0:
        _bot_kernel(bots, bots, keeper_strategy, ai, pos, vel, ball_pos, ball_vel, ball_air,
                    ball_owner, team, role, sign, home, bot_prm, R, G, move, c_sprint, c_dribble,
                    face, kick, kick_vel, kick_loft, tackle, catch)
    for b in range(B):   # the GRF kernel writes kicks only for kick actions: idle them first
        for m in range(N):
            n = ctrl[m]
            kick[b, n] = False
            kick_loft[b, n] = False
            kick_vel[b, n, 0], kick_vel[b, n, 1] = 0.0, 0.0
    _grf_kernel(actions, ctrl, ctrl, pos, vel, facing, sticky_dir, sprint, dribble, ball_owner,
                shot_hold, shot_touch, team, is_gk, directions, is_dir, grf_prm[0], grf_prm[1],
                grf_prm[2], grf_prm[3], grf_prm[4], grf_prm[5], grf_prm[6] > 0.5, move, c_sprint,
                c_dribble, face, kick, kick_vel, kick_loft, tackle, catch, ball_pos, ball_vel,
                ball_air, one_touch, one_touch_steps)
    if grf_prm[6] > 0.5:
        _magnet_kernel(ctrl, ctrl, pos, ball_pos, ball_vel, ball_owner, stun, team, is_gk, move, face,
                       one_touch)
    physics._step_kernel(pos, vel, facing, ball_pos, ball_vel, ball_owner, ball_air, last_touch,
                         score, step_count, cooldown, stun, pressure, sprint, dribble, keys,
                         counters, move, c_sprint, c_dribble, face, kick, kick_vel, kick_loft,
                         tackle, catch, team, is_gk, box_x_lo, box_x_hi, prm, ev_int[0],
                         ev_int[1], ev_int[2], ev_caught, ev_int[3], ev_int[4], ev_int[5])
    spend_one_touch(ev_int[3], one_touch, one_touch_steps)
    ended = 0
    if do_outcome:
        if _outcome_kernel(ev_int, ev_caught, team, _seg(ik, hi, _I_AGENT_TEAM),
                           _seg(bk, hb, _B_END), step_count, time_limit, scoring != 0, rewards,
                           flags[0], flags[1], flags[2], ball_owner, owned_team):
            ended = 1
    if do_obs:
        osc = _seg(fk, hf, _F_OBS)
        slot = _seg(ik, hi, _I_SLOT).reshape((N, P))
        rows = np.arange(B)
        obs_mod._simple_kernel(pos, vel, ball_pos, ball_vel, ball_owner, team, ctrl, slot,
                               _seg(ik, hi, _I_ACTIVE), _seg(fk, hf, _F_FLIP), osc[0], osc[1],
                               rows, obs)
    return ended


_NO_OBS = np.zeros((1, 1, 115), dtype=np.float32)   # placeholder when the step call skips obs

class VecEnv:
    """A batch of soccer envs (see the module docstring).

    Parameters
    ----------
    scenario : str or Scenario
        A name from :data:`soccer2d.scenarios.SCENARIOS` or a Scenario.
    num_envs : int
        Batch size B.
    seed : int, optional
        Seed of the first reset.
    controlled : sequence of int, optional
        Players driven by agents (default: the scenario's). ``()`` = bots only.
    action_mode : {"grf", "commands", "skills"}
        ``grf``: int (B, N) in [0, 19); ``commands``: float (B, N, 3);
        ``skills``: int (B, N) in [0, n_actions); ``controls``: a
        :class:`~soccer2d.controls.Controls` of shape (B, N, ...) — any policy
        that computes low-level intents itself (e.g. a keeper strategy of
        :mod:`soccer2d.goalkeeping`).
    obs : {"raw", "simple", "minimap", "tabular"}
    rewards : {"scoring", "scoring,checkpoints"}
        Scoring scenarios only: add GRF's checkpoint reward (+0.1 for each
        tenth of the distance from the centre line to the opponents' goal that
        the team first carries the ball through; unclaimed checkpoints are paid
        on scoring, so a goal is worth 2 in all).
    academy_rule : bool
        Also end on a change of possession (GRF's academy drills).
    bot_skill : bool
        ``skills`` mode only: one more skill action, the last index
        (``n_actions - 1``), "play this step as soccer2d's bot would" (the
        scenario's ``bot_ai``), so that a layered learner can leave a player
        to the bots where it has learned nothing better.
    time_limit : int, optional
        Override the scenario's time limit (steps).
    autoreset : bool
    **config
        Scenario parameters (e.g. ``n_forwards``), pitch and physics keys
        (see :func:`soccer2d.config.make_config`).
    """

    def __init__(self, scenario: str | Scenario = "academy_3_vs_1", num_envs: int = 1, *,
                 seed: Optional[int] = None, controlled: Optional[tuple[int, ...]] = None,
                 action_mode: str = "grf", obs: str = "simple", rewards: str = "scoring",
                 academy_rule: bool = False, time_limit: Optional[int] = None,
                 autoreset: bool = True, bot_skill: bool = False, **config: Any):
        num_envs = check_num_envs(num_envs)
        scen_kw, config = _split_kwargs(scenario, dict(config))
        self.pitch, self.physics = make_config(**config)
        if isinstance(scenario, Scenario):
            if scen_kw:
                raise KeyError(f"scenario parameters {sorted(scen_kw)} need a scenario name")
            scen = scenario
        else:
            scen = get_scenario(scenario, **scen_kw)
        self.scenario = scen.scaled(self.pitch)
        if not isinstance(action_mode, str) or action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {ACTION_MODES}, got {action_mode!r}")
        if not isinstance(obs, str) or obs not in obs_mod.OBS_NAMES:
            raise ValueError(f"obs must be one of {obs_mod.OBS_NAMES}, got {obs!r}")
        if not isinstance(rewards, str) or rewards not in REWARD_MODES:
            raise ValueError(f"rewards must be one of {REWARD_MODES}, got {rewards!r}")
        if rewards != "scoring" and self.scenario.reward != "scoring":
            raise ValueError(f"checkpoint rewards apply to scoring scenarios, not {self.scenario.name}")
        if time_limit is not None and (not isinstance(time_limit, (int, np.integer))
                                       or isinstance(time_limit, bool)
                                       or not 1 <= time_limit <= _MAX_TIME_LIMIT):
            raise ValueError(f"time_limit must be an integer in [1, {_MAX_TIME_LIMIT}], "
                             f"got {time_limit!r}")
        if seed is not None and (not isinstance(seed, (int, np.integer)) or isinstance(seed, bool)
                                 or seed < 0):
            raise ValueError(f"seed must be an integer >= 0 or None, got {seed!r}")
        self.roster = self.scenario.roster()
        P = self.roster.n_players
        if controlled is not None and (isinstance(controlled, (str, bytes))
                                       or not hasattr(controlled, "__iter__")):
            raise TypeError(f"controlled must be a sequence of player indices, got {controlled!r}")
        ctrl = self.scenario.controlled if controlled is None else tuple(controlled)
        for c in ctrl:
            if not isinstance(c, (int, np.integer)) or isinstance(c, bool) or not 0 <= c < P:
                raise ValueError(f"controlled players must be indices in [0, {P}), got {ctrl!r}")
        if len(set(ctrl)) != len(ctrl):
            raise ValueError(f"controlled players must be distinct, got {ctrl!r}")
        self.controlled = np.array(ctrl, dtype=np.int64)
        self.bots = np.array([p for p in range(P) if p not in ctrl], dtype=np.int64)
        self._ctrl_index = as_index(self.controlled)
        from .bots import bot_controls_into
        self._bot_controls_into = bot_controls_into
        self.num_envs = num_envs
        self.n_agents = len(ctrl)
        self.action_mode, self.obs_name, self.rewards = action_mode, obs, rewards
        self.checkpoints = rewards == "scoring,checkpoints"
        for name, flag in (("academy_rule", academy_rule), ("autoreset", autoreset),
                           ("bot_skill", bot_skill)):
            if not isinstance(flag, (bool, np.bool_)):
                raise TypeError(f"{name} must be a bool, got {flag!r}")
        if bot_skill and action_mode != "skills":
            raise ValueError(f"bot_skill adds a skill action: it needs action_mode='skills', "
                             f"got action_mode={action_mode!r}")
        self.bot_skill = bool(bot_skill)
        self.academy_rule = bool(academy_rule)
        self.time_limit = int(time_limit if time_limit is not None else self.scenario.time_limit)
        self.autoreset = bool(autoreset)
        self.geo = physics.Geometry(self.roster, self.pitch, self.physics)
        self.agent_team = self.geo.team[self.controlled]
        if self.action_mode == "skills":
            from . import skills
            self._skills = skills
            # The pass skills depend on the team size: one count per controlled player.
            self.n_actions = np.array([skills.n_skill_actions(self.roster, p) + self.bot_skill
                                       for p in ctrl], dtype=np.int64)
        else:
            self.n_actions = {"grf": grf.N_ACTIONS, "commands": len(commands.COMMAND_NAMES),
                              "controls": 0}[action_mode]
        self._simple = obs_mod.SimpleLayout(self.geo, self.controlled) if obs == "simple" else None
        self.state = WorldState.zeros(self.num_envs, P)
        self._stack: Optional[np.ndarray] = None
        self._claimed = np.zeros((self.num_envs, 2), dtype=np.int64)
        self._done = np.zeros(self.num_envs, dtype=bool)
        self._full = Controls.idle(self.num_envs, P)
        self._reset_seed = seed
        self._needs_reset = True
        self._setup_kernels()

    def _setup_kernels(self) -> None:
        """Constants of the one-call step (:func:`_grf_step_kernel`) and :func:`_outcome_kernel`."""
        from . import skills
        from .bots import _check_keeper_strategy, check_ai
        from .goalkeeping import BISECTOR
        scen, geo, ph = self.scenario, self.geo, self.physics
        P = self.roster.n_players
        self._end_flags = np.array([scen.end_on_goal, scen.end_on_out, scen.end_on_catch,
                                    scen.end_on_possession_change or self.academy_rule],
                                   dtype=np.bool_)
        self._agent_team = np.ascontiguousarray(self.agent_team, dtype=np.int64)
        # The one-call step covers the grf action mode with at least one agent.
        self._one_call = self.action_mode == "grf" and self.n_agents > 0
        if not self._one_call:
            return
        A = skills._arrays(geo)
        ks = _check_keeper_strategy(BISECTOR)
        bots = np.ascontiguousarray(self.bots, dtype=np.int64)
        ctrl = np.ascontiguousarray(self.controlled, dtype=np.int64)
        if bots.size:
            skills._players_cols(A, bots, P)       # validates the bot players once
        N = ctrl.size
        if self._simple is not None:
            lay = self._simple
            slot, active, flip, obs_sc = lay.slot, lay.active, lay.flip, [lay.scale, lay.dt]
        else:   # placeholders (the kernel skips the observation)
            slot, active, flip, obs_sc = np.zeros((N, P)), np.zeros(N), np.zeros(N), [1.0, 1.0]
        grf_prm = [geo.pitch.goal_width / 2.0, geo.pitch.half_length, ph.ball_decay, ph.dt,
                   ph.max_kick_speed, ph.loft_steps_per_mps, 1.0 if ph.grf_controls else 0.0]
        f_segments = [geo.params, grf_prm, A.prm, A.R, A.G, A.sign, A.home, geo.box_x_lo,
                      geo.box_x_hi, grf.DIRECTIONS, flip, obs_sc]
        i_segments = [geo.team, A.role, ctrl, bots, self._agent_team, active, slot,
                      [grf.N_ACTIONS, ks, scen.kickoff_team, self.time_limit,
                       int(scen.reward == "scoring"), check_ai(scen.bot_ai)]]
        b_segments = [geo.is_gk, grf._IS_DIR, self._end_flags]
        fk, hf = _pack(f_segments, np.float64)
        ik_body, hi = _pack(i_segments, np.int64, base=_HEADER)
        bk, hb = _pack(b_segments, np.bool_)
        self._fk, self._bk = fk, bk
        self._ik = np.concatenate([np.array(hf + hi + hb, dtype=np.int64), ik_body])
        # The agents' and the bots' controls, packed (the fields of self._full are views).
        B = self.num_envs
        self._cf = np.zeros((3, B, P, 2))
        self._cb = np.zeros((6, B, P), dtype=np.bool_)
        cf, cb = self._cf, self._cb
        self._full = Controls(move=cf[0], sprint=cb[0], dribble=cb[1], face=cf[1], kick=cb[2],
                              kick_vel=cf[2], kick_loft=cb[3], tackle=cb[4], catch=cb[5])
        self._act_shape = (B, N)

    # --- spaces ------------------------------------------------------------
    @property
    def obs_shape(self) -> tuple[int, ...]:
        """Shape of one agent's observation."""
        if self.obs_name == "raw":
            return (4 * self.roster.n_players + 4,)
        if self.obs_name == "simple":
            return (115,)
        if self.obs_name == "minimap":
            return (obs_mod.SMM_HEIGHT, obs_mod.SMM_WIDTH, 4 * obs_mod.SMM_FRAMES)
        return ()

    @property
    def n_states(self) -> int:
        """Size of the ``tabular`` observation's state space."""
        return obs_mod.TABULAR_SIZE

    # --- reset -------------------------------------------------------------
    def _place(self, mask: np.ndarray, idx: Optional[np.ndarray] = None) -> None:
        """Put the envs of ``mask`` (B,) bool (their indices ``idx``, if known) at the start."""
        s = self.state
        if idx is None:
            idx = np.flatnonzero(mask)
        place(s, self.scenario, idx)  # integer indices: far cheaper than a mask on big batches
        if self.scenario.randomize is not None:
            # Only the envs being reset draw, so each env's stream is its own.
            counters = s.counters[mask]
            u = np.zeros((self.num_envs, self.scenario.n_random))
            u[mask] = rng_mod.uniform(s.keys[mask], counters, self.scenario.n_random)
            s.counters[mask] = counters
            self.scenario.randomize(s, mask, u, self.pitch)
        self._claimed[idx] = 0
        self._done[idx] = False

    def episode_rows(self, idx: np.ndarray) -> dict[str, Any]:
        """A copy of everything envs ``idx`` carry from step to step (for :meth:`put_episode_rows`).

        That is their :class:`WorldState`, the checkpoints claimed and, for ``minimap``,
        the stacked frames: putting it back undoes any steps taken since.
        """
        idx = np.asarray(idx, dtype=np.int64)
        rows: dict[str, Any] = {"state": self.state.take(idx), "claimed": self._claimed[idx].copy()}
        if self._stack is not None:
            rows["stack"] = self._stack[idx].copy()
        return rows

    def put_episode_rows(self, idx: np.ndarray, rows: dict[str, Any]) -> None:
        """Put back what :meth:`episode_rows` copied for the same envs ``idx``."""
        idx = np.asarray(idx, dtype=np.int64)
        self.state.put(idx, rows["state"])
        self._claimed[idx] = rows["claimed"]
        if "stack" in rows:
            self._stack[idx] = rows["stack"]

    def reset(self, seed: Optional[int] = None) -> tuple[np.ndarray, dict]:
        """Reset every env. Returns (obs (B, N, ...), info)."""
        if seed is None:
            seed = self._reset_seed
            self._reset_seed = None
        s = self.state
        if seed is not None:
            if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
                raise ValueError(f"seed must be an integer >= 0 or None, got {seed!r}")
            s.keys[:] = rng_mod.keys_from_seeds(range(int(seed), int(seed) + self.num_envs))
            s.counters[:] = 0
        elif not s.keys.any():
            # Never seeded: fresh entropy, as Gymnasium does for reset(seed=None).
            s.keys[:] = rng_mod.keys_from_generator(np.random.default_rng(), self.num_envs)
        self._place(np.ones(self.num_envs, dtype=bool))
        self._stack = None
        self._needs_reset = False
        return self._observe(), {"score": s.score.copy()}

    # --- step --------------------------------------------------------------
    def _controls(self, actions: np.ndarray) -> Controls:
        s, geo = self.state, self.geo
        B, N = self.num_envs, self.n_agents
        full = self._full
        full.clear()
        if self.bots.size:
            self._bot_controls_into(s, geo, self.bots, full, self.bots, ai=self.scenario.bot_ai)
        if not N:
            a = np.asarray(actions) if not isinstance(actions, Controls) else None
            if a is None or a.shape[:2] != (B, 0):
                raise ValueError(f"no player is controlled: actions must have shape ({B}, 0), "
                                 f"got {getattr(a, 'shape', type(actions).__name__)}")
            return full
        if self.action_mode == "grf":
            a = grf.validate(actions, (B, N))
            grf.grf_controls_into(s, geo, self.controlled, a, full, self.controlled)
            return full
        elif self.action_mode == "commands":
            a = commands.validate(actions, (B, N), s, geo)
            mine = commands.command_controls(s, geo, self.controlled, a)
        elif self.action_mode == "controls":
            mine = validate_controls(actions, (B, N), self.physics.max_kick_speed)
        else:
            a = self._validate_skills(actions)
            if not self.bot_skill:
                self._skills.skill_controls_into(s, geo, self.controlled, a, full, self.controlled)
                return full
            bot = a == self.n_actions[None, :] - 1
            self._skills.skill_controls_into(s, geo, self.controlled, np.where(bot, 0, a), full,
                                             self.controlled)
            if bot.any():
                self._bot_skill_into(bot, full)
            return full
        full.overwrite(self._ctrl_index, mine)
        return full

    def _bot_skill_into(self, bot: np.ndarray, full: Controls) -> None:
        """Overwrite the controls of the (env, agent) pairs where ``bot`` (B, N) with the bots'."""
        N = self.n_agents
        mine = Controls.idle(self.num_envs, N)
        self._bot_controls_into(self.state, self.geo, self.controlled, mine, np.arange(N),
                                ai=self.scenario.bot_ai)
        b, n = np.nonzero(bot)
        for name in FIELDS:
            getattr(full, name)[b, self.controlled[n]] = getattr(mine, name)[b, n]

    def _validate_skills(self, actions: np.ndarray) -> np.ndarray:
        shape = (self.num_envs, self.n_agents)
        refuse_masked(actions, "skill actions")
        try:
            a = np.asarray(actions)
        except ValueError as exc:  # a ragged nested sequence
            raise ValueError(f"skill actions must be a rectangular array of shape {shape}: {exc}") from None
        if a.shape != shape:
            raise ValueError(f"skill actions must have shape {shape}, got {a.shape}")
        if a.dtype.kind not in "iu":
            raise TypeError(f"skill actions must be integers, got {a.dtype}")
        if a.size and (np.any(a < 0) or np.any(a >= self.n_actions[None, :])):
            raise ValueError(f"skill actions must be in [0, n) with n = {self.n_actions.tolist()} "
                             f"per controlled player, got [{a.min()}, {a.max()}]")
        return a.astype(np.int64, copy=False)

    def step(self, actions: np.ndarray):
        """Advance every env by one step.

        Parameters
        ----------
        actions : array
            (B, N) ints for ``grf`` / ``skills``, (B, N, 3) floats for ``commands``.

        Returns
        -------
        obs : (B, N, ...) array
        rewards : float32 (B, N)
        terminated, truncated : bool (B,)
        info : dict with ``score`` (B, 2), ``goal`` (B,), ``caught`` (B,),
            ``out`` (B,), ``done`` (B,); when an episode ended also
            ``final_obs`` (B, N, ...), ``final_score`` (B, 2) and
            ``final_state`` (the :class:`WorldState` of the ended envs, in
            the order of ``np.flatnonzero(info["done"])``, before the reset).
        """
        if self._needs_reset:
            raise RuntimeError("call reset() before step()")
        if not self.autoreset and (self._done[0] if self.num_envs == 1 else self._done.any()):
            raise RuntimeError("some episodes have ended and autoreset is off: call reset()")
        s, scen = self.state, self.scenario
        B, N = self.num_envs, self.n_agents
        kind = scen.reward
        prev_owner = s.ball_owner.copy() if kind == "passing" else s.ball_owner
        ev_int, ev_caught = physics.new_events(B)
        own_outcome = scen.outcome is not None
        rewards = np.empty((B, N), dtype=np.float32)
        flags = np.empty((3, B), dtype=bool)
        terminated, truncated, done = flags[0], flags[1], flags[2]
        obs = None
        if self._one_call:
            obs_in_call = self._simple is not None and not scen.restarts
            obs = np.empty((B, N, 115), dtype=np.float32) if obs_in_call else _NO_OBS
            ended = self._grf_step(actions, ev_int, ev_caught, not own_outcome, rewards, flags,
                                   obs_in_call, obs)
            if not obs_in_call:
                obs = None
        else:
            c = self._controls(actions)
            physics._step_kernel(
                s.pos, s.vel, s.facing, s.ball_pos, s.ball_vel, s.ball_owner, s.ball_air,
                s.last_touch, s.score, s.step, s.cooldown, s.stun, s.pressure, s.sprint,
                s.dribble, s.keys, s.counters, c.move, c.sprint, c.dribble, c.face, c.kick,
                c.kick_vel, c.kick_loft, c.tackle, c.catch, self.geo.team, self.geo.is_gk,
                self.geo.box_x_lo, self.geo.box_x_hi, self.geo.params, ev_int[0], ev_int[1],
                ev_int[2], ev_caught, ev_int[3], ev_int[4], ev_int[5])
            if not own_outcome:
                ended = _outcome_kernel(ev_int, ev_caught, self.geo.team, self._agent_team,
                                        self._end_flags, s.step, self.time_limit,
                                        kind == "scoring", rewards, terminated, truncated, done,
                                        s.ball_owner, s.owned_team)
        # The Events views are built only where a Python rule reads them.
        ev = physics.events_from(ev_int, ev_caught) if (
            own_outcome or kind != "scoring" or self.checkpoints or scen.restarts) else None
        if own_outcome:
            r0, term = scen.outcome(s, ev, self.geo, int(self.controlled[0]))
            rewards[:] = np.asarray(r0, dtype=np.float32)[:, None]
            terminated = np.asarray(term, dtype=bool)
            truncated = (s.step >= self.time_limit) & ~terminated
            done = terminated | truncated
            ended = bool(done.any())
        elif kind == "scoring":
            if self.checkpoints:
                rewards = (rewards + self._checkpoint_reward(ev)).astype(np.float32)
        else:
            rewards = self._rewards(ev, prev_owner)
        if scen.restarts:
            restarts.apply(s, ev, self.geo)
        if obs is None:
            obs = self._observe()
        info = {"score": s.score.copy(), "goal": ev_int[0], "caught": ev_caught, "out": ev_int[1],
                "done": done}
        if ended:
            info["final_obs"] = obs
            info["final_score"] = s.score.copy()
            idx = np.flatnonzero(done)
            info["final_state"] = s.take(idx)
            if self.autoreset:
                self._place(done, idx)
                if self._simple is not None:
                    # Only the envs that were reset get a new observation.
                    obs = self._simple(s, out=obs.copy(), rows=idx)
                else:
                    obs = self._observe(reset_mask=done)
            else:
                info["final_obs"] = obs.copy()
                self._done |= done
        return obs, rewards, terminated, truncated, info

    def _grf_step(self, actions, ev_int, ev_caught, do_outcome, rewards, flags, do_obs,
                  obs) -> int:
        """Validate ``grf`` actions and run :func:`_grf_step_kernel`; returns its result."""
        s = self.state
        a = actions
        if not (type(a) is np.ndarray and a.dtype == np.int64 and a.shape == self._act_shape
                and a.flags.c_contiguous):
            a = np.ascontiguousarray(grf.validate(actions, self._act_shape))
        ended = _grf_step_kernel(
            a, s.pos, s.vel, s.facing, s.ball_pos, s.ball_vel, s.ball_owner, s.ball_air,
            s.last_touch, s.score, s.step, s.cooldown, s.stun, s.pressure, s.sticky_dir, s.sprint,
            s.dribble, s.shot_hold, s.shot_touch, s.one_touch, s.one_touch_steps, s.owned_team,
            s.keys, s.counters,
            self._cf, self._cb, self._fk,
            self._ik, self._bk,
            ev_int, ev_caught, rewards, flags, obs, do_outcome, do_obs)
        if ended < 0:
            grf.validate(a, self._act_shape)    # raises, naming the allowed values
            raise AssertionError("unreachable: the kernel refused valid actions")
        return ended

    # --- rewards -----------------------------------------------------------
    def _rewards(self, ev: physics.Events, prev_owner: np.ndarray) -> np.ndarray:
        """The ``goalie`` and ``passing`` rewards (the scoring reward is :func:`_outcome_kernel`'s)."""
        B, N = self.num_envs, self.n_agents
        kind = self.scenario.reward
        team = self.agent_team[None, :]
        if kind == "goalie":
            # the saver: the winner of a catch, the last toucher of a parry (which wins nobody)
            gk_team = self.geo.team[np.maximum(self.state.last_touch, 0)]
            caught = (ev.caught[:, None] & (gk_team[:, None] == team))
            conceded = (ev.goal[:, None] >= 0) & (ev.goal[:, None] != team)
            r = np.where(caught, 1.0, np.where(conceded, -1.0, 0.0))
        else:  # passing
            t = self.geo.team
            w, p = ev.winner, ev.prev_touch
            done_pass = (w >= 0) & (p >= 0) & (w != p) & (t[np.maximum(w, 0)] == t[np.maximum(p, 0)]) \
                & (prev_owner < 0)
            r = np.where(done_pass[:, None] & (t[np.maximum(w, 0)][:, None] == team), 1.0, 0.0)
        return np.broadcast_to(r, (B, N)).astype(np.float32)

    def _checkpoint_reward(self, ev: physics.Events) -> np.ndarray:
        s = self.state
        L = self.pitch.half_length
        owner = s.ball_owner
        owned = owner >= 0
        t = self.geo.team[np.maximum(owner, 0)]
        goal_x = np.where(t == 0, L, -L)
        d = np.hypot(s.ball_pos[:, 0] - goal_x, s.ball_pos[:, 1])
        zone = np.clip(np.floor((1.0 - d / L) * N_CHECKPOINTS), 0, N_CHECKPOINTS).astype(np.int64)
        new = np.zeros((self.num_envs, 2), dtype=np.int64)
        for team in (0, 1):
            reach = np.where(owned & (t == team), zone, 0)
            reach = np.where(ev.goal == team, N_CHECKPOINTS, reach)
            new[:, team] = np.maximum(reach - self._claimed[:, team], 0)
            self._claimed[:, team] += new[:, team]
        return 0.1 * new[:, self.agent_team]

    # --- observations ------------------------------------------------------
    def _observe(self, reset_mask: Optional[np.ndarray] = None) -> np.ndarray:
        s, B, N = self.state, self.num_envs, self.n_agents
        name = self.obs_name
        if name == "simple":
            return self._simple(s)
        if name == "raw":
            return np.broadcast_to(obs_mod.raw(s)[:, None, :], (B, N, self.obs_shape[0])).copy()
        if name == "tabular":
            return obs_mod.tabular(s, self.geo, self.controlled)
        frame = obs_mod.minimap_frame(s, self.geo, self.controlled)
        if self._stack is None:
            self._stack = np.concatenate([frame] * obs_mod.SMM_FRAMES, axis=-1)
        elif reset_mask is not None:
            # A new episode starts with its first frame repeated.
            self._stack[reset_mask] = np.concatenate([frame[reset_mask]] * obs_mod.SMM_FRAMES, axis=-1)
        else:
            self._stack[..., :-4] = self._stack[..., 4:]
            self._stack[..., -4:] = frame
        return self._stack.copy()


def make_vec(scenario: str | Scenario = "academy_3_vs_1", num_envs: int = 1, *,
             seed: Optional[int] = None, **config: Any) -> VecEnv:
    """Build a :class:`VecEnv` (see its parameters)."""
    return VecEnv(scenario, num_envs, seed=seed, **config)
