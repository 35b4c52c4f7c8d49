"""Stable-Baselines3 interface: :func:`make_sb3_vec`, an SB3 ``VecEnv`` straight over the batch engine.

One :class:`~soccer2d.env.VecEnv` of ``B`` soccer envs (GRF actions, same-step
auto-reset) is shown to Stable-Baselines3 in one of three layouts:

========  ===========================  ==============  ==========================
layout    controlled players           SB3 envs        action space
========  ===========================  ==============  ==========================
single    one player, bots on the      ``B``           ``Discrete(19)``
          rest (independent training)
joint     N players, one joint         ``B``           ``MultiDiscrete([19] * N)``
          action (centralized)
agents    N players, each an SB3 env   ``B * N``       ``Discrete(19)``
          (parameter sharing)
========  ===========================  ==============  ==========================

Agents-as-envs ordering: SB3 env ``b * N + i`` is soccer env ``b``, player
``controlled[i]`` (env-major), so player ``i``'s rows are ``[i::N]``.

Observations (one SB3 env's row):

* ``simple`` / ``raw``: the player's float32 vector; ``joint`` concatenates the
  N players' vectors (``(N * 115,)`` for ``simple``), in ``controlled`` order.
* ``minimap``: uint8 in [0, 255], channels first by default,
  ``(16, 72, 96)`` (soccer2d's ``(72, 96, 16)`` transposed), so SB3's
  ``CnnPolicy`` takes it as an image without a ``VecTransposeImage`` wrapper
  and divides it by 255 (``normalize_images``); ``channels_first=False`` keeps
  ``(72, 96, 16)`` and SB3 then wraps the env in ``VecTransposeImage`` itself.
  ``joint`` stacks the players' minimaps along the channels, ``(16 N, 72, 96)``
  (they differ only in the "active player" planes).
* ``agent_index=True`` (``agents`` layout only) appends the one-hot of the
  player's index ``i`` so that one shared policy can play the players
  differently: N entries in [0, 1] for vectors, N constant planes of 0 / 255
  for the minimap.

Rewards and ends: every SB3 env gets the team reward of its soccer env
(soccer2d pays each controlled player the same reward; all controlled players
must be on one team). ``done = terminated | truncated``; on a done env the
info holds ``terminal_observation`` (the episode's last observation, i.e.
soccer2d's ``info["final_obs"]`` in this layout), ``TimeLimit.truncated``
(the time limit ended it, not a goal or the ball going out) and ``episode``
(``r`` the return of the training reward, ``l`` its length, ``scoring`` the
goal difference in {-1, 0, 1} whatever the training reward). The returned
observation is the first one of the next episode (SB3's same-step reset).
:meth:`episode_log` lists every finished episode with the env frame count
at its end.

Frame skip: ``frame_skip=k`` makes one SB3 step play k env frames with the same
actions (the Atari practice, e.g. Mnih et al. 2015; the coordination paper's drills
leave the decision rate open). The reward is the sum over those frames; an env whose
episode ends at frame j < k stops there: the engine resets it with the others'
next frame, and it is put back to its first state after each remaining frame, so its
next episode starts at the next SB3 step and no frame of it is played with the old
action. :attr:`frames` counts the frames played, so it grows by at most ``k B`` a step.

Seeding: ``seed(s)`` (which SB3's ``PPO(seed=s)`` calls) or ``make_sb3_vec(seed=s)``
gives soccer env ``b`` the seed ``s + b`` at the next ``reset()``, as
:meth:`soccer2d.env.VecEnv.reset` does.

Stable-Baselines3 is an optional dependency (``pip install -e ".[deep]"``);
it is imported when an env is built, not with this module.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np

from .env import VecEnv
from .input_checks import refuse_masked

LAYOUTS = ("single", "joint", "agents")
SB3_OBS = ("simple", "raw", "minimap")
INSTALL_HINT = 'stable-baselines3 is needed for soccer2d.sb3: pip install -e ".[deep]"'

_CLASS: Optional[type] = None


def _sb3_base() -> type:
    try:
        from stable_baselines3.common.vec_env import VecEnv as SB3VecEnvBase
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ImportError(INSTALL_HINT) from exc
    return SB3VecEnvBase


def sb3_vec_env_class() -> type:
    """The adapter class, a subclass of SB3's ``VecEnv`` (built on first use)."""
    global _CLASS
    if _CLASS is None:
        base = _sb3_base()

        class SB3VecEnv(_Adapter, base):  # type: ignore[misc, valid-type]
            __doc__ = _Adapter.__doc__

        SB3VecEnv.__module__ = __name__
        _CLASS = SB3VecEnv
    return _CLASS


