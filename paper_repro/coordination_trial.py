"""One run of the coordination experiment: train a team on a drill, record its curve, evaluate it.

A run is ``(drill, mode, learner, obs, seed)`` plus the budget and hyper-parameters of its
config (see :mod:`paper_repro.coordination`). Every learner returns the same record:

``curve_t``
    Timesteps (env steps summed over the batch, the paper's and Stable Baselines' count)
    at the end of each of ``curve_points`` equal windows of training.
``curve_reward``
    Mean scoring return (+1 goal for, -1 goal against, 0 otherwise) of the training
    episodes that ended in the window ending at ``curve_t[i]``; ``None`` if none ended.
    The training reward may add GRF's checkpoint reward (config ``rewards``); the curve
    always shows the scoring return, as the paper's figures do.
``player_curves``
    ``independent_with_bots`` only: ``{str(player): curve}`` of each agent trained alone
    beside bots, at the same ``curve_t``; ``curve_reward`` is then their mean. Else ``{}``.
``eval_returns``
    Scoring returns of ``eval_episodes`` episodes (default 200, the paper's Tables 2-5) of
    the team evaluated together, greedy (:func:`hila.coordination.evaluate`). Every run
    evaluates on the same episodes (env seeds ``eval_seed + e``), so modes are paired.
``timesteps``
    Training timesteps of the run (for ``independent_with_bots``: of each agent).
``train_seconds``, ``timesteps_per_s``
    Wall time of training (every agent) and the simulated timesteps per second.
``obs``, ``learner``

Extra keys of the tabular runs: ``simulated_timesteps`` (all agents together),
``players`` (the controlled attackers) and, for ``independent_with_bots`` on
academy_3_vs_1 when ``partial`` is set, ``partial_evals``: the paper's Tables 3 and 4,
``{"wings": returns of LM + RM with a bot CM, "left_middle": LM + CM with a bot RM}``.

Baselines (``learner`` ``"random"`` or ``"bots"``, ``mode`` ``"baseline"``): the same
evaluation of a uniformly random team (a fresh table acting greedily breaks every tie at
random) or of soccer2d's rule-based bots on the attackers; no training, empty curves.

The layered option team (``learner`` ``"options"``, ``mode`` ``"layered"``,
:mod:`hila.coordination.options`): ``curve_t`` / ``curve_reward`` are per improvement
round (frames at its end, mean scoring return of its training episodes); config keys
``world`` (:data:`WORLDS`), ``rounds``, ``frames`` (per round), ``n_envs``,
``decision_steps``, ``explore``, ``z``, ``min_count``; the record adds ``policy``, ``options``, ``changed`` and ``bots_returns``,
the bots evaluated on the same ``eval_episodes`` episodes (paired episode by episode).

Episode rules (config ``rules``, :data:`RULES`; default ``"paper"``): the paper's (a goal,
the ball going out or the time limit ends an episode), ``"academy"``, GRF's academy rule
on top (a change of possession ends it too), or ``"academy_soft"``, the academy rule with
softer tackles and catches; for training and evaluation alike. Those records also carry
``rules``.

The PPO learner (``learner="ppo"``) is :func:`hila.coordination.ppo.train_ppo`, imported
only then, so the tabular runs need only the core dependencies.
"""

from __future__ import annotations

import itertools
import time
from typing import Any

import numpy as np

import soccer2d
from soccer2d.config import GRF_PHYSICS
from hila.coordination import (
    MODES,
    build,
    combine,
    evaluate,
    scenario_players,
    train,
    train_independent,
)
from hila.schedules import linear

__all__ = [
    "BASELINES",
    "DRILLS",
    "LEARNER_NAMES",
    "RECORD_KEYS",
    "RULES",
    "TABULAR_LEARNERS",
    "check_record",
    "evaluate_bots",
    "run_trial",
    "window_curve",
]

#: Keys every run's record has (the PPO runs return exactly these).
RECORD_KEYS = ("curve_t", "curve_reward", "player_curves", "eval_returns", "timesteps",
               "train_seconds", "timesteps_per_s", "obs", "learner")
TABULAR_LEARNERS = ("q", "sarsa")
BASELINES = ("random", "bots")
#: The layered option team (:mod:`hila.coordination.options`), mode :data:`LAYERED`.
OPTION_LEARNER, LAYERED = "options", "layered"
LEARNER_NAMES = TABULAR_LEARNERS + ("ppo", OPTION_LEARNER) + BASELINES
DRILLS = ("academy_1_vs_1", "academy_2_vs_1", "academy_3_vs_1")
#: Episode rules -> the soccer2d.make_vec arguments that set them. ``academy_soft``: the
#: academy rule with softer contests (tackles 0.2 -> 0.05, sliding tackles 0.6 -> 0.15, the
#: keeper's catch 0.8 -> 0.3 per step; physics constants, so for both teams).
RULES = {"paper": {}, "academy": {"academy_rule": True},
         "academy_soft": {"academy_rule": True, "tackle_prob": 0.05, "sliding_prob": 0.15,
                          "catch_prob": 0.3}}
