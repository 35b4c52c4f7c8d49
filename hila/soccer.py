"""Adapters between hila's layered learning and the soccer2d simulator.

Source: "A Hybrid Intelligent Learning Algorithm in MAS", section 4: "(1) is
individual learning, the agent learns individual skills from the world model;
(2)(3) are group learning: the agent learns group behaviors based on the world
model and skills it has already acquired."

* Layer 1: :class:`DrillVecEnv` runs a skill drill of
  :mod:`soccer2d.scenarios.skill_drills` with the drill's own reward and end
  rule; :func:`train_skill_vec` trains a :class:`hila.layers.Skill` on a batch
  of drill envs with plain Q-learning on GRF actions; :class:`DrillTask` is the
  single-env :class:`hila.layers.SkillDrill` for
  :meth:`hila.layers.LayeredLearner.train_individual`.
* Layers 2-3: :class:`SkillOptionsEnv` is a :class:`hila.mas.HilaEnvironment`
  over a soccer2d scenario whose actions are frozen skills: each decision of a
  controlled player picks a skill, which then plays ``k`` primitive steps.

States.  A skill sees :func:`skill_state` (``N_SKILL_STATES = 441``): the ball
relative to the agent (at his feet; else free or held by another player, in
one of 8 compass sectors and 3 distance bins, < 3, 3-8, > 8 m) and the goal he
attacks (distance from its centre < 16.5, 16.5-30, > 30 m; bearing left of
-20, within +-20, right of +20 degrees of his attacking direction), all seen
from his team attacking +x.  No opponent appears in it: individual behaviours
"only involve but don't take any effect on other agents" (section 3.1), so a
skill is learned in a drill without opponents and acts, unchanged, in the
states of a match.  soccer2d's ``tabular`` observation was tried first and did
not work for skills: it has no ball distance, so a chase or a dribble stays in
one state for seconds and its action values are flat.
A group learner sees :func:`group_state`: the ``tabular`` observation without
the ball direction (x-zone, y-zone, possession, pressure; ``N_GROUP_STATES = 400``).

Decisions.  A skill chooses a GRF action every ``SKILL_REPEAT = 5`` steps
(0.5 s) and holds it (action repeat, as the frame skip of Atari and GRF
agents): at 0.1 s per step the value of one step of any action is nearly the
same and Q-learning cannot rank them.
"""

from __future__ import annotations

from typing import Any, Callable, Optional, Sequence

import numpy as np

import soccer2d
from soccer2d import observations as obs_mod
from soccer2d import physics
from soccer2d.actions import grf
from soccer2d.scenarios import skill_drills

from hila.layers import FrozenSkillError, Skill, SkillOptions

__all__ = [
    "N_SKILL_STATES",
    "N_GROUP_STATES",
    "N_PRIMITIVE_ACTIONS",
    "DRILLS",
    "skill_state",
    "group_state",
    "DrillVecEnv",
    "DrillTask",
    "train_skill_vec",
    "first_episode_returns",
    "random_actions",
    "greedy_actions",
    "SkillOptionsEnv",
    "run_skill_options",
]

N_PRIMITIVE_ACTIONS = grf.N_ACTIONS
N_SKILL_STATES = obs_mod.N_X * obs_mod.N_Y * obs_mod.N_POSSESSION * obs_mod.N_BALL_DIR
N_GROUP_STATES = obs_mod.N_X * obs_mod.N_Y * obs_mod.N_POSSESSION * obs_mod.N_PRESSURE

DRILLS: dict[str, Callable[..., soccer2d.Scenario]] = {
    "kicking_drill": skill_drills.kicking_drill,
    "dribbling_drill": skill_drills.dribbling_drill,
    "positioning_drill": skill_drills.positioning_drill,
}
"""The layer-1 drills and the behaviour (section 4) each one trains: see :data:`DRILL_BEHAVIOUR`."""

DRILL_BEHAVIOUR = {"kicking_drill": "kicking", "dribbling_drill": "dribbling",
                   "positioning_drill": "positioning"}


def _check_tabular(tab: Any) -> np.ndarray:
    t = np.asarray(tab)
    if t.dtype.kind not in "iu" or (t.size and (t.min() < 0 or t.max() >= obs_mod.TABULAR_SIZE)):
        raise ValueError(f"expected soccer2d tabular observations (ints in "
                         f"[0, {obs_mod.TABULAR_SIZE})), got {t.dtype} values")
    return t.astype(np.int64, copy=False)