def __getattr__(name: str) -> Any:
    if name == "SB3VecEnv":
        return sb3_vec_env_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def make_sb3_vec(scenario: str = "academy_3_vs_1", num_envs: int = 8, *, layout: str,
                 seed: Optional[int] = None, controlled: Optional[Sequence[int]] = None,
                 obs: str = "simple", rewards: str = "scoring", agent_index: bool = False,
                 channels_first: bool = True, frame_skip: int = 1, **config: Any) -> Any:
    """Build the SB3 ``VecEnv`` adapter over ``num_envs`` soccer envs (see the module docstring).

    Parameters
    ----------
    scenario : str
        A soccer2d scenario name.
    num_envs : int
        Soccer envs B (SB3 sees ``B * N`` envs in the ``agents`` layout).
    layout : {"single", "joint", "agents"}
    seed : int, optional
        Seed of the first reset (soccer env ``b`` gets ``seed + b``).
    controlled : sequence of int, optional
        Controlled players (default the scenario's); ``single`` needs exactly one.
    obs : {"simple", "raw", "minimap"}
    rewards : {"scoring", "scoring,checkpoints"}
    agent_index : bool
        ``agents`` layout only: append the player's one-hot index.
    channels_first : bool
        ``minimap`` only: (C, H, W) rather than soccer2d's (H, W, C).
    frame_skip : int
        Env frames one SB3 step plays with the same actions (default 1; see
        "Frame skip" in the module docstring).
    **config
        Other :class:`~soccer2d.env.VecEnv` keywords (``academy_rule``,
        ``time_limit``, scenario, pitch and physics keys).

    Returns
    -------
    SB3VecEnv
        An instance of :func:`sb3_vec_env_class`.
    """
    return sb3_vec_env_class()(scenario, num_envs, layout=layout, seed=seed, controlled=controlled,
                               obs=obs, rewards=rewards, agent_index=agent_index,
                               channels_first=channels_first, frame_skip=frame_skip, **config)


def scoring_return(goal: np.ndarray, team: int) -> np.ndarray:
    """+1 where ``team`` scored this step, -1 where the other team did, else 0; float64 (B,)."""
    goal = np.asarray(goal)
    return np.where(goal == team, 1.0, np.where(goal >= 0, -1.0, 0.0))


