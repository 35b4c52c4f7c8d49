"""Observations, one array per agent, selectable per env.

* ``raw`` — the HILA paper's state vector: positions and velocities of every
  player and the ball, float32 of length ``4 P + 4`` (the same for every agent).
* ``simple`` — a fixed-length vector laid out like GRF's ``simple115v2``
  (115 floats): positions (11 x 2) and movement per step (11 x 2) of the
  agent's team, the same for the opponents, ball position (x, y, z=0),
  ball movement (3), ball ownership one-hot (none / own team / opponents),
  the agent one-hot among his team's 11 slots, game mode one-hot (7; always
  "normal" here). Coordinates are divided by ``length / 2`` as in GRF
  (x in [-1, 1], y in about [-0.42, 0.42]) and always seen from the agent's
  team attacking +x (the right team's view is rotated by 180 degrees), so one
  policy can play either side.
* ``minimap`` — GRF's super-mini-map: uint8 planes of 72 x 96 (rows = y,
  cols = x) for the agent's team, the opponents, the ball and the agent
  himself (255 where a player stands), stacked over the last 4 steps:
  shape (72, 96, 16), frames oldest first, as in GRF's ``extracted`` stacked
  observation (the coordination paper's 96 x 72 x 4 x 4).
* ``tabular`` — one integer per agent for tabular learners (see
  :func:`tabular`); ``TABULAR_SIZE`` states.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit
from .physics import Geometry
from .state import WorldState

OBS_NAMES = ("raw", "simple", "minimap", "tabular")
SMM_HEIGHT, SMM_WIDTH, SMM_FRAMES = 72, 96, 4
MAX_TEAM = 11


def raw(s: WorldState) -> np.ndarray:
    """(B, 4P + 4) float32: player positions, player velocities, ball position, ball velocity."""
    B = s.n_envs
    return np.concatenate([s.pos.reshape(B, -1), s.vel.reshape(B, -1), s.ball_pos, s.ball_vel],
                          axis=1).astype(np.float32)


@jit
def _simple_kernel(pos, vel, ball_pos, ball_vel, ball_owner, team, agents, slot, active, flip,
                   scale, dt, rows, out):
    N, P = agents.shape[0], pos.shape[1]
    for i in range(rows.shape[0]):
        b = rows[i]
        o = ball_owner[b]
        for n in range(N):
            f = flip[n] * scale
            row = out[b, n]
            row[:] = 0.0
            for p in range(P):
                k = slot[n, p]                     # 0..10 own team, 11..21 opponents
                base = 0 if k < 11 else 44
                i = base + 2 * (k % 11)
                row[i] = pos[b, p, 0] * f
                row[i + 1] = pos[b, p, 1] * f
                row[i + 22] = vel[b, p, 0] * f * dt
                row[i + 23] = vel[b, p, 1] * f * dt
            row[88] = ball_pos[b, 0] * f
            row[89] = ball_pos[b, 1] * f
            row[91] = ball_vel[b, 0] * f * dt
            row[92] = ball_vel[b, 1] * f * dt
            if o < 0:
                row[94] = 1.0
            elif team[o] == team[agents[n]]:
                row[95] = 1.0
            else:
                row[96] = 1.0
            row[97 + active[n]] = 1.0
            row[108] = 1.0  # game mode: normal


class SimpleLayout:
    """Precomputed index maps of the ``simple`` observation for one roster and agent set."""

    def __init__(self, geo: Geometry, agents: np.ndarray):
        team = geo.team
        for t in (0, 1):
            if (team == t).sum() > MAX_TEAM:
                raise ValueError(f"the simple observation holds at most {MAX_TEAM} players a team")
        self.agents = np.asarray(agents, dtype=np.int64)
        self.flip = np.where(team[self.agents] == 1, -1.0, 1.0)
        self.scale = 1.0 / geo.pitch.half_length
        self.dt = geo.physics.dt
        N, P = self.agents.size, team.size
        # Slot of each player: 0..10 in the agent's team, 11..21 among the opponents.
        self.slot = np.zeros((N, P), dtype=np.int64)
        self.active = np.zeros(N, dtype=np.int64)
        for n, a in enumerate(self.agents):
            own = np.flatnonzero(team == team[a])
            opp = np.flatnonzero(team != team[a])
            self.slot[n, own] = np.arange(own.size)
            self.slot[n, opp] = MAX_TEAM + np.arange(opp.size)
            self.active[n] = int(np.flatnonzero(own == a)[0])
        self.team = team

        self._all_rows: dict[int, np.ndarray] = {}

    def __call__(self, s: WorldState, out: np.ndarray | None = None,
                 rows: np.ndarray | None = None) -> np.ndarray:
        """The observation (B, N, 115) float32 of ``s``.

        With ``out`` (a float32 (B, N, 115) array) only the envs ``rows``
        (int64 (K,), default all) are written into it, and ``out`` is returned.
        """
        B = s.pos.shape[0]
        if out is None:
            out = np.empty((B, self.agents.size, 115), dtype=np.float32)
        if rows is None:
            rows = self._all_rows.get(B)
            if rows is None:
                rows = self._all_rows.setdefault(B, np.arange(B, dtype=np.int64))
        _simple_kernel(s.pos, s.vel, s.ball_pos, s.ball_vel, s.ball_owner, self.team, self.agents,
                       self.slot, self.active, self.flip, self.scale, self.dt, rows, out)
        return out


def minimap_frame(s: WorldState, geo: Geometry, agents: np.ndarray) -> np.ndarray:
    """One super-mini-map frame per agent: (B, N, 72, 96, 4) uint8."""
    B, N = s.n_envs, agents.size
    L, W = geo.pitch.half_length, geo.pitch.half_width
    team = geo.team
    flip = np.where(team[agents] == 1, -1.0, 1.0)                    # (N,)

    def cells(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # p (..., 2) in metres, already in the agent's frame; y up -> row 0 at the top.
        col = np.clip(((p[..., 0] + L) / (2 * L) * SMM_WIDTH).astype(np.int64), 0, SMM_WIDTH - 1)
        row = np.clip(((W - p[..., 1]) / (2 * W) * SMM_HEIGHT).astype(np.int64), 0, SMM_HEIGHT - 1)
        return row, col

    frame = np.zeros((B, N, SMM_HEIGHT, SMM_WIDTH, 4), dtype=np.uint8)
    pos = s.pos[:, None] * flip[None, :, None, None]                  # (B, N, P, 2)
    row, col = cells(pos)
    b = np.arange(B)[:, None, None]
    n = np.arange(N)[None, :, None]
    plane = np.where(team[None, None, :] == team[agents][None, :, None], 0, 1)
    frame[b, n, row, col, plane] = 255
    brow, bcol = cells(s.ball_pos[:, None] * flip[None, :, None])     # (B, N)
    frame[np.arange(B)[:, None], np.arange(N)[None, :], brow, bcol, 2] = 255
    arow, acol = row[:, np.arange(N), agents], col[:, np.arange(N), agents]
    frame[np.arange(B)[:, None], np.arange(N)[None, :], arow, acol, 3] = 255
    return frame


# --- tabular -----------------------------------------------------------------
#: Bin edges (m) of the agent's x along his attacking direction and of his y
#: (mirrored for the right team), the bins of the nearest opponent and of the
#: ball's direction. See :func:`tabular`.
X_EDGES = np.array([0.0, 15.0, 30.0, 40.0])
Y_EDGES = np.array([-10.0, -3.66, 3.66, 10.0])
N_X, N_Y, N_POSSESSION, N_PRESSURE, N_BALL_DIR = 5, 5, 4, 4, 9
TABULAR_SIZE = N_X * N_Y * N_POSSESSION * N_PRESSURE * N_BALL_DIR


@jit
def _tabular_kernel(pos, ball_pos, ball_owner, team, is_gk, agents, flip, x_edges, y_edges, out):
    B, N, P = pos.shape[0], agents.shape[0], pos.shape[1]
    for b in range(B):
        o = ball_owner[b]
        for n in range(N):
            a = agents[n]
            f = flip[n]
            x, y = pos[b, a, 0] * f, pos[b, a, 1] * f
            xb = np.searchsorted(x_edges, x, side="right")
            yb = np.searchsorted(y_edges, y, side="right")
            if o == a:
                poss = 0
            elif o >= 0 and team[o] == team[a]:
                poss = 1
            elif o >= 0:
                poss = 2
            else:
                poss = 3
            # nearest outfield opponent
            dn, fwd = np.inf, 0.0
            for p in range(P):
                if team[p] == team[a] or is_gk[p]:
                    continue
                rx, ry = pos[b, p, 0] - pos[b, a, 0], pos[b, p, 1] - pos[b, a, 1]
                d = np.sqrt(rx * rx + ry * ry)
                if d < dn:
                    dn, fwd = d, rx * f
            if not dn <= 10.0:
                press = 0
            elif fwd > 0.5 * dn:                  # within 60 degrees ahead
                press = 1 if dn < 4.0 else 2
            else:
                press = 3
            bx = (ball_pos[b, 0] - pos[b, a, 0]) * f
            by = (ball_pos[b, 1] - pos[b, a, 1]) * f
            if poss == 0 or bx * bx + by * by < 4.0:
                bdir = 0
            else:
                bdir = int(np.floor((np.arctan2(by, bx) + np.pi / 8) / (np.pi / 4))) % 8 + 1
            out[b, n] = (((xb * N_Y + yb) * N_POSSESSION + poss) * N_PRESSURE + press) * N_BALL_DIR + bdir


def tabular(s: WorldState, geo: Geometry, agents: np.ndarray) -> np.ndarray:
    """One integer state per agent, (B, N) int64 in ``[0, TABULAR_SIZE)``.

    The state is the mixed-radix number of five features, each seen from the
    agent's team attacking +x (metres, default pitch):

    * x-zone (5): own half, 0-15, 15-30, 30-40, >40 m past the centre line;
    * y-zone (5): < -10, -10..-3.66, the goal's width, 3.66..10, > 10 m;
    * possession (4): the agent, a teammate, an opponent, nobody;
    * pressure (4): no outfield opponent within 10 m; one within 4 m ahead
      (within 60 degrees of the attacking direction); one 4-10 m ahead;
      one within 10 m elsewhere;
    * ball direction (9): the ball within 2 m (or at his feet), else the
      8 compass sectors of the direction from the agent to the ball.
    """
    agents = np.asarray(agents, dtype=np.int64)
    out = np.empty((s.n_envs, agents.size), dtype=np.int64)
    flip = np.where(geo.team[agents] == 1, -1.0, 1.0)
    _tabular_kernel(s.pos, s.ball_pos, s.ball_owner, geo.team, geo.is_gk, agents, flip,
                    X_EDGES, Y_EDGES, out)
    return out