def skill_state(tabular: Any) -> np.ndarray:
    """A skill's state: the ``tabular`` observation without the pressure feature.

    ``tabular = (((x * 5 + y) * 4 + poss) * 4 + press) * 9 + ball_dir``
    (:func:`soccer2d.observations.tabular`) maps to
    ``((x * 5 + y) * 4 + poss) * 9 + ball_dir`` in ``range(N_SKILL_STATES)``.

    Parameters
    ----------
    tabular : int array, any shape, values in ``[0, 3600)``

    Returns
    -------
    numpy.ndarray, same shape, int64 in ``[0, 900)``
    """
    t = _check_tabular(tabular)
    ball_dir = t % obs_mod.N_BALL_DIR
    xyp = t // (obs_mod.N_BALL_DIR * obs_mod.N_PRESSURE)
    return xyp * obs_mod.N_BALL_DIR + ball_dir


def group_state(tabular: Any) -> np.ndarray:
    """A group learner's state: the ``tabular`` observation without the ball direction.

    ``tabular // 9`` = ``((x * 5 + y) * 4 + poss) * 4 + press`` in ``range(N_GROUP_STATES)``.

    Parameters
    ----------
    tabular : int array, any shape, values in ``[0, 3600)``

    Returns
    -------
    numpy.ndarray, same shape, int64 in ``[0, 400)``
    """
    return _check_tabular(tabular) // obs_mod.N_BALL_DIR


class DrillVecEnv(soccer2d.VecEnv):
    """A batch of one layer-1 skill drill, with the drill's reward and end rule.

    A :class:`soccer2d.VecEnv` whose reward and termination are the drill's
    outcome (:data:`soccer2d.scenarios.skill_drills.DRILL_OUTCOMES`): reward
    1.0 on the drill's success event, termination on success or failure, the
    time limit as truncation; auto-reset, ``info["final_obs"]`` and
    ``info["done"]`` as in :class:`soccer2d.VecEnv`.

    Parameters
    ----------
    drill : {"kicking_drill", "dribbling_drill", "positioning_drill"}
    num_envs : int
    seed : int, optional
    drill_kwargs : dict, optional
        Parameters of the drill (``keeper``, ``n_defenders``).
    **kwargs
        Passed to :class:`soccer2d.VecEnv` (``obs`` defaults to ``"tabular"``,
        ``action_mode`` to ``"grf"``).
    """

    def __init__(self, drill: str, num_envs: int = 1, *, seed: Optional[int] = None,
                 drill_kwargs: Optional[dict] = None, **kwargs: Any) -> None:
        if drill not in DRILLS:
            raise KeyError(f"unknown drill {drill!r}; allowed: {sorted(DRILLS)}")
        kwargs.setdefault("obs", "tabular")
        kwargs.setdefault("action_mode", "grf")
        if "controlled" in kwargs:
            raise ValueError("a drill has one agent, player 0; controlled cannot be changed")
        super().__init__(DRILLS[drill](**(drill_kwargs or {})), num_envs, seed=seed, **kwargs)
        self.drill = drill
        self.outcome = skill_drills.DRILL_OUTCOMES[drill]

    def step(self, actions: np.ndarray):
        """Advance every env by one step (see :meth:`soccer2d.VecEnv.step`).

        Rewards are the drill's (float32, (B, 1)); ``terminated`` is the
        drill's end rule, ``truncated`` the time limit.
        """
        if self._needs_reset:
            raise RuntimeError("call reset() before step()")
        if not self.autoreset and self._done.any():
            raise RuntimeError("some episodes have ended and autoreset is off: call reset()")
        s = self.state
        c = self._controls(actions)
        ev = physics.step(s, c, self.geo)
        reward, terminated = self.outcome(s, ev, self.geo, int(self.controlled[0]))
        truncated = (s.step >= self.time_limit) & ~terminated
        done = terminated | truncated
        obs = self._observe()
        info = {"score": s.score.copy(), "goal": ev.goal, "caught": ev.caught, "out": ev.out,
                "done": done}
        if done.any():
            info["final_obs"] = obs.copy()
            info["final_score"] = s.score.copy()
            if self.autoreset:
                self._place(done)
                obs = self._observe(reset_mask=done)
            else:
                self._done |= done
        rewards = reward.astype(np.float32)[:, None]
        return obs, rewards, terminated, truncated, info


