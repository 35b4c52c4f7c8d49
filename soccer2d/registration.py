"""Gymnasium IDs of the soccer2d scenarios, in the namespace ``soccer2d/``.

:func:`register_envs` registers every ID of :data:`ENV_IDS` (skipping those
already registered, so it can be called any number of times) and does
nothing when Gymnasium is not installed. ``import soccer2d`` calls it, after
which ``gymnasium.make("soccer2d/Academy3v1-v0")`` and
``gymnasium.make("soccer2d:soccer2d/Academy3v1-v0")`` both work. Keyword
arguments of ``gymnasium.make`` reach :class:`~soccer2d.gym_env.Soccer2DEnv`
(``obs="minimap"``, ``action_mode="skills"``, ``controlled=(...)``,
``render_mode="rgb_array"``, ...); seeds go to ``reset(seed=...)``.

Controlled players (roster indices, see each scenario's file):

======================================  ============================  ===========
ID                                      scenario                      controlled
======================================  ============================  ===========
soccer2d/Academy1v1-v0                  academy_1_vs_1                (0,) CM
soccer2d/Academy2v1-v0                  academy_2_vs_1                (0,) LM
soccer2d/Academy3v1-v0                  academy_3_vs_1                (0,) LM
soccer2d/GoalieDrill-v0                 goalie_drill                  the keeper
soccer2d/PassingDrill-v0                passing_drill                 (0,) P1
soccer2d/FullMatch-v0                   full_match                    (9,) CF
soccer2d/Academy2v1Centralized-v0       academy_2_vs_1                (0, 1)
soccer2d/Academy3v1Centralized-v0       academy_3_vs_1                (0, 1, 2)
soccer2d/PassingDrillCentralized-v0     passing_drill                 (0, 1, 2, 3)
======================================  ============================  ===========

The single-player academy IDs control the first attacker of the roster
(player 0; in 3 v 1 that is the left midfielder, the centre midfielder on
the ball is a bot); the passing drill its first passer (on the ball); the
full match the left team's centre-forward who kicks off. The other attackers
are bots. The centralized IDs control every attacker with one
``MultiDiscrete`` action and observations of shape ``(N, ...)``.
"""

from __future__ import annotations

from typing import Any

ENTRY_POINT = "soccer2d.gym_env:Soccer2DEnv"

#: ID -> keyword arguments of :class:`~soccer2d.gym_env.Soccer2DEnv`.
ENV_IDS: dict[str, dict[str, Any]] = {
    "soccer2d/Academy1v1-v0": {"scenario": "academy_1_vs_1", "controlled": (0,)},
    "soccer2d/Academy2v1-v0": {"scenario": "academy_2_vs_1", "controlled": (0,)},
    "soccer2d/Academy3v1-v0": {"scenario": "academy_3_vs_1", "controlled": (0,)},
    "soccer2d/GoalieDrill-v0": {"scenario": "goalie_drill"},
    "soccer2d/PassingDrill-v0": {"scenario": "passing_drill", "controlled": (0,)},
    "soccer2d/FullMatch-v0": {"scenario": "full_match", "controlled": (9,)},
    "soccer2d/Academy2v1Centralized-v0": {"scenario": "academy_2_vs_1", "controlled": (0, 1)},
    "soccer2d/Academy3v1Centralized-v0": {"scenario": "academy_3_vs_1", "controlled": (0, 1, 2)},
    "soccer2d/PassingDrillCentralized-v0": {"scenario": "passing_drill",
                                            "controlled": (0, 1, 2, 3)},
}


def register_envs() -> list[str]:
    """Register the IDs of :data:`ENV_IDS` with Gymnasium (idempotent).

    Returns
    -------
    list of str
        The IDs newly registered by this call (empty when all were already
        registered or Gymnasium is not installed).
    """
    try:
        import gymnasium
    except ImportError:
        return []
    new = []
    for env_id, kwargs in ENV_IDS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(id=env_id, entry_point=ENTRY_POINT, kwargs=dict(kwargs))
        new.append(env_id)
    return new
