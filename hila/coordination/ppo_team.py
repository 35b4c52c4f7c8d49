"""PPO teams of the four coordination modes: which SB3 models drive which players, how they learn.

Every team has ``models`` (the distinct ``stable_baselines3.PPO`` models),
``drives`` (``drives[j]``: the player indices model ``j`` acts for),
``train_envs`` (the :mod:`soccer2d.sb3` envs it learns on), ``learn(timesteps)``
and, for evaluation, ``eval_env(num_envs, seed)`` plus ``act(obs)`` (greedy
actions for that env's observations). See :mod:`hila.coordination.ppo` for the
choices made.

Every mode learns through :func:`hila.coordination.ppo_lockstep.train_lockstep`
(SB3's ``collect_rollouts`` then ``train()``), sampling its rollouts with
:func:`~hila.coordination.ppo_lockstep.policy_step_fast` and the team's own
``sampler_rng``; ``sampler="sb3"`` samples with SB3's ``policy(obs)`` instead, which for
the one-model modes is exactly ``PPO.learn``.
"""

from __future__ import annotations

import math
from typing import Any, Optional, Sequence

import numpy as np

from hila.coordination.ppo_config import policy_name, ppo_kwargs_for
from hila.coordination.ppo_lockstep import make_env_free_ppo, train_lockstep

#: How the rollouts' actions are drawn: the fast path, or SB3's own ``policy(obs)``.
SAMPLERS = ("fast", "sb3")

__all__ = ["PPOTeam", "CentralizedPPO", "ConcurrentPPO", "SharedPPO", "IndependentPPO",
           "build_ppo_team", "TRAIN_REWARDS"]

#: Training reward: scoring plus GRF's checkpoints ("gains reward as it advances the ball").
TRAIN_REWARDS = "scoring,checkpoints"


def _seed_int(ss: np.random.SeedSequence) -> int:
    """A seed for SB3 (``np.random.seed`` takes < 2**32) or a soccer2d batch (seed + B must fit)."""
    return int(ss.generate_state(1, dtype=np.uint32)[0] >> 1)


