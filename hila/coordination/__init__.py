"""Coordination modes of the coordination paper (centralized, concurrent, parameter sharing,
independent with bots) for any tabular learner over a soccer2d scenario.

>>> from hila.coordination import build, train, evaluate
>>> team = build("concurrent", "academy_2_vs_1", seed=0)          # doctest: +SKIP
>>> history = train(team, team.make_env(64, seed=0), steps=1000)   # doctest: +SKIP
>>> evaluate(team, episodes=200, seed=1)["mean"]                   # doctest: +SKIP

See :mod:`hila.coordination.build` (the modes), :mod:`hila.coordination.team`
(act/update and the shared reward), :mod:`hila.coordination.states` (the
centralized and shared states) and :mod:`hila.coordination.loop` (bootstrap on
auto-reset, training history, evaluation).
"""

from hila.coordination.build import (
    DEFAULT_LEARNER_KWARGS,
    LEARNERS,
    build,
    combine,
    make_learner,
    scenario_players,
    train_independent,
)
from hila.coordination.loop import EVAL_EPISODES, evaluate, successor_obs, train
from hila.coordination.states import central_state, central_state_count, focus_player, shared_state
from hila.coordination.team import (
    MODES,
    CentralizedTeam,
    ConcurrentTeam,
    SharedTeam,
    Team,
    distinct_rounds,
    team_reward,
)

__all__ = [
    "MODES",
    "LEARNERS",
    "DEFAULT_LEARNER_KWARGS",
    "EVAL_EPISODES",
    "build",
    "combine",
    "train_independent",
    "make_learner",
    "scenario_players",
    "train",
    "evaluate",
    "successor_obs",
    "team_reward",
    "distinct_rounds",
    "Team",
    "CentralizedTeam",
    "ConcurrentTeam",
    "SharedTeam",
    "central_state",
    "central_state_count",
    "focus_player",
    "shared_state",
]
