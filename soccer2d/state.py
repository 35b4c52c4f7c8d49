"""The world state: a struct of arrays over a batch of ``B`` envs.

One env is a batch of one. Shapes (``P`` players):

================  ============  ==========================================
field             shape         meaning
================  ============  ==========================================
pos, vel          (B, P, 2)     player positions (m) and velocities (m/s)
facing            (B, P, 2)     unit vector of each player's body direction
ball_pos          (B, 2)        ball position (m)
ball_vel          (B, 2)        ball velocity (m/s)
ball_owner        (B,)          index of the player dribbling, -1 if free
ball_air          (B,)          steps the ball stays airborne (lofted kick)
last_touch        (B,)          index of the last player to touch the ball
score             (B, 2)        goals of team 0 and team 1
step              (B,)          steps since the episode began
cooldown          (B, P)        steps before a kicker may touch the ball again
stun              (B, P)        steps a player cannot move (after sliding)
pressure          (B, P)        accumulated contest pressure (noise off)
sticky_dir        (B, P, 2)     GRF sticky running direction (0 = none)
sprint, dribble   (B, P)        GRF sticky sprint / dribble modes
shot_hold         (B, P)        steps a GRF shot has been held (0 = none; ``grf_controls``)
shot_touch        (B, P)        steps until a commanded GRF shot touches the ball (0 = none)
one_touch         (B, P)        GRF kick action buffered by a player without the ball (0 = none)
one_touch_steps   (B, P)        steps that buffer still lasts (0 = none)
owned_team        (B,)          team of the last player who owned the ball (-1 = none yet)
keys, counters    (B,)          per-env random streams (:mod:`soccer2d.rng`)
================  ============  ==========================================

The roster (who plays, for which team, in which role) is the same for every
env of a batch and lives in :class:`Roster`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

GOALKEEPER, DEFENDER, MIDFIELDER, FORWARD = 0, 1, 2, 3
ROLE_NAMES = ("goalkeeper", "defender", "midfielder", "forward")


@dataclass(frozen=True)
class Roster:
    """Who is on the pitch.

    Attributes
    ----------
    team : int array (P,)
        0 (left, attacks +x) or 1 (right, attacks -x).
    role : int array (P,)
        ``GOALKEEPER``, ``DEFENDER``, ``MIDFIELDER`` or ``FORWARD``.
    home : float array (P, 2)
        Home positions (m), used by kick-offs and the go-home skill.
    names : tuple of str
        A short label per player (e.g. ``"CB"``), for rendering and logs.
    """

    team: np.ndarray
    role: np.ndarray
    home: np.ndarray
    names: tuple[str, ...]

    @property
    def n_players(self) -> int:
        return int(self.team.shape[0])

    def players_of(self, team: int) -> np.ndarray:
        return np.flatnonzero(self.team == team)


@dataclass
class WorldState:
    pos: np.ndarray
    vel: np.ndarray
    facing: np.ndarray
    ball_pos: np.ndarray
    ball_vel: np.ndarray
    ball_owner: np.ndarray
    ball_air: np.ndarray
    last_touch: np.ndarray
    score: np.ndarray
    step: np.ndarray
    cooldown: np.ndarray
    stun: np.ndarray
    pressure: np.ndarray
    sticky_dir: np.ndarray
    sprint: np.ndarray
    dribble: np.ndarray
    shot_hold: np.ndarray
    shot_touch: np.ndarray
    one_touch: np.ndarray
    one_touch_steps: np.ndarray
    owned_team: np.ndarray
    keys: np.ndarray
    counters: np.ndarray

    @classmethod
    def zeros(cls, n_envs: int, n_players: int) -> "WorldState":
        B, P = n_envs, n_players
        facing = np.zeros((B, P, 2))
        facing[..., 0] = 1.0
        return cls(
            pos=np.zeros((B, P, 2)), vel=np.zeros((B, P, 2)), facing=facing,
            ball_pos=np.zeros((B, 2)), ball_vel=np.zeros((B, 2)),
            ball_owner=np.full(B, -1, dtype=np.int64), ball_air=np.zeros(B),
            last_touch=np.full(B, -1, dtype=np.int64), score=np.zeros((B, 2), dtype=np.int64),
            step=np.zeros(B, dtype=np.int64), cooldown=np.zeros((B, P), dtype=np.int64),
            stun=np.zeros((B, P), dtype=np.int64), pressure=np.zeros((B, P)),
            sticky_dir=np.zeros((B, P, 2)), sprint=np.zeros((B, P), dtype=bool),
            dribble=np.zeros((B, P), dtype=bool), shot_hold=np.zeros((B, P), dtype=np.int64),
            shot_touch=np.zeros((B, P), dtype=np.int64),
            one_touch=np.zeros((B, P), dtype=np.int64),
            one_touch_steps=np.zeros((B, P), dtype=np.int64),
            owned_team=np.full(B, -1, dtype=np.int64), keys=np.zeros(B, dtype=np.uint64),
            counters=np.zeros(B, dtype=np.uint64),
        )

    @property
    def n_envs(self) -> int:
        return int(self.pos.shape[0])

    @property
    def n_players(self) -> int:
        return int(self.pos.shape[1])

    def copy(self) -> "WorldState":
        return WorldState(**{f.name: getattr(self, f.name).copy() for f in fields(self)})

    def take(self, index: np.ndarray | slice | int) -> "WorldState":
        """The sub-batch ``index`` (a copy); an int keeps a batch of one."""
        if isinstance(index, (int, np.integer)):
            index = slice(int(index), int(index) + 1)
        return WorldState(**{f.name: getattr(self, f.name)[index].copy() for f in fields(self)})

    def put(self, index: np.ndarray, sub: "WorldState") -> None:
        """Overwrite envs ``index`` (int array) with the batch ``sub`` (one row per index)."""
        for f in fields(self):
            getattr(self, f.name)[index] = getattr(sub, f.name)

    def assign(self, mask: np.ndarray, other: "WorldState") -> None:
        """Overwrite envs where ``mask`` (B,) is True with the same envs of ``other``."""
        for f in fields(self):
            dst, src = getattr(self, f.name), getattr(other, f.name)
            dst[mask] = src[mask]

    def arrays(self) -> dict[str, np.ndarray]:
        """The fields as a dict of arrays (for saving with ``np.savez``)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}
