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
from .actions import commands, grf
from .config import make_config
from .controls import Controls, as_index, validate_controls
from .scenarios import SCENARIOS, Scenario, get_scenario, place
from .state import WorldState

ACTION_MODES = ("grf", "commands", "skills", "controls")
REWARD_MODES = ("scoring", "scoring,checkpoints")
N_CHECKPOINTS = 10


def _split_kwargs(scenario: str | Scenario, kwargs: dict[str, Any]):
    scen_kw: dict[str, Any] = {}
    if isinstance(scenario, str) and scenario in SCENARIOS:
        params = inspect.signature(SCENARIOS[scenario]).parameters
        scen_kw = {k: kwargs.pop(k) for k in list(kwargs) if k in params}
    return scen_kw, kwargs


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
                 autoreset: bool = True, **config: Any):
        if not isinstance(num_envs, (int, np.integer)) or isinstance(num_envs, bool) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        scen_kw, config = _split_kwargs(scenario, dict(config))
        self.pitch, self.physics = make_config(**config)
        if isinstance(scenario, Scenario):
            if scen_kw:
                raise KeyError(f"scenario parameters {sorted(scen_kw)} need a scenario name")
            scen = scenario
        else:
            scen = get_scenario(scenario, **scen_kw)
        self.scenario = scen.scaled(self.pitch)
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {ACTION_MODES}, got {action_mode!r}")
        if obs not in obs_mod.OBS_NAMES:
            raise ValueError(f"obs must be one of {obs_mod.OBS_NAMES}, got {obs!r}")
        if rewards not in REWARD_MODES:
            raise ValueError(f"rewards must be one of {REWARD_MODES}, got {rewards!r}")
        if rewards != "scoring" and self.scenario.reward != "scoring":
            raise ValueError(f"checkpoint rewards apply to scoring scenarios, not {self.scenario.name}")
        if time_limit is not None and (not isinstance(time_limit, (int, np.integer)) or time_limit < 1):
            raise ValueError(f"time_limit must be an integer >= 1, got {time_limit!r}")
        self.roster = self.scenario.roster()
        P = self.roster.n_players
        ctrl = self.scenario.controlled if controlled is None else tuple(controlled)
        for c in ctrl:
            if not isinstance(c, (int, np.integer)) or not 0 <= c < P:
                raise ValueError(f"controlled players must be indices in [0, {P}), got {ctrl!r}")
        if len(set(ctrl)) != len(ctrl):
            raise ValueError(f"controlled players must be distinct, got {ctrl!r}")
        self.controlled = np.array(ctrl, dtype=np.int64)
        self.bots = np.array([p for p in range(P) if p not in ctrl], dtype=np.int64)
        self._ctrl_index = as_index(self.controlled)
        from .bots import bot_controls_into
        self._bot_controls_into = bot_controls_into
        self.num_envs = int(num_envs)
        self.n_agents = len(ctrl)
        self.action_mode, self.obs_name, self.rewards = action_mode, obs, rewards
        self.checkpoints = rewards == "scoring,checkpoints"
        self.academy_rule = bool(academy_rule)
        self.time_limit = int(time_limit if time_limit is not None else self.scenario.time_limit)
        self.autoreset = bool(autoreset)
        self.geo = physics.Geometry(self.roster, self.pitch, self.physics)
        self.agent_team = self.geo.team[self.controlled]
        if self.action_mode == "skills":
            from . import skills
            self._skills = skills
            # The pass skills depend on the team size: one count per controlled player.
            self.n_actions = np.array([skills.n_skill_actions(self.roster, p) for p in ctrl],
                                      dtype=np.int64)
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
    def _place(self, mask: np.ndarray) -> None:
        s = self.state
        place(s, self.scenario, mask)
        if self.scenario.randomize is not None:
            # Only the envs being reset draw, so each env's stream is its own.
            counters = s.counters[mask]
            u = np.zeros((self.num_envs, self.scenario.n_random))
            u[mask] = rng_mod.uniform(s.keys[mask], counters, self.scenario.n_random)
            s.counters[mask] = counters
            self.scenario.randomize(s, mask, u, self.pitch)
        self._claimed[mask] = 0
        self._done[mask] = False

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
            self._bot_controls_into(s, geo, self.bots, full, self.bots)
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
            self._skills.skill_controls_into(s, geo, self.controlled, a, full, self.controlled)
            return full
        full.overwrite(self._ctrl_index, mine)
        return full

    def _validate_skills(self, actions: np.ndarray) -> np.ndarray:
        a = np.asarray(actions)
        shape = (self.num_envs, self.n_agents)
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
        if not self.autoreset and self._done.any():
            raise RuntimeError("some episodes have ended and autoreset is off: call reset()")
        s, scen = self.state, self.scenario
        c = self._controls(actions)
        prev_owner = s.ball_owner.copy()
        ev = physics.step(s, c, self.geo)
        if scen.outcome is not None:
            r0, terminated = scen.outcome(s, ev, self.geo, int(self.controlled[0]))
            rewards = np.broadcast_to(np.asarray(r0, dtype=np.float32)[:, None],
                                      (self.num_envs, self.n_agents)).copy()
            terminated = np.asarray(terminated, dtype=bool)
        else:
            rewards, terminated = self._rewards(ev, prev_owner), self._terminated(ev)
        if scen.restarts:
            restarts.apply(s, ev, self.geo)
        truncated = (s.step >= self.time_limit) & ~terminated
        done = terminated | truncated
        obs = self._observe()
        info = {"score": s.score.copy(), "goal": ev.goal, "caught": ev.caught, "out": ev.out,
                "done": done}
        if done.any():
            info["final_obs"] = obs.copy()
            info["final_score"] = s.score.copy()
            info["final_state"] = s.take(np.flatnonzero(done))
            if self.autoreset:
                self._place(done)
                obs = self._observe(reset_mask=done)
            else:
                self._done |= done
        return obs, rewards, terminated, truncated, info

    def _terminated(self, ev: physics.Events) -> np.ndarray:
        scen = self.scenario
        terminated = np.zeros(self.num_envs, dtype=bool)
        if scen.end_on_goal:
            terminated |= ev.goal >= 0
        if scen.end_on_out:
            terminated |= ev.out != physics.NO_OUT
        if scen.end_on_catch:
            terminated |= ev.caught
        if scen.end_on_possession_change or self.academy_rule:
            team = self.geo.team
            won = ev.winner >= 0
            # Before anyone touched the ball, it belongs to the kick-off team.
            prev_team = np.where(ev.prev_touch >= 0, team[np.maximum(ev.prev_touch, 0)],
                                 scen.kickoff_team)
            terminated |= won & (team[np.maximum(ev.winner, 0)] != prev_team)
        return terminated

    # --- rewards -----------------------------------------------------------
    def _rewards(self, ev: physics.Events, prev_owner: np.ndarray) -> np.ndarray:
        B, N = self.num_envs, self.n_agents
        kind = self.scenario.reward
        team = self.agent_team[None, :]
        if kind == "scoring":
            if not self.checkpoints and ev.goal.max(initial=-1) < 0:
                return np.zeros((B, N), dtype=np.float32)
            goal = ev.goal[:, None]
            r = np.where(goal == team, 1.0, np.where(goal >= 0, -1.0, 0.0))
            if self.checkpoints:
                r = r + self._checkpoint_reward(ev)
        elif kind == "goalie":
            gk_team = self.geo.team[np.maximum(ev.winner, 0)]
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