class PPOTeam:
    """Base class (see the module docstring).

    Parameters
    ----------
    mode : str
    scenario : str
    players : tuple of int
        The attackers, in column order.
    obs : str
    n_envs : int
        Soccer envs B per training batch.
    seed : numpy.random.SeedSequence
        Spawns two children: the models' and envs' seeds, and ``sampler_rng``.
    ppo_kwargs : dict, optional
    env_kwargs : dict, optional
        Extra :func:`soccer2d.sb3.make_sb3_vec` keywords for the training and
        evaluation envs (e.g. ``academy_rule=True``, ``time_limit``).
    sampler : {"fast", "sb3"}
        How rollouts draw their actions (:data:`SAMPLERS`).
    """

    mode = ""

    def __init__(self, scenario: str, players: Sequence[int], obs: str, n_envs: int,
                 seed: np.random.SeedSequence, ppo_kwargs: Optional[dict],
                 env_kwargs: Optional[dict] = None, sampler: str = "fast") -> None:
        self.scenario, self.players, self.obs = scenario, tuple(int(p) for p in players), obs
        self.n_envs, self.ppo_kwargs = int(n_envs), ppo_kwargs
        self.env_kwargs = dict(env_kwargs or {})
        self.models: list[Any] = []
        self.drives: list[tuple[int, ...]] = []
        self.train_envs: list[Any] = []
        self._seed, sampler_seed = seed.spawn(2)
        self.sampler = sampler
        #: Draws the rollouts' actions (``sampler="fast"``).
        self.sampler_rng = np.random.default_rng(sampler_seed)

    @property
    def n_players(self) -> int:
        return len(self.players)

    def _env(self, layout: str, num_envs: int, seed: int, **kw: Any) -> Any:
        from soccer2d.sb3 import make_sb3_vec
        kw.setdefault("controlled", self.players)
        return make_sb3_vec(self.scenario, num_envs, layout=layout, seed=seed, obs=self.obs,
                            **self.env_kwargs, **kw)

    def _ppo(self, env: Any, seed: int) -> Any:
        """``PPO(policy, env, seed=seed)``; SB3 seeds torch, numpy, ``random`` and the env with it."""
        from stable_baselines3 import PPO
        from stable_baselines3.common.logger import Logger

        model = PPO(policy_name(self.obs), env, seed=seed, device="cpu",
                    **ppo_kwargs_for(env.num_envs, self.ppo_kwargs, self.obs))
        model.set_logger(Logger(folder=None, output_formats=[]))
        return model

    @property
    def frame_skip(self) -> int:
        """Env frames per decision (``env_kwargs["frame_skip"]``, default 1)."""
        return int(self.env_kwargs.get("frame_skip", 1))

    def rollouts(self, timesteps: int) -> int:
        """Rollouts (PPO updates) needed for at least ``timesteps`` env frames per learner."""
        per_rollout = self.models[0].n_steps * self.n_envs * self.frame_skip
        return max(1, math.ceil(timesteps / per_rollout))

    def frames_per_learner(self, timesteps: int) -> int:
        """Env frames each learner trains on for ``timesteps`` (rounded up to whole rollouts).

        With frame skip k a rollout step is k frames, fewer for an env whose episode
        ended inside it; this is the budget, the envs' ``frames`` what was played.
        """
        return self.rollouts(timesteps) * self.models[0].n_steps * self.n_envs * self.frame_skip

    def learn(self, timesteps: int) -> None:
        """Train every model on ``frames_per_learner(timesteps)`` env frames (the mode's way)."""
        raise NotImplementedError(f"{type(self).__name__} is the base class: build a mode's team")

    def _train(self, models: Sequence[Any], env: Any, timesteps: int) -> None:
        rng = self.sampler_rng if self.sampler == "fast" else None
        train_lockstep(models, env, self.rollouts(timesteps), rng)

    def eval_env(self, num_envs: int, seed: int) -> Any:
        """All attackers controlled by the team, scoring reward only."""
        return self._env("agents", num_envs, seed, rewards="scoring")

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Greedy actions (B * N,) for an ``agents`` env's rows: model ``j`` on rows ``[i::N]``."""
        N = self.n_players
        out = np.zeros(obs.shape[0], dtype=np.int64)
        for model, players in zip(self.models, self.drives):
            for p in players:
                i = self.players.index(p)
                out[i::N] = model.predict(np.ascontiguousarray(obs[i::N]), deterministic=True)[0]
        return out


class CentralizedPPO(PPOTeam):
    """One PPO over the joint action ``MultiDiscrete([19] * N)`` and the joint observation."""

    mode = "centralized"

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        s = _seed_int(self._seed)
        env = self._env("joint", self.n_envs, s, rewards=TRAIN_REWARDS)
        self.train_envs = [env]
        self.models = [self._ppo(env, s)]
        self.drives = [self.players]

    def learn(self, timesteps: int) -> None:
        self._train(self.models, self.train_envs[0], timesteps)

    def eval_env(self, num_envs: int, seed: int) -> Any:
        return self._env("joint", num_envs, seed, rewards="scoring")

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self.models[0].predict(obs, deterministic=True)[0]


class SharedPPO(PPOTeam):
    """One PPO on B * N agents-as-envs; each row carries the one-hot of its player's index."""

    mode = "parameter_sharing"

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        s = _seed_int(self._seed)
        env = self._env("agents", self.n_envs, s, rewards=TRAIN_REWARDS, agent_index=True)
        self.train_envs = [env]
        self.models = [self._ppo(env, s)]
        self.drives = [self.players]

    def learn(self, timesteps: int) -> None:
        # one model over the B * N agent rows: its num_timesteps counts N per frame, as SB3's would
        self._train(self.models, self.train_envs[0], timesteps)

    def eval_env(self, num_envs: int, seed: int) -> Any:
        return self._env("agents", num_envs, seed, rewards="scoring", agent_index=True)

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self.models[0].predict(obs, deterministic=True)[0]