class DrillTask:
    """One drill env as a :class:`hila.layers.SkillDrill` (states are :func:`skill_state`).

    For :meth:`hila.layers.LayeredLearner.train_individual` and
    :func:`hila.layers.train_skill` (one env, one step at a time; for speed use
    :func:`train_skill_vec`).

    Parameters
    ----------
    drill : str
        A key of :data:`DRILLS`.
    drill_kwargs : dict, optional
    """

    n_states = N_SKILL_STATES
    n_actions = N_PRIMITIVE_ACTIONS

    def __init__(self, drill: str, drill_kwargs: Optional[dict] = None) -> None:
        self.env = DrillVecEnv(drill, 1, drill_kwargs=drill_kwargs, autoreset=False)

    def reset(self, seed: Optional[int] = None) -> int:
        """Start an episode; returns the skill state."""
        obs, _ = self.env.reset(seed=seed % (2**32) if seed is not None else None)
        return int(skill_state(obs)[0, 0])

    def step(self, action: int) -> tuple[int, float, bool, bool]:
        """One GRF action; returns ``(state, reward, terminated, truncated)``."""
        obs, r, term, trunc, _ = self.env.step(np.array([[int(action)]], dtype=np.int64))
        return int(skill_state(obs)[0, 0]), float(r[0, 0]), bool(term[0]), bool(trunc[0])


def train_skill_vec(skill: Skill, env: DrillVecEnv, n_steps: int) -> np.ndarray:
    """Plain Q-learning of a layer-1 skill on a batch of drill envs.

    Every step all ``B`` envs act with ``skill.learner.act`` (epsilon-greedy on
    the states of the batch) and the learner gets one batched update
    (:func:`hila.learners.q_learning.q_learning_update` semantics) with
    ``s' = `` the final state of an env that ended (``info["final_obs"]``) and
    ``done = terminated`` (a time-limit truncation bootstraps).  The env must
    have been reset (its seed fixes the episodes); the learner's rng fixes the
    exploration.

    Parameters
    ----------
    skill : Skill
        Not frozen; its learner has a ``Q`` table (900, 19), batched ``act`` and ``update``.
    env : DrillVecEnv
        With ``obs="tabular"``, ``action_mode="grf"``, auto-reset on.
    n_steps : int
        Batch steps (``n_steps * B`` transitions).

    Returns
    -------
    numpy.ndarray, shape (n_episodes,)
        Return of every episode that ended, in order of ending.
    """
    if skill.frozen:
        raise FrozenSkillError(f"skill {skill.name!r} is frozen; train a new Skill")
    if not isinstance(env, DrillVecEnv) or env.obs_name != "tabular" or \
            env.action_mode != "grf" or not env.autoreset:
        raise ValueError("env must be a DrillVecEnv with obs='tabular', action_mode='grf' and "
                         "autoreset=True")
    if (skill.n_states, skill.n_actions) != (N_SKILL_STATES, N_PRIMITIVE_ACTIONS):
        raise ValueError(f"a soccer skill has ({N_SKILL_STATES}, {N_PRIMITIVE_ACTIONS}) "
                         f"states/actions, got {(skill.n_states, skill.n_actions)}")
    if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 0:
        raise ValueError(f"n_steps must be a non-negative integer, got {n_steps!r}")
    if env._needs_reset:
        raise RuntimeError("reset the env (with a seed) before training")
    learner = skill.learner
    s = skill_state(env._observe())[:, 0]
    ret = np.zeros(env.num_envs)
    returns: list[np.ndarray] = []
    for _ in range(int(n_steps)):
        a = np.asarray(learner.act(s), dtype=np.int64)
        obs, r, term, trunc, info = env.step(a[:, None])
        done = info["done"]
        s_next = skill_state(info["final_obs"] if done.any() else obs)[:, 0]
        learner.update(s, a, r[:, 0].astype(np.float64), s_next, term)
        ret += r[:, 0]
        if done.any():
            returns.append(ret[done].copy())
            ret[done] = 0.0
        s = skill_state(obs)[:, 0]
    return np.concatenate(returns) if returns else np.zeros(0)


