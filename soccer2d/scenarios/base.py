"""What a scenario is: who is on the pitch, where they start, when an episode ends, what it rewards.

Each scenario is a small file in this package that builds a :class:`Scenario`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from ..config import PitchConfig
from ..state import ROLE_NAMES, Roster, WorldState


@dataclass(frozen=True)
class PlayerSpec:
    """One player: team (0 attacks +x), role index, start position (m) and a label."""

    team: int
    role: int
    x: float
    y: float
    name: str


#: ``randomize(state, mask, u, pitch)`` may move players / the ball of the envs
#: in ``mask`` (B,) at reset, using the uniforms ``u`` (B, K) (K = ``n_random``).
Randomizer = Callable[[WorldState, np.ndarray, np.ndarray, PitchConfig], None]

#: ``outcome(state, events, geo, agent) -> (reward (B,), terminated (B,))``.
Outcome = Callable[..., tuple]


@dataclass(frozen=True)
class Scenario:
    """A drill or a match.

    Attributes
    ----------
    name : str
    players : tuple of PlayerSpec
    controlled : tuple of int
        Default agent-controlled players (indices into ``players``); the
        others are played by the built-in bots.
    ball : (float, float)
        Ball start position.
    ball_owner : int
        Player who starts with the ball (-1: free).
    time_limit : int
        Steps before the episode is truncated.
    end_on_goal, end_on_out, end_on_catch, end_on_possession_change : bool
        Which events end an episode (``terminated``). Drills end on a goal and
        when the ball goes out; GRF's academy rule also ends on a change of
        possession (``academy_rule=True`` in :func:`soccer2d.make_vec`).
    restarts : bool
        Whether out-of-play and goals restart play (the full match).
    reward : str
        ``"scoring"`` (+1 goal for the agent's team, -1 conceded),
        ``"goalie"`` (+1 catch, -1 goal conceded, 0 otherwise) or
        ``"passing"`` (+1 per completed pass between teammates).
    randomize : callable or None
        Random placement at reset (see :data:`Randomizer`).
    n_random : int
        Uniforms per env ``randomize`` needs.
    kickoff_team : int
        The team the ball belongs to before anyone owns it (for the end on
        a change of possession: ``WorldState.owned_team`` at reset when the
        ball starts free), 0 by default; -1: nobody's, so the first
        possession is no change (GRF's rule).
    bot_ai : str
        The bots' rule set (:data:`soccer2d.bots.AI_NAMES`): ``"classic"``, or
        ``"grf"`` (modelled on GRF's built-in AI; the academy drills).
    outcome : callable or None
        A scenario's own reward and end rule, replacing ``reward`` and the
        ``end_on_*`` flags: ``outcome(state, events, geo, agent) -> (reward (B,),
        terminated (B,))`` for the first controlled player ``agent``; every
        agent gets that reward. The time limit still truncates.
    """

    name: str
    players: tuple[PlayerSpec, ...]
    controlled: tuple[int, ...]
    ball: tuple[float, float] = (0.0, 0.0)
    ball_owner: int = -1
    time_limit: int = 400
    end_on_goal: bool = True
    end_on_out: bool = True
    end_on_catch: bool = False
    end_on_possession_change: bool = False
    restarts: bool = False
    reward: str = "scoring"
    randomize: Optional[Randomizer] = field(default=None, compare=False)
    n_random: int = 0
    outcome: Optional[Outcome] = field(default=None, compare=False)
    kickoff_team: int = 0
    bot_ai: str = "classic"

    def scaled(self, pitch: PitchConfig) -> "Scenario":
        """The same scenario on another pitch: positions scale with length and width
        (they are written for the default 105 x 68 m pitch)."""
        sx, sy = pitch.length / 105.0, pitch.width / 68.0
        if sx == 1.0 and sy == 1.0:
            return self
        players = tuple(PlayerSpec(p.team, p.role, p.x * sx, p.y * sy, p.name) for p in self.players)
        return dataclasses.replace(self, players=players, ball=(self.ball[0] * sx, self.ball[1] * sy))

    def roster(self) -> Roster:
        return Roster(
            team=np.array([p.team for p in self.players], dtype=np.int64),
            role=np.array([p.role for p in self.players], dtype=np.int64),
            home=np.array([[p.x, p.y] for p in self.players], dtype=np.float64),
            names=tuple(p.name for p in self.players),
        )

    def describe(self) -> str:
        rows = [f"{self.name}: {len(self.players)} players, time limit {self.time_limit} steps"]
        for i, p in enumerate(self.players):
            tag = "agent" if i in self.controlled else "bot"
            rows.append(f"  {i:2d} team {p.team} {ROLE_NAMES[p.role]:10s} {p.name:4s} "
                        f"({p.x:6.1f}, {p.y:6.1f}) {tag}")
        return "\n".join(rows)


def place(state: WorldState, scenario: Scenario, mask: np.ndarray) -> None:
    """Put the envs in ``mask`` (B,) at the scenario's start (positions, ball, counters)."""
    home = np.array([[p.x, p.y] for p in scenario.players], dtype=np.float64)
    team = np.array([p.team for p in scenario.players])
    state.pos[mask] = home
    state.vel[mask] = 0.0
    state.facing[mask] = np.where((team == 0)[:, None], [1.0, 0.0], [-1.0, 0.0])
    state.sticky_dir[mask] = 0.0
    state.sprint[mask] = False
    state.dribble[mask] = False
    state.shot_hold[mask] = 0
    state.shot_touch[mask] = 0
    state.one_touch[mask] = 0
    state.one_touch_steps[mask] = 0
    state.cooldown[mask] = 0
    state.stun[mask] = 0
    state.pressure[mask] = 0.0
    state.ball_vel[mask] = 0.0
    state.ball_air[mask] = 0.0
    state.ball_owner[mask] = scenario.ball_owner
    state.last_touch[mask] = scenario.ball_owner
    # The possession before anyone owned the ball (GRF's prev_ball_owned_team).
    state.owned_team[mask] = (team[scenario.ball_owner] if scenario.ball_owner >= 0
                              else scenario.kickoff_team)
    state.score[mask] = 0
    state.step[mask] = 0
    if scenario.ball_owner >= 0:
        o = scenario.ball_owner
        state.ball_pos[mask] = home[o] + state.facing[mask][:, o] * 0.5
    else:
        state.ball_pos[mask] = scenario.ball
