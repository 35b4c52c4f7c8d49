"""Build a team of any tabular learner in any coordination mode over a soccer2d scenario.

The coordination paper's modes ("Coordination for RL agents" and "Methodology"):

* ``centralized`` -- "a single centralized agent that jointly controls the
  actions of the N players": one joint-action learner over ``19 ** N`` actions;
* ``concurrent`` -- "N agents trained concurrently": N learners, one per player,
  each on its own observation, with the shared team reward;
* ``parameter_sharing`` -- "a single model is trained using the experiences of
  all the agents", each agent acting on its own observation;
* ``independent_with_bots`` -- "N agents trained independently alongside 'bots'
  controlling the other attacking players ... After training them individually,
  these agents are then evaluated together": :func:`train_independent` trains
  one learner per player in an env where only that player is controlled, and
  :func:`combine` puts the trained learners together in one team.
"""

from __future__ import annotations

from typing import Any, Callable, Optional, Sequence, Union

import numpy as np
import soccer2d
from soccer2d.actions.grf import N_ACTIONS as N_GRF_ACTIONS
from soccer2d.observations import TABULAR_SIZE

from hila.coordination.states import CENTRAL_STATES, central_state_count
from hila.coordination.team import MODES, CentralizedTeam, ConcurrentTeam, SharedTeam, Team
from hila.learners import JointActionQLearner, QLearner, SarsaLearner

__all__ = ["LEARNERS", "DEFAULT_LEARNER_KWARGS", "make_learner", "build", "combine", "train_independent",
           "scenario_players"]

#: Built-in learner names; a callable ``f(n_states, n_actions, *, rng, **kwargs)`` is also accepted.
LEARNERS = ("q", "sarsa")
#: Used where the caller gives none. ``gamma`` is the coordination paper's discount (its Table 1).
DEFAULT_LEARNER_KWARGS = {"alpha": 0.1, "gamma": 0.993, "epsilon": 0.1}

SeedLike = Union[int, np.random.SeedSequence]
LearnerSpec = Union[str, Callable[..., Any]]


def _seed_sequence(seed: SeedLike) -> np.random.SeedSequence:
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise TypeError(f"seed must be an integer >= 0 or a numpy.random.SeedSequence, got {seed!r}")
    return np.random.SeedSequence(int(seed))


def make_learner(learner: LearnerSpec, n_states: int, n_actions: int, rng: np.random.Generator,
                 **learner_kwargs: Any) -> Any:
    """One tabular learner of ``n_states`` states and ``n_actions`` actions.

    Parameters
    ----------
    learner : {"q", "sarsa"} or callable
        ``"q"`` -> :class:`~hila.learners.QLearner`, ``"sarsa"`` ->
        :class:`~hila.learners.SarsaLearner`; a callable is called as
        ``learner(n_states, n_actions, rng=rng, **learner_kwargs)`` and must return
        an object with ``act(state, *, explore)`` and the off-policy
        ``update(s, a, r, s_next, done)`` on (B,) arrays.
    n_states, n_actions : int
    rng : numpy.random.Generator
    **learner_kwargs
        ``alpha``, ``gamma``, ``epsilon``, ... (defaults :data:`DEFAULT_LEARNER_KWARGS`).
    """
    kwargs = {**DEFAULT_LEARNER_KWARGS, **learner_kwargs} if isinstance(learner, str) else learner_kwargs
    if learner == "q":
        return QLearner(n_states, n_actions, rng=rng, **kwargs)
    if learner == "sarsa":
        return SarsaLearner(n_states, n_actions, rng=rng, **kwargs)
    if callable(learner):
        return learner(n_states, n_actions, rng=rng, **kwargs)
    raise ValueError(f"learner must be one of {LEARNERS} or a callable f(n_states, n_actions, *, rng, ...), "
                     f"got {learner!r}")