def random_actions(n_actions: int) -> Callable[[np.ndarray, np.random.Generator], np.ndarray]:
    """A uniformly random policy: ``policy(states (B, N), rng) -> actions (B, N)``."""
    def policy(states: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return rng.integers(n_actions, size=np.shape(states))
    return policy


def greedy_actions(table: np.ndarray) -> Callable[[np.ndarray, np.random.Generator], np.ndarray]:
    """The greedy policy of a value table (S, A): ``policy(states, rng) -> argmax_a``."""
    best = np.argmax(np.asarray(table), axis=1)

    def policy(states: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return best[np.asarray(states)]
    return policy


def first_episode_returns(env: soccer2d.VecEnv, policy: Callable, seed: int,
                          rng: np.random.Generator,
                          state_fn: Callable[[np.ndarray], np.ndarray] = skill_state,
                          max_steps: int = 10_000) -> np.ndarray:
    """Return of the first episode of every env of a batch, reset with ``seed``.

    Env ``i`` plays seed ``seed + i`` (soccer2d's seeding), so two policies
    evaluated with the same ``seed`` meet the same start positions.

    Parameters
    ----------
    env : soccer2d.VecEnv
        Tabular observations, auto-reset on.
    policy : callable
        ``policy(states (B, N) int, rng) -> actions (B, N) int``.
    seed : int
    rng : numpy.random.Generator
        Passed to ``policy``.
    state_fn : callable
        Maps the tabular observation to the policy's states (default :func:`skill_state`).

    Returns
    -------
    numpy.ndarray, shape (B,)
        Sum over the episode of the reward of agent 0.
    """
    obs, _ = env.reset(seed=seed)
    ret = np.zeros(env.num_envs)
    live = np.ones(env.num_envs, dtype=bool)
    for _ in range(max_steps):
        a = np.asarray(policy(state_fn(obs), rng), dtype=np.int64)
        obs, r, _, _, info = env.step(a)
        ret += np.where(live, r[:, 0], 0.0)
        live &= ~info["done"]
        if not live.any():
            return ret
    raise RuntimeError(f"some episodes did not end within {max_steps} steps")


class SkillOptionsEnv:
    """A soccer2d scenario as a :class:`hila.mas.HilaEnvironment` whose actions are skills.

    Agent ``i`` (controlled player ``i``) observes :func:`group_state` and picks
    an option ``k`` (an index into ``options``); the frozen skill ``k`` then
    chooses the player's GRF action from its :func:`skill_state` for
    ``k_steps`` steps (or until the episode ends): one decision step of the
    HILA cycle.  One cycle is one episode (step (1) resets the scenario with a
    seed drawn from ``rng``).

    ``R(t)`` is the scenario's reward of team 0 summed over the ``k_steps``
    steps.  Memberships for step (7): ``M_H[h, j] = 1`` when controlled player
    ``h`` kicked and teammate ``j`` won the ball in the same decision step
    (row ``h`` observed: 0 for the others); ``M_H'[i, 0] = 1`` for the players
    who touched the ball in a decision step with ``R != 0`` (0 for the others);
    other entries unobserved.

    Parameters
    ----------
    scenario : str
        A soccer2d scenario with scoring rewards (e.g. ``"academy_1_vs_1"``).
    options : SkillOptions
        Frozen skills over (N_SKILL_STATES, N_PRIMITIVE_ACTIONS).
    k_steps : int
        Primitive steps per decision.
    **kwargs
        Passed to :func:`soccer2d.make_vec` (``obs``, ``action_mode`` and
        ``autoreset`` are fixed).
    """

    n_targets = 1

    def __init__(self, scenario: str, options: SkillOptions, k_steps: int = 5,
                 **kwargs: Any) -> None:
        if not isinstance(options, SkillOptions):
            raise TypeError(f"options must be a SkillOptions, got {type(options).__name__}")
        if options.skills[0].Q.shape != (N_SKILL_STATES, N_PRIMITIVE_ACTIONS):
            raise ValueError(f"the skills must be soccer skills over ({N_SKILL_STATES}, "
                             f"{N_PRIMITIVE_ACTIONS}), got {options.skills[0].Q.shape}")
        if isinstance(k_steps, bool) or not isinstance(k_steps, (int, np.integer)) or k_steps < 1:
            raise ValueError(f"k_steps must be a positive integer, got {k_steps!r}")
        for key in ("obs", "action_mode", "autoreset"):
            if key in kwargs:
                raise ValueError(f"{key} is fixed by SkillOptionsEnv")
        self.env = soccer2d.make_vec(scenario, 1, obs="tabular", action_mode="grf",
                                     autoreset=False, **kwargs)
        self.options, self.k_steps = options, int(k_steps)
        self.n_agents = int(self.env.n_agents)
        self.n_local_states = (N_GROUP_STATES,) * self.n_agents
        self.n_actions = (options.n_options,) * self.n_agents
        self._obs: Optional[np.ndarray] = None
        self._M_H = self._M_Hp = None

    def reset(self, rng: np.random.Generator) -> None:
        """Step (1): a new episode with a seed drawn from ``rng``."""
        if not isinstance(rng, np.random.Generator):
            raise TypeError("rng must be a numpy.random.Generator")
        self._obs, _ = self.env.reset(seed=int(rng.integers(2**31)))
        self._M_H = self._M_Hp = None

    def observe(self) -> np.ndarray:
        """:func:`group_state` of every controlled player; shape (n,)."""
        if self._obs is None:
            raise RuntimeError("call reset(rng) before observe()")
        return group_state(self._obs[0])

    def step(self, joint_action: np.ndarray) -> tuple[float, bool, dict]:
        """Every controlled player follows its chosen skill for ``k_steps`` steps.

        Returns
        -------
        (R, done, info) : float, bool, dict with ``goal`` (team that scored or -1),
            ``steps`` and the primitive ``actions`` (k, n).
        """
        if self._obs is None:
            raise RuntimeError("call reset(rng) before step()")
        opts = np.asarray(joint_action)
        if opts.shape != (self.n_agents,) or opts.dtype.kind not in "iu":
            raise ValueError(f"joint_action must be {self.n_agents} ints (skill indices in "
                             f"range({self.options.n_options})), got {opts!r}")
        n, ctrl = self.n_agents, self.env.controlled
        R, done, goal, steps, prims = 0.0, False, -1, 0, []
        touched = np.zeros(n, dtype=bool)
        M_H = np.ma.masked_all((n, n))
        for _ in range(self.k_steps):
            prim = self.options.primitive_actions(opts, skill_state(self._obs[0]))
            prims.append(prim)
            s = self.env.state
            prev_owner, prev_touch = int(s.ball_owner[0]), int(s.last_touch[0])
            self._obs, r, term, trunc, info = self.env.step(prim[None, :])
            steps += 1
            R += float(r[0, 0])
            owner, touch = int(s.ball_owner[0]), int(s.last_touch[0])
            touched |= (ctrl == touch) | (ctrl == prev_touch)
            if info["goal"][0] >= 0:
                goal = int(info["goal"][0])
            passer = np.flatnonzero(ctrl == prev_touch)
            if prev_owner < 0 and passer.size and owner >= 0 and owner != prev_touch \
                    and np.any(ctrl == owner):
                M_H[passer[0]] = (ctrl == owner).astype(float)
            if term[0] or trunc[0]:
                done = True
                break
        self._M_H = None if M_H.mask.all() else M_H
        self._M_Hp = None if R == 0.0 else touched.astype(float)[:, None]
        return R, done, {"goal": goal, "steps": steps, "actions": np.stack(prims)}

    def interaction_memberships(self) -> Optional[np.ndarray]:
        """M_H(t) of the last step (see the class docstring), or None."""
        return self._M_H

    def target_memberships(self) -> Optional[np.ndarray]:
        """M_H'(t) of the last step (see the class docstring), or None."""
        return self._M_Hp


def run_skill_options(scenario: str, options: SkillOptions,
                      choose: Callable[[np.ndarray, np.random.Generator], np.ndarray],
                      num_envs: int, seed: int, rng: np.random.Generator, k_steps: int = 5,
                      max_steps: int = 10_000, **kwargs: Any) -> np.ndarray:
    """Batched evaluation of a group policy over skills: the first episode of each env.

    Every ``k_steps`` steps ``choose(group_states (B, n), rng) -> options (B, n)``
    picks each controlled player's skill (as :class:`SkillOptionsEnv` does for
    one env); env ``i`` is seeded ``seed + i``.

    Returns
    -------
    numpy.ndarray, shape (B,)
        The episode's scoring return of team 0 (-1, 0 or 1 in the academy drills).
    """
    env = soccer2d.make_vec(scenario, num_envs, obs="tabular", action_mode="grf", **kwargs)
    obs, _ = env.reset(seed=seed)
    ret = np.zeros(num_envs)
    live = np.ones(num_envs, dtype=bool)
    opts = np.zeros((num_envs, env.n_agents), dtype=np.int64)
    since = np.zeros(num_envs, dtype=np.int64)  # steps since the last decision
    for _ in range(max_steps):
        decide = since % k_steps == 0
        if decide.any():
            new = np.asarray(choose(group_state(obs), rng), dtype=np.int64)
            opts = np.where(decide[:, None], new, opts)
        flat = options.primitive_actions(opts.ravel(), skill_state(obs).ravel())
        obs, r, _, _, info = env.step(flat.reshape(opts.shape))
        ret += np.where(live, r[:, 0], 0.0)
        live &= ~info["done"]
        since = np.where(info["done"], 0, since + 1)
        if not live.any():
            return ret
    raise RuntimeError(f"some episodes did not end within {max_steps} steps")