class _Adapter:
    """An SB3 ``VecEnv`` over one soccer2d :class:`~soccer2d.env.VecEnv` (build it with :func:`make_sb3_vec`).

    Attributes
    ----------
    vec : soccer2d.VecEnv
        The batch engine (GRF actions, auto-reset).
    layout : str
    n_players : int
        Controlled players N.
    frames : int
        Env frames stepped since construction (``B`` per ``step``; the
        coordination paper's timesteps, whatever the layout).
    """

    def __init__(self, scenario: str, num_envs: int, *, layout: str, seed: Optional[int],
                 controlled: Optional[Sequence[int]], obs: str, rewards: str, agent_index: bool,
                 channels_first: bool, frame_skip: int = 1, **config: Any) -> None:
        from gymnasium import spaces

        from .gym_env import agent_observation_space

        if layout not in LAYOUTS:
            raise ValueError(f"layout must be one of {LAYOUTS}, got {layout!r}")
        if obs not in SB3_OBS:
            raise ValueError(f"obs must be one of {SB3_OBS} for SB3 (tabular is for hila's tables), "
                             f"got {obs!r}")
        for key in ("action_mode", "autoreset", "num_envs"):
            if key in config:
                raise TypeError(f"make_sb3_vec does not take {key!r}: the adapter uses GRF actions "
                                f"with same-step auto-reset over num_envs envs")
        if isinstance(frame_skip, bool) or not isinstance(frame_skip, (int, np.integer)) or frame_skip < 1:
            raise ValueError(f"frame_skip must be an integer >= 1 (env frames per SB3 step), "
                             f"got {frame_skip!r}")
        if agent_index and layout != "agents":
            raise ValueError(f"agent_index is only for layout='agents', got layout={layout!r}")
        vec = VecEnv(scenario, num_envs, seed=seed,
                     controlled=None if controlled is None else tuple(controlled),
                     action_mode="grf", obs=obs, rewards=rewards, autoreset=True, **config)
        N = vec.n_agents
        if N == 0:
            raise ValueError("make_sb3_vec needs at least one controlled player, got controlled=()")
        if layout == "single" and N != 1:
            raise ValueError(f"layout='single' controls exactly one player (bots play the rest), got "
                             f"controlled={vec.controlled.tolist()}")
        if np.unique(vec.agent_team).size > 1:
            raise ValueError(f"the controlled players {vec.controlled.tolist()} must be on one team "
                             f"(one shared team reward)")
        self.vec, self.layout, self.n_players = vec, layout, N
        self.obs_name, self.agent_index = obs, bool(agent_index)
        self.channels_first = bool(channels_first) and obs == "minimap"
        self.team = int(vec.agent_team[0])
        self.render_mode = None
        self.frame_skip = int(frame_skip)
        self.frames = 0
        B = vec.num_envs
        self._ret = np.zeros(B)
        self._score = np.zeros(B)
        self._len = np.zeros(B, dtype=np.int64)
        self._log: dict[str, list] = {"frame": [], "scoring": [], "return": [], "length": [], "env": []}
        self._actions: Optional[np.ndarray] = None

        agent_space = agent_observation_space(vec)
        if obs == "minimap":
            C = agent_space.shape[-1]
            H, W = agent_space.shape[:2]
            extra = N if self.agent_index else 0
            channels = C * N if layout == "joint" else C + extra
            shape = (channels, H, W) if self.channels_first else (H, W, channels)
            obs_space = spaces.Box(0, 255, shape, dtype=np.uint8)
        else:
            low, high = agent_space.low, agent_space.high
            if layout == "joint":
                low, high = np.tile(low, N), np.tile(high, N)
            elif self.agent_index:
                low = np.concatenate([low, np.zeros(N, dtype=np.float32)])
                high = np.concatenate([high, np.ones(N, dtype=np.float32)])
            obs_space = spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
        n = int(vec.n_actions)
        act_space = spaces.MultiDiscrete([n] * N) if layout == "joint" else spaces.Discrete(n)
        n_sb3 = B * N if layout == "agents" else B
        super().__init__(n_sb3, obs_space, act_space)  # type: ignore[call-arg]
        if self.agent_index:
            self._onehot = np.eye(N, dtype=np.float32)
            if obs == "minimap":
                self._onehot = (self._onehot * 255).astype(np.uint8)

    # --- observations ---------------------------------------------------------------------
    def convert(self, obs: np.ndarray) -> np.ndarray:
        """soccer2d observations (B, N, ...) -> this layout's SB3 rows (num_envs, ...)."""
        B, N = obs.shape[0], self.n_players
        if self.channels_first:
            obs = np.moveaxis(obs, -1, 2)                      # (B, N, C, H, W)
        if self.layout == "single":
            return np.ascontiguousarray(obs[:, 0])
        if self.layout == "joint":
            if self.obs_name == "minimap" and not self.channels_first:
                obs = np.moveaxis(obs, 1, -2)                   # (B, H, W, N, C)
                return obs.reshape(B, *obs.shape[1:3], -1)
            return obs.reshape(B, -1, *obs.shape[3:]) if self.obs_name == "minimap" \
                else obs.reshape(B, -1)
        rows = obs.reshape(B * N, *obs.shape[2:])
        if not self.agent_index:
            return np.ascontiguousarray(rows)
        tag = np.tile(self._onehot, (B, 1))                      # (B * N, N)
        if self.obs_name != "minimap":
            return np.concatenate([rows, tag], axis=1)
        if self.channels_first:
            planes = np.broadcast_to(tag[:, :, None, None], (B * N, N) + rows.shape[2:])
            return np.concatenate([rows, planes], axis=1)
        planes = np.broadcast_to(tag[:, None, None, :], rows.shape[:3] + (N,))
        return np.concatenate([rows, planes], axis=-1)

    def _expand(self, x: np.ndarray) -> np.ndarray:
        """Per soccer env (B,) -> per SB3 env."""
        return np.repeat(x, self.n_players) if self.layout == "agents" else x

    # --- SB3 VecEnv API -------------------------------------------------------------------
    def reset(self) -> np.ndarray:
        """Reset every soccer env (with the seed of :meth:`seed` if one was set)."""
        seed = self._seeds[0]
        obs, _ = self.vec.reset(seed=None if seed is None else int(seed))
        self._reset_seeds()
        self._ret[:], self._score[:], self._len[:] = 0.0, 0.0, 0
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return self.convert(obs)

    def step_async(self, actions: np.ndarray) -> None:
        from .gym_env import check_discrete

        B, N = self.vec.num_envs, self.n_players
        n = np.int64(self.vec.n_actions)
        shape = {"single": (B,), "joint": (B, N), "agents": (B * N,)}[self.layout]
        refuse_masked(actions, f"the {self.layout} actions")
        a = np.asarray(actions)
        if self.layout == "single" and a.shape == (B, 1):
            a = a.reshape(B)
        self._actions = check_discrete(a, n, shape, f"the {self.layout} actions").reshape(B, N)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        if self._actions is None:
            raise RuntimeError("step_wait() needs a step_async(actions) first")
        actions, self._actions = self._actions, None
        if self.frame_skip == 1:
            obs, rewards, terminated, truncated, info = self.vec.step(actions)
            self.frames += self.vec.num_envs
            r = rewards[:, 0].astype(np.float32)
            done, timeout = info["done"], truncated & ~terminated
            self._score += scoring_return(info["goal"], self.team)
            self._len += 1
            final_obs = info.get("final_obs")
        else:
            obs, r, done, timeout, final_obs = self._skip_frames(actions)
        self._ret += r
        # .tolist() gives Python bools in one call (a bool() per numpy scalar is ~8x slower)
        infos: list[dict[str, Any]] = [{"TimeLimit.truncated": t}
                                       for t in self._expand(timeout).tolist()]
        if done.any():
            final = self.convert(final_obs)
            per = self.n_players if self.layout == "agents" else 1
            for b in np.flatnonzero(done).tolist():
                episode = {"r": float(self._ret[b]), "l": int(self._len[b]),
                           "scoring": float(self._score[b])}
                for k in range(b * per, (b + 1) * per):
                    infos[k]["terminal_observation"] = final[k]
                    infos[k]["episode"] = dict(episode)
                self._log["frame"].append(self.frames)
                self._log["scoring"].append(self._score[b])
                self._log["return"].append(self._ret[b])
                self._log["length"].append(self._len[b])
                self._log["env"].append(b)
            self._ret[done], self._score[done], self._len[done] = 0.0, 0.0, 0
        return self.convert(obs), self._expand(r), self._expand(done.copy()), infos

    def _skip_frames(self, actions: np.ndarray) -> tuple[np.ndarray, ...]:
        """Play ``frame_skip`` frames with ``actions``; an env whose episode ends stops there.

        The engine steps every env at once, so an env that ended at frame j < k (and was
        reset by the engine) is put back to its first state after each later frame
        (:meth:`soccer2d.env.VecEnv.episode_rows`): its next episode starts at the next
        SB3 step, as if it had waited. Returns ``obs``, the summed reward (B,), ``done``,
        ``timeout`` (ended by the time limit) and the ended envs' last observations.
        """
        vec, B = self.vec, self.vec.num_envs
        total = np.zeros(B, dtype=np.float32)
        live = np.ones(B, dtype=bool)
        done = np.zeros(B, dtype=bool)
        timeout = np.zeros(B, dtype=bool)
        final_obs: Optional[np.ndarray] = None
        waiting: Optional[np.ndarray] = None          # envs reset in this step, held at their start
        held: dict[str, Any] = {}
        held_obs: Optional[np.ndarray] = None
        for _ in range(self.frame_skip):
            obs, rewards, terminated, truncated, info = vec.step(actions)
            if waiting is not None:
                vec.put_episode_rows(waiting, held)
                obs[waiting] = held_obs
            total += np.where(live, rewards[:, 0], 0.0).astype(np.float32)
            self._score += np.where(live, scoring_return(info["goal"], self.team), 0.0)
            self._len += live
            self.frames += int(live.sum())
            ended = info["done"] & live
            if ended.any():
                if final_obs is None:
                    final_obs = np.zeros_like(info["final_obs"])
                final_obs[ended] = info["final_obs"][ended]
                done |= ended
                timeout |= ended & truncated & ~terminated
                live &= ~ended
                waiting = np.flatnonzero(done)
                held = vec.episode_rows(waiting)
                held_obs = obs[waiting].copy()
            if not live.any():
                break
        return obs, total, done, timeout, final_obs

    def episode_log(self) -> dict[str, np.ndarray]:
        """Every finished episode, in order of its end.

        Returns
        -------
        dict of numpy.ndarray, each (E,)
            ``frame``: :attr:`frames` after the step that ended it (int64);
            ``scoring``: goal difference in {-1, 0, 1}; ``return``: sum of the
            training reward; ``length``: steps (int64); ``env``: soccer env row (int64).
        """
        types = {"frame": np.int64, "scoring": np.float64, "return": np.float64, "length": np.int64,
                 "env": np.int64}
        return {k: np.asarray(v, dtype=types[k]) for k, v in self._log.items()}

    def close(self) -> None:
        """Nothing to release."""

    def _indices(self, indices: Any) -> list[int]:
        return list(self._get_indices(indices))

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """The adapter's attribute, once per requested env (the envs share one config)."""
        return [getattr(self, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        """Set an attribute of the adapter; only for all envs at once (they share one config)."""
        if sorted(self._indices(indices)) != list(range(self.num_envs)):
            raise ValueError("the soccer envs of one batch share their attributes: set_attr needs "
                             "indices=None (all envs)")
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None,
                   **method_kwargs: Any) -> list[Any]:
        """Call a method of the adapter once and return its result for each requested env."""
        result = getattr(self, method_name)(*method_args, **method_kwargs)
        return [result] * len(self._indices(indices))

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        """No Gymnasium wrappers are involved: False for each env."""
        return [False] * len(self._indices(indices))