def scenario_players(scenario: str) -> tuple[int, ...]:
    """The scenario's default controlled players (the attackers), e.g. (0, 1) for academy_2_vs_1."""
    if not isinstance(scenario, str) or scenario not in soccer2d.SCENARIOS:
        raise ValueError(f"scenario must be one of {sorted(soccer2d.SCENARIOS)}, got {scenario!r}")
    return tuple(int(p) for p in soccer2d.get_scenario(scenario).controlled)


def build(mode: str, scenario: str, *, seed: SeedLike, learner: LearnerSpec = "q",
          players: Optional[Sequence[int]] = None, central: str = "focus",
          append_agent_index: bool = False, sequential: bool = True, **learner_kwargs: Any) -> Team:
    """A team of fresh learners in coordination ``mode`` over ``scenario``.

    Parameters
    ----------
    mode : {"centralized", "concurrent", "parameter_sharing", "independent_with_bots"}
    scenario : str
        A soccer2d scenario name (e.g. ``"academy_2_vs_1"``).
    seed : int or numpy.random.SeedSequence
        Each learner gets its own generator, spawned from ``SeedSequence(seed)`` in
        learner order; same seed, same team.
    learner : {"q", "sarsa"} or callable
        See :func:`make_learner`. In ``centralized`` mode ``"q"`` is a
        :class:`~hila.learners.JointActionQLearner`; other learners get the flat
        joint index over ``19 ** N`` actions.
    players : sequence of int, optional
        Players the team drives (default the scenario's attackers). For
        ``independent_with_bots`` exactly one player, the one this learner trains;
        the bots play every other player.
    central : {"focus", "first"}
        Centralized state (see :mod:`hila.coordination.states`).
    append_agent_index : bool
        Parameter sharing only: append the player's column to its state.
    sequential : bool
        Learn a batch's transitions one after another (rounds of distinct
        (state, action) pairs) rather than summing duplicates' increments; see
        :mod:`hila.coordination.team`.
    **learner_kwargs
        Passed to the learner (``alpha``, ``gamma``, ``epsilon``, ``initial_value``).

    Returns
    -------
    Team
        ``team.make_env(num_envs, seed)`` builds the matching training env.
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    if central not in CENTRAL_STATES:
        raise ValueError(f"central must be one of {CENTRAL_STATES}, got {central!r}")
    default = scenario_players(scenario)
    controlled = default if players is None else tuple(int(p) for p in players)
    if not controlled:
        raise ValueError("a team needs at least one player")
    if mode == "independent_with_bots" and len(controlled) != 1:
        raise ValueError(f"independent_with_bots trains one player per learner (players=(k,)), got "
                         f"{controlled}; use train_independent(...) for several and combine(...) to evaluate")
    if mode != "centralized" and central != "focus":
        raise ValueError("central is only for mode='centralized'")
    if mode != "parameter_sharing" and append_agent_index:
        raise ValueError("append_agent_index is only for mode='parameter_sharing'")
    n_players = soccer2d.get_scenario(scenario).roster().n_players
    if len(set(controlled)) != len(controlled) or not all(0 <= p < n_players for p in controlled):
        raise ValueError(f"players must be distinct indices in [0, {n_players}), got {controlled}")
    n_actions = N_GRF_ACTIONS
    rngs = [np.random.default_rng(s) for s in _seed_sequence(seed).spawn(len(controlled))]
    N = len(controlled)
    if mode == "centralized":
        n_states = central_state_count(N, central, TABULAR_SIZE)
        if learner == "q":
            kwargs = {**DEFAULT_LEARNER_KWARGS, **learner_kwargs}
            central_learner = JointActionQLearner(n_states, (n_actions,) * N, rng=rngs[0], **kwargs)
        else:
            central_learner = make_learner(learner, n_states, n_actions ** N, rngs[0], **learner_kwargs)
        return CentralizedTeam(scenario, controlled, central_learner, n_actions, central, sequential)
    if mode == "parameter_sharing":
        n_states = TABULAR_SIZE * (N if append_agent_index else 1)
        shared = make_learner(learner, n_states, n_actions, rngs[0], **learner_kwargs)
        return SharedTeam(scenario, controlled, shared, n_actions, append_agent_index, sequential)
    learners = [make_learner(learner, TABULAR_SIZE, n_actions, rng, **learner_kwargs) for rng in rngs]
    return ConcurrentTeam(scenario, controlled, learners, n_actions, mode=mode, sequential=sequential)


def combine(teams: Sequence[Team]) -> Team:
    """Put separately trained ``independent_with_bots`` learners together in one team.

    The result drives the union of their players (in the given order), learner
    ``j`` on its own player; build its env with ``team.make_env(...)``, where the
    bots play only the players none of the teams drives (e.g. combining the LM
    and RM learners of academy_3_vs_1 leaves the CM to a bot, the paper's Table 3).

    Parameters
    ----------
    teams : sequence of Team
        Single-player ``independent_with_bots`` teams of one scenario, distinct players.

    Returns
    -------
    ConcurrentTeam
        Mode ``"independent_with_bots"``; it shares the learner objects (no copy).
    """
    teams = list(teams)
    if not teams:
        raise ValueError("combine needs at least one team")
    for t in teams:
        if not isinstance(t, Team) or t.mode != "independent_with_bots" or t.n_players != 1:
            raise ValueError(f"combine takes single-player independent_with_bots teams, got {t!r}")
    scenarios = {t.scenario for t in teams}
    if len(scenarios) != 1:
        raise ValueError(f"teams must share one scenario, got {sorted(scenarios)}")
    players = [t.controlled[0] for t in teams]
    if len(set(players)) != len(players):
        raise ValueError(f"teams must drive distinct players, got {players}")
    n_actions = {t.n_actions for t in teams}
    if len(n_actions) != 1:
        raise ValueError(f"teams must have the same action count, got {sorted(n_actions)}")
    return ConcurrentTeam(teams[0].scenario, players, [t.learners[0] for t in teams], n_actions.pop(),
                          mode="independent_with_bots", sequential=teams[0].sequential)


def train_independent(scenario: str, players: Optional[Sequence[int]] = None, steps: int = 1000, *,
                      seed: SeedLike, num_envs: int = 64, learner: LearnerSpec = "q",
                      env_kwargs: Optional[dict[str, Any]] = None,
                      **learner_kwargs: Any) -> tuple[tuple[Team, ...], tuple[dict, ...]]:
    """Train one learner per player, each in its own env with bots on every other player.

    Parameters
    ----------
    scenario : str
    players : sequence of int, optional
        Players to train (default the scenario's attackers).
    steps : int
        Batched env steps per learner (``steps * num_envs`` timesteps each).
    seed : int or numpy.random.SeedSequence
        Player ``j`` gets child ``j`` of ``SeedSequence(seed)``, which seeds its
        learner (via :func:`build`) and its env.
    num_envs : int
    learner : {"q", "sarsa"} or callable
    env_kwargs : dict, optional
        Extra :func:`soccer2d.make_vec` arguments for training (e.g. rewards).
    **learner_kwargs

    Returns
    -------
    teams : tuple of Team
        Single-player ``independent_with_bots`` teams, in ``players`` order; pass them to :func:`combine`.
    histories : tuple of dict
        :func:`hila.coordination.train` histories, same order.
    """
    from hila.coordination.loop import train

    players = scenario_players(scenario) if players is None else tuple(int(p) for p in players)
    children = _seed_sequence(seed).spawn(len(players))
    teams, histories = [], []
    for k, child in zip(players, children):
        learner_seed, env_seed = child.spawn(2)
        team = build("independent_with_bots", scenario, seed=learner_seed, learner=learner,
                     players=(k,), **learner_kwargs)
        env = team.make_env(num_envs, seed=int(env_seed.generate_state(1)[0] >> 1), **(env_kwargs or {}))
        histories.append(train(team, env, steps))
        teams.append(team)
    return tuple(teams), tuple(histories)