#: Worlds of the layered option team's runs (config ``world``): soccer2d's default drills, or
#: the GRF-modelled ones (issue 11's calibration: ``calibrated=True`` with ``GRF_PHYSICS``).
WORLDS = {"classic": {}, "grf": {"calibrated": True, **GRF_PHYSICS}}
#: The paper's partial evaluations of 3v1 agents trained apart (Tables 3, 4): players driven.
PARTIAL_TEAMS = {"wings": (0, 2), "left_middle": (0, 1)}


def window_curve(timestep: np.ndarray, scoring: np.ndarray, total: int,
                 points: int) -> tuple[list[int], list[float | None]]:
    """Window means of the episodes' scoring returns.

    Parameters
    ----------
    timestep : int array (E,)
        Timestep at which each training episode ended (``train``'s history).
    scoring : float array (E,)
        Its scoring return.
    total : int
        Timesteps of training.
    points : int
        Number of equal windows.

    Returns
    -------
    curve_t : list of int, length ``points``
        ``round(total * (i + 1) / points)``.
    curve_reward : list of float or None
        Mean of the episodes with ``curve_t[i-1] < timestep <= curve_t[i]``; None if none.
    """
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or not 1 <= points <= total:
        raise ValueError(f"curve_points must be an integer in [1, timesteps={total}], got {points!r}")
    edges = np.rint(np.linspace(0, total, int(points) + 1)).astype(np.int64)
    ts, sc = np.asarray(timestep, dtype=np.int64), np.asarray(scoring, dtype=np.float64)
    rewards: list[float | None] = []
    for lo, hi in itertools.pairwise(edges):
        sel = (ts > lo) & (ts <= hi)
        rewards.append(float(sc[sel].mean()) if sel.any() else None)
    return [int(x) for x in edges[1:]], rewards


def _int(config: dict, key: str, minimum: int = 1) -> int:
    v = config[key]
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < minimum:
        raise ValueError(f"config[{key!r}] must be an integer >= {minimum}, got {v!r}")
    return int(v)


def rules_of(config: dict) -> str:
    """The config's episode rules (``"paper"`` when absent); ValueError unless a key of :data:`RULES`."""
    name = config.get("rules", "paper")
    if not isinstance(name, str) or name not in RULES:
        raise ValueError(f"config['rules'] must be one of {tuple(RULES)}, got {name!r}")
    return name


def _learner_kwargs(config: dict, steps: int) -> dict:
    ramp = max(1, round(float(config["epsilon_fraction"]) * steps))
    return {"alpha": float(config["alpha"]), "gamma": float(config["gamma"]),
            "epsilon": linear(float(config["epsilon_start"]), float(config["epsilon_end"]), ramp),
            "initial_value": float(config["initial_value"])}


def evaluate_bots(drill: str, episodes: int, seed: int, **env_kwargs: Any) -> np.ndarray:
    """Scoring returns of soccer2d's bots on every player, on the episodes ``evaluate`` uses.

    Episode ``e`` is the first episode of an env seeded ``seed + e`` (one batch);
    ``env_kwargs`` go to :func:`soccer2d.make_vec` (e.g. ``academy_rule=True``).
    """
    env = soccer2d.make_vec(drill, episodes, seed=seed, controlled=(), **env_kwargs)
    env.reset()
    side = 0  # the attackers are team 0 in the academy drills
    ret, running = np.zeros(episodes), np.ones(episodes, dtype=bool)
    none = np.zeros((episodes, 0), dtype=np.int64)
    while running.any():
        _, _, _, _, info = env.step(none)
        goal = info["goal"]
        ret += np.where(running, np.where(goal == side, 1.0, np.where(goal >= 0, -1.0, 0.0)), 0.0)
        running &= ~info["done"]
    return ret


def world_of(config: dict) -> str:
    """The config's ``world`` (default ``"classic"``), checked against :data:`WORLDS`."""
    world = config.get("world", "classic")
    if not isinstance(world, str) or world not in WORLDS:
        raise ValueError(f"config['world'] must be one of {tuple(WORLDS)}, got {world!r}")
    return world


