"""PettingZoo interface: :func:`parallel_env`, one agent per controlled player.

The spaces, action checks and seeding are those of :mod:`soccer2d.gym_env`,
so for the same seed and actions the parallel env, the Gymnasium env
(centralized) and env 0 of a :class:`~soccer2d.env.VecEnv` produce the same
observations and rewards.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from .env import VecEnv
from .gym_env import (RENDER_MODES, single_vec_env, agent_action_space, agent_observation_space, check_box,
                      check_discrete, decode_commands, n_actions_per_agent, raw_bounds, seed_vec,
                      step_info)
from .observations import raw as raw_state

TEAM_NAMES = ("left", "right")


def agent_names(vec: VecEnv) -> list[str]:
    """``"<team>_<k>"`` for each controlled player: ``k`` is his index among his team's
    players in roster order (``"left_0"`` is team 0's first player), so a name
    does not change with the choice of controlled players."""
    team = vec.geo.team
    out = []
    for p in vec.controlled.tolist():
        k = int(np.flatnonzero(team == team[p]).tolist().index(p))
        out.append(f"{TEAM_NAMES[int(team[p])]}_{k}")
    return out


class Soccer2DParallelEnv(ParallelEnv):
    """A soccer2d env with PettingZoo's parallel API (build it with :func:`parallel_env`).

    Agents are the controlled players (:func:`agent_names`); the bots play
    the others. Each agent's observation and action space is that of one
    player in :class:`~soccer2d.gym_env.Soccer2DEnv` (``Discrete(19)`` for
    ``grf``, ``Box((115,))`` for ``simple``, ...); each agent gets his own
    reward (his team's). All agents end together: ``agents`` becomes ``[]``
    when the episode terminates or is truncated; ``step`` then needs a
    ``reset``. ``state()`` is the ``raw`` vector of the whole world
    (``state_space``), for centralized critics.

    ``infos[agent]`` holds ``player`` (his roster index), ``label`` (his roster
    label) and, after a step, ``score`` (2,), ``goal``, ``caught`` and ``out``
    (see :meth:`soccer2d.gym_env.Soccer2DEnv.step`).
    """

    metadata = {"name": "soccer2d_v0", "render_modes": list(RENDER_MODES), "render_fps": 10,
                "is_parallelizable": True}

    def __init__(self, scenario: str = "academy_3_vs_1", render_mode: Optional[str] = None,
                 **config: Any):
        self.vec = vec = single_vec_env("parallel_env", scenario, render_mode, config)
        self.render_mode = render_mode
        self.possible_agents = agent_names(vec)
        self.agents: list[str] = []
        self.players = dict(zip(self.possible_agents, vec.controlled.tolist()))
        obs_space = agent_observation_space(vec)
        self.observation_spaces = {a: obs_space for a in self.possible_agents}
        self.action_spaces = {a: agent_action_space(vec, i) for i, a in enumerate(self.possible_agents)}
        hi = raw_bounds(vec).astype(np.float32)
        self.state_space = spaces.Box(-hi, hi, dtype=np.float32)
        self._n = n_actions_per_agent(vec) if vec.action_mode != "commands" else None
        self._np_random: Optional[np.random.Generator] = None

    def observation_space(self, agent: str) -> spaces.Space:
        """The (cached) observation space of ``agent``."""
        return self.observation_spaces[self._known(agent)]

    def action_space(self, agent: str) -> spaces.Space:
        """The (cached) action space of ``agent``."""
        return self.action_spaces[self._known(agent)]

    def _known(self, agent: str) -> str:
        if agent not in self.observation_spaces:
            raise KeyError(f"unknown agent {agent!r}; agents: {self.possible_agents}")
        return agent

    @property
    def np_random(self) -> np.random.Generator:
        """The Generator made by the last seeded ``reset`` (fresh entropy if none)."""
        if self._np_random is None:
            self._np_random, _ = seeding.np_random()
        return self._np_random

    def _infos(self, extra: dict[str, Any]) -> dict[str, dict[str, Any]]:
        names = self.vec.roster.names
        return {a: {"player": p, "label": names[p], **extra} for a, p in self.players.items()}

    def _split(self, obs: np.ndarray) -> dict[str, Any]:
        tab = self.vec.obs_name == "tabular"
        return {a: (np.int64(obs[0, i]) if tab else obs[0, i].copy())
                for i, a in enumerate(self.possible_agents)}

    def reset(self, seed: Optional[int] = None,
              options: Optional[dict] = None) -> tuple[dict[str, Any], dict[str, dict]]:
        """Start an episode. Returns (observations, infos), keyed by agent.

        ``reset(seed=s)`` makes ``np_random = default_rng(s)`` and draws the
        env's random key from it (the key ``VecEnv.reset(seed=s)`` gives env
        0); ``reset()`` continues the random stream.
        """
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"options must be a dict or None, got {type(options).__name__}")
        if seed is not None:
            if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
                raise ValueError(f"seed must be an integer >= 0 or None, got {seed!r}")
            self._np_random, _ = seeding.np_random(int(seed))
            seed_vec(self.vec, self._np_random)
        elif self._np_random is None:
            seed_vec(self.vec, self.np_random)
        obs, info = self.vec.reset()
        self.agents = list(self.possible_agents)
        return self._split(obs), self._infos({"score": info["score"][0].copy()})

    def step(self, actions: dict[str, Any]):
        """Advance one step with one action per live agent.

        Returns (observations, rewards, terminations, truncations, infos),
        each a dict over the agents alive before the step.
        """
        if not self.agents:
            raise RuntimeError("the episode has ended (agents == []): call reset()")
        if not isinstance(actions, dict):
            raise TypeError(f"actions must be a dict {{agent: action}}, got {type(actions).__name__}")
        missing = [a for a in self.agents if a not in actions]
        unknown = [a for a in actions if a not in self.agents]
        if missing or unknown:
            raise KeyError(f"actions must have one entry per live agent {self.agents}; "
                           f"missing {missing}, unknown {unknown}")
        vec = self.vec
        if vec.action_mode == "commands":
            a = np.stack([check_box(actions[x], (3,), f"the action of {x}") for x in self.agents])
            a = decode_commands(a)[None]
        else:
            n = self._n
            a = np.array([[check_discrete(actions[x], n[i], (), f"the action of {x}")
                           for i, x in enumerate(self.agents)]], dtype=np.int64)
        obs, rewards, terminated, truncated, info = vec.step(a)
        te, tr = bool(terminated[0]), bool(truncated[0])
        agents = self.agents
        observations = self._split(obs)
        out = ({x: float(rewards[0, i]) for i, x in enumerate(agents)},
               {x: te for x in agents}, {x: tr for x in agents}, self._infos(step_info(info)))
        if te or tr:
            self.agents = []
        return (observations,) + out

    def state(self) -> np.ndarray:
        """The whole world as the ``raw`` vector (4P + 4,) float32."""
        return raw_state(self.vec.state)[0]

    def render(self) -> Optional[np.ndarray]:
        """An (H, W, 3) uint8 frame for ``render_mode="rgb_array"``; None without a render mode."""
        if self.render_mode is None:
            return None
        from .render import render_rgb
        return render_rgb(self.vec.state, self.vec.roster, self.vec.pitch, 0, dt=self.vec.physics.dt)

    def close(self) -> None:
        """Nothing to release."""


def parallel_env(scenario: str = "academy_3_vs_1", render_mode: Optional[str] = None,
                 **config: Any) -> Soccer2DParallelEnv:
    """A PettingZoo ``ParallelEnv`` of ``scenario``; ``config`` as for :class:`~soccer2d.env.VecEnv`
    (``controlled``, ``action_mode``, ``obs``, ...; not ``seed``: use ``reset(seed=...)``)."""
    return Soccer2DParallelEnv(scenario, render_mode=render_mode, **config)