class ConcurrentPPO(PPOTeam):
    """N PPO models, one per attacker, learning in lockstep on one batch with the team reward."""

    mode = "concurrent"

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        env_seed, *model_seeds = self._seed.spawn(1 + self.n_players)
        env = self._env("agents", self.n_envs, _seed_int(env_seed), rewards=TRAIN_REWARDS)
        self.train_envs = [env]
        kw = ppo_kwargs_for(self.n_envs, self.ppo_kwargs, self.obs)
        self.models = [make_env_free_ppo(policy_name(self.obs), env.observation_space, env.action_space,
                                         self.n_envs, seed=_seed_int(s), **kw) for s in model_seeds]
        self.drives = [(p,) for p in self.players]

    def learn(self, timesteps: int) -> None:
        self._train(self.models, self.train_envs[0], timesteps)


class IndependentPPO(PPOTeam):
    """One PPO per attacker, each trained alone (one after another) with bots on every other player."""

    mode = "independent_with_bots"

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        for p, child in zip(self.players, self._seed.spawn(self.n_players)):
            s = _seed_int(child)
            env = self._env("single", self.n_envs, s, rewards=TRAIN_REWARDS, controlled=(p,))
            self.train_envs.append(env)
            self.models.append(self._ppo(env, s))
            self.drives.append((p,))

    def learn(self, timesteps: int) -> None:
        for model, env in zip(self.models, self.train_envs):
            self._train([model], env, timesteps)


TEAMS = {cls.mode: cls for cls in (CentralizedPPO, ConcurrentPPO, SharedPPO, IndependentPPO)}


def build_ppo_team(mode: str, scenario: str, *, seed: np.random.SeedSequence, obs: str = "simple",
                   n_envs: int = 8, ppo_kwargs: Optional[dict] = None,
                   players: Optional[Sequence[int]] = None,
                   env_kwargs: Optional[dict] = None, sampler: str = "fast") -> PPOTeam:
    """Fresh SB3 models for ``mode`` over ``scenario`` (the attackers by default).

    Parameters
    ----------
    mode : {"centralized", "concurrent", "parameter_sharing", "independent_with_bots"}
    scenario : str
    seed : numpy.random.SeedSequence
        Spawns the envs' and models' seeds.
    obs : {"simple", "raw", "minimap"}
    n_envs : int
    ppo_kwargs : dict, optional
    players : sequence of int, optional
    env_kwargs : dict, optional
        See :class:`PPOTeam`; ``controlled``, ``rewards``, ``obs``, ``layout``,
        ``seed`` and ``agent_index`` are the team's own.
    sampler : {"fast", "sb3"}
        How rollouts draw their actions (:data:`SAMPLERS`).

    Returns
    -------
    PPOTeam
    """
    from hila.coordination.build import scenario_players

    if mode not in TEAMS:
        raise ValueError(f"mode must be one of {tuple(TEAMS)}, got {mode!r}")
    if sampler not in SAMPLERS:
        raise ValueError(f"sampler must be one of {SAMPLERS}, got {sampler!r}")
    players = scenario_players(scenario) if players is None else tuple(players)
    if not isinstance(env_kwargs, (dict, type(None))):
        raise TypeError(f"env_kwargs must be a dict or None, got {type(env_kwargs).__name__}")
    own = sorted(set(env_kwargs or {}) & {"controlled", "rewards", "obs", "layout", "seed", "agent_index"})
    if own:
        raise TypeError(f"env_kwargs may not set {own}: the mode sets them")
    return TEAMS[mode](scenario, players, obs, n_envs, seed, ppo_kwargs, env_kwargs, sampler)