def env_of(config: dict) -> dict[str, Any]:
    """The :func:`soccer2d.make_vec` keywords of a run's world and episode rules."""
    return {**WORLDS[world_of(config)], **RULES[rules_of(config)]}


def _baseline(config: dict, seed: int) -> dict:
    drill, episodes, eval_seed = config["drill"], _int(config, "eval_episodes"), _int(config, "eval_seed", 0)
    rules_name = rules_of(config)
    world_rules = env_of(config)
    if config["learner"] == "bots":
        returns = evaluate_bots(drill, episodes, eval_seed, **world_rules)
    else:  # a fresh table acting greedily = uniformly random actions (ties broken by its rng)
        team = build("concurrent", drill, seed=seed)
        returns = evaluate(team, episodes=episodes, seed=eval_seed, **world_rules)["returns"]
    return {"rules": rules_name, "curve_t": [], "curve_reward": [], "player_curves": {},
            "eval_returns": [float(x) for x in returns], "timesteps": 0, "train_seconds": 0.0,
            "timesteps_per_s": 0.0, "obs": config["obs"], "learner": config["learner"],
            "simulated_timesteps": 0, "players": list(scenario_players(drill))}


def _tabular(config: dict, seed: int) -> dict:
    drill, mode = config["drill"], config["mode"]
    n_envs, points = _int(config, "n_envs"), _int(config, "curve_points")
    episodes, eval_seed = _int(config, "eval_episodes"), _int(config, "eval_seed", 0)
    steps = -(-_int(config, "timesteps") // n_envs)  # whole batched steps
    total = steps * n_envs
    kwargs = _learner_kwargs(config, steps)
    rules_name = rules_of(config)
    world_rules = env_of(config)
    env_kwargs = {"rewards": config["rewards"], **world_rules}
    learner_seed, env_seed = np.random.SeedSequence(seed).spawn(2)
    players = scenario_players(drill)
    out: dict[str, Any] = {"player_curves": {}, "players": list(players), "rules": rules_name}
    t0 = time.perf_counter()
    if mode == "independent_with_bots":
        teams, histories = train_independent(drill, players, steps, seed=learner_seed, num_envs=n_envs,
                                             learner=config["learner"], env_kwargs=env_kwargs, **kwargs)
        seconds = time.perf_counter() - t0
        curves = {}
        for p, h in zip(players, histories):
            curve_t, curves[str(p)] = window_curve(h["timestep"], h["scoring"], total, points)
        out["player_curves"] = curves
        curve_reward = []
        for vals in zip(*curves.values()):
            curve_reward.append(None if any(v is None for v in vals) else float(np.mean(vals)))
        team = combine(teams)
        if config.get("partial") and drill == "academy_3_vs_1":
            by_player = dict(zip(players, teams))
            out["partial_evals"] = {
                name: [float(x) for x in evaluate(combine([by_player[p] for p in ps]), episodes=episodes,
                                                  seed=eval_seed, **world_rules)["returns"]]
                for name, ps in PARTIAL_TEAMS.items()}
        simulated = total * len(players)
    else:
        team = build(mode, drill, seed=learner_seed, learner=config["learner"], **kwargs)
        env = team.make_env(n_envs, seed=int(env_seed.generate_state(1)[0] >> 1), **env_kwargs)
        history = train(team, env, steps)
        seconds = time.perf_counter() - t0
        curve_t, curve_reward = window_curve(history["timestep"], history["scoring"], total, points)
        simulated = total
    returns = evaluate(team, episodes=episodes, seed=eval_seed, **world_rules)["returns"]
    out.update({"curve_t": curve_t, "curve_reward": curve_reward,
                "eval_returns": [float(x) for x in returns], "timesteps": total,
                "train_seconds": seconds, "timesteps_per_s": simulated / max(seconds, 1e-9),
                "obs": config["obs"], "learner": config["learner"], "simulated_timesteps": simulated})
    return out


def _ppo(config: dict, seed: int) -> dict:
    try:
        from hila.coordination.ppo import train_ppo
    except ModuleNotFoundError as e:
        raise ModuleNotFoundError(
            f"learner 'ppo' needs hila.coordination.ppo and the [deep] extra "
            f"(stable-baselines3, torch==2.13.0): {e}") from e
    record = train_ppo(config["mode"], config["drill"], timesteps=_int(config, "timesteps"), seed=seed,
                       obs=config["obs"], n_envs=_int(config, "n_envs"),
                       curve_points=_int(config, "curve_points"),
                       eval_episodes=_int(config, "eval_episodes"),
                       ppo_kwargs=config.get("ppo_kwargs"), env_kwargs=_ppo_env(config),
                       partial=(PARTIAL_TEAMS if config.get("partial") and config["drill"] == "academy_3_vs_1"
                                and config["mode"] == "independent_with_bots" else None))
    # a window without an episode end is NaN there; JSON has no NaN, the record says None
    record["curve_reward"] = _none_for_nan(record["curve_reward"])
    record["player_curves"] = {p: _none_for_nan(c) for p, c in record["player_curves"].items()}
    return record


def _ppo_env(config: dict) -> dict[str, Any] | None:
    """A PPO run's env keywords: world, rules and, if the config sets one, ``frame_skip``."""
    env = env_of(config)
    if "frame_skip" in config:
        env["frame_skip"] = _int(config, "frame_skip")
    return env or None


def _options(config: dict, seed: int) -> dict:
    """The layered option team (:func:`hila.coordination.options.train_option_team`)."""
    from hila.coordination.options import train_option_team
    rules_name = rules_of(config)
    world = world_of(config)
    env_kwargs = env_of(config)
    record = train_option_team(
        config["drill"], seed=seed, rounds=_int(config, "rounds"), frames=_int(config, "frames"),
        n_envs=_int(config, "n_envs"), decision_steps=_int(config, "decision_steps"),
        explore=float(config["explore"]), z=float(config["z"]), min_count=_int(config, "min_count", 2),
        eval_episodes=_int(config, "eval_episodes"), eval_seed=_int(config, "eval_seed", 0),
        env_kwargs=env_kwargs or None)
    bots = evaluate_bots(config["drill"], _int(config, "eval_episodes"), _int(config, "eval_seed", 0),
                         **env_kwargs)
    return {**record, "bots_returns": [float(x) for x in bots], "rules": rules_name, "world": world,
            "players": list(scenario_players(config["drill"]))}


def _none_for_nan(values: list) -> list:
    return [None if v is None or not np.isfinite(v) else float(v) for v in values]


def check_record(record: object) -> dict:
    """Raise TypeError / ValueError unless ``record`` is a dict with every key of :data:`RECORD_KEYS`."""
    if not isinstance(record, dict):
        raise TypeError(f"a run record must be a dict, got {type(record).__name__}")
    missing = [k for k in RECORD_KEYS if k not in record]
    if missing:
        raise ValueError(f"run record lacks {missing}; a record has {RECORD_KEYS}")
    if len(record["curve_t"]) != len(record["curve_reward"]):
        raise ValueError("curve_t and curve_reward must have the same length")
    for p, c in record["player_curves"].items():
        if len(c) != len(record["curve_t"]):
            raise ValueError(f"player_curves[{p!r}] must have one value per curve_t")
    return record


def run_trial(config: dict, seed: int) -> dict:
    """The record of one run (see the module docstring).

    Parameters
    ----------
    config : dict
        ``drill``, ``mode``, ``learner``, ``obs``, ``timesteps``, ``n_envs``,
        ``curve_points``, ``eval_episodes``, ``eval_seed``; tabular learners also
        ``rewards``, ``alpha``, ``gamma``, ``epsilon_start``, ``epsilon_end``,
        ``epsilon_fraction`` (of the batched steps over which epsilon falls linearly),
        ``initial_value`` and ``partial``; PPO ``ppo_kwargs`` and optionally ``frame_skip``;
        optional ``rules`` (:data:`RULES`) and ``world`` (:data:`WORLDS`, default ``"classic"``).
    seed : int
        ``SeedSequence(seed)`` spawns the learners' and the env's seeds.
    """
    drill, learner = config.get("drill"), config.get("learner")
    if drill not in DRILLS:
        raise ValueError(f"config['drill'] must be one of {DRILLS}, got {drill!r}")
    rules_of(config)
    if learner not in LEARNER_NAMES:
        raise ValueError(f"config['learner'] must be one of {LEARNER_NAMES}, got {learner!r}")
    if learner in BASELINES:
        if config.get("mode") != "baseline":
            raise ValueError(f"learner {learner!r} is a baseline: config['mode'] must be 'baseline'")
        return check_record(_baseline(config, seed))
    if learner == OPTION_LEARNER:
        if config.get("mode") != LAYERED:
            raise ValueError(f"learner {OPTION_LEARNER!r} is the layered option team: config['mode'] "
                             f"must be {LAYERED!r}")
        return check_record(_options(config, seed))
    if config.get("mode") not in MODES:
        raise ValueError(f"config['mode'] must be one of {MODES}, got {config.get('mode')!r}")
    if learner == "ppo":
        return check_record(_ppo(config, seed))
    if config.get("obs") != "tabular":
        raise ValueError(f"tabular learners use obs='tabular', got {config.get('obs')!r}")
    return check_record(_tabular(config, seed))
