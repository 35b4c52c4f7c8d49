"""Passing (HILA paper, section 4.1): pass-success rate against learning time.

Five lines. Three, each over ``seeds`` seeds, on the 4 v 2 passing drill of
:mod:`paper_repro.passing_env` (one learning cycle = one pass attempt; E(t) = 6 players):

``hila``
    The four attackers learn with the 8-step HILA cycle (:class:`hila.cycle.HilaCycle`,
    ``weighting="hila"``): W from H and H', ``r_i = W_i R``.
``equal``
    The same learners and cycle without the collaborative knowledge in the reward:
    ``weighting="equal"``, ``W_i = 1/4``.
``bots``
    No learning: all four attackers played by the bots' own rules
    (:func:`soccer2d.bots.bot_controls`), cycles cut the same way
    (:func:`paper_repro.passing_env.bot_pass_cycles`).

Two, each over ``match_seeds`` seeds of ``match_n_cycles`` cycles, inside the full 11 v 11
match (:class:`paper_repro.passing_env.MatchPassingTeam`): E(t) is the raw state of the 22
players and the ball (the paper's "positions and velocities of the 22 players and the
ball"); the agents of a cycle are team 0's holder and his three nearest outfield teammates,
the bots play everyone else:

``hila_match``
    As ``hila``, in the match.
``equal_match``
    As ``equal``, in the match.

The learner of each agent (``learner``, one of ``LEARNERS``), every one a library learner
through its public API, fed ``r_i = W_i R`` at every decision:

``"automaton"``
    A table of L_R-I learning automata (:class:`hila.learners.LearningAutomaton`,
    ``penalty_rate=0``; "adjusting the decision-making probability with feedback",
    section 3.2): ``p += reward_rate * r_i * (e_a - p)`` for ``r_i > 0``.
``"automaton_lrp"``
    The same automata as L_R-P (``penalty_rate > 0``): also a penalty step of size
    ``penalty_rate * |r_i|`` for ``r_i < 0``. R is never negative unless
    ``failure_reward < 0`` (:class:`paper_repro.passing_env.PassingDrillTeam`), so this
    learner requires it.
``"softmax_pg"``
    Tabular softmax REINFORCE (:class:`hila.learners.SoftmaxPolicyGradient`, no
    baseline): one decision is one bandit step whose return is ``r_i``,
    ``theta[s] += pg_alpha * r_i * (e_a - pi(. | s))``.
``"q"``
    Q-learning (:func:`hila.cycle.make_q_agents` with one Dyna planning backup per
    decision, ``n_planning=1``).

The first three take steps proportional to the size of ``r_i``, so the weights W scale
each agent's learning directly; greedy Q-learning from a zero table with rewards >= 0
ignores a positive scale of its reward. ``PROFILES["learners"]`` compares HILA with equal
weights for the three (:func:`compare_to_equal`).

The measure is the *pass-success rate*: the fraction of the cycles of a block that end in
a completed pass (a cycle that loses the ball or times out without passing counts as a
failure). Also reported: the pass accuracy (completed / played passes) and the share of
refused requests.

Config fields (``PROFILES[...]``; one run = one method, learner and seed)
--------------------------------------------------------------------------
n_cycles : int
    Learning cycles (pass attempts) per run of a drill line.
match_n_cycles, match_seeds : int
    The same for the match lines (``match_n_cycles`` a multiple of ``block``).
match_length_steps : int
    Steps (0.1 s) of one match before a new one starts.
block : int
    Cycles per point of the curve.
seeds : int
    Seeds per method (0 .. seeds - 1).
methods : list of str
    Lines to run, from ``METHODS``.
learner : {"automaton", "automaton_lrp", "softmax_pg", "q"}
    The learner of every run (see above).
learners : list of str, optional
    Several learners, one sweep each over ``methods`` and ``seeds`` (the ``bots`` line,
    which learns nothing, only with the first); replaces ``learner``.
reward_rate : float
    Automaton reward step size (both automata).
penalty_rate : float
    L_R-P penalty step size in (0, 1] (``automaton_lrp``).
pg_alpha : float
    Softmax policy-gradient step size > 0 (``softmax_pg``).
failure_reward : float
    R in [-1, 0] of the decision that ends a cycle without a completed pass (0: the
    paper's R; < 0 needed by ``automaton_lrp``).
alpha, epsilon, gamma : float
    Q-learning (learner "q"); gamma is also step (8)'s discount.
n_levels : int
    Fuzzy levels of step (2) (both learning lines).
eta, eta_prime : float
    Step (7) rates of H and H'.
decision_steps, max_decisions, max_flight : int
    See :class:`paper_repro.passing_env.PassingDrillTeam`.
"""

from __future__ import annotations

import csv
import math
import pathlib
from typing import Any

import numpy as np

from hila.cycle import HilaCycle, make_q_agents
from hila.learners import LearningAutomaton, SoftmaxPolicyGradient
from hila.mas import Agent
from paper_repro.passing_env import MatchPassingTeam, PassingDrillTeam, bot_pass_cycles
from paper_repro.record_schema import (
    Anything,
    DictOf,
    Integer,
    ListOf,
    Nullable,
    Real,
    Schema,
    Text,
    per,
)
from paper_repro.table1_stats import bootstrap_ci
from soccer2d.atomic import atomic_open, atomic_savefig

NAME = "passing"
METHODS = ("hila", "equal", "bots", "hila_match", "equal_match")
MATCH_METHODS = ("hila_match", "equal_match")
LEARNERS = ("automaton", "automaton_lrp", "softmax_pg", "q")
#: The learners' names in the report.
LEARNER_NAMES = {"automaton": "L_R-I", "automaton_lrp": "L_R-P", "softmax_pg": "softmax PG",
                 "q": "Q-learning (Dyna)"}

_COMMON = {"learner": "automaton", "reward_rate": 0.3, "penalty_rate": 0.3, "pg_alpha": 1.0,
           "failure_reward": 0.0, "alpha": 0.1, "epsilon": 0.1,
           "gamma": 0.9, "n_levels": 3, "eta": 0.1, "eta_prime": 1.0, "decision_steps": 5,
           "max_decisions": 10, "max_flight": 30, "match_length_steps": 3000,
           "methods": list(METHODS)}

#: The profiles: ``quick`` (<= ~45 s on 2 cores), ``default`` (<= ~6 min) and ``learners``
#: (HILA against equal weights for L_R-I, L_R-P and softmax PG, <= ~15 min on one core:
#: ``python -m paper_repro passing --profile learners``).
PROFILES: dict[str, dict] = {
    "quick": {**_COMMON, "n_cycles": 600, "block": 100, "seeds": 5,
              "match_n_cycles": 300, "match_seeds": 3},
    "default": {**_COMMON, "n_cycles": 4000, "block": 250, "seeds": 6,
                "match_n_cycles": 2000, "match_seeds": 4},
    "learners": {**_COMMON, "learners": ["automaton", "automaton_lrp", "softmax_pg"],
                 "methods": ["hila", "equal"], "failure_reward": -1.0,
                 "n_cycles": 2000, "block": 250, "seeds": 10},
}

#: The run's own fields (the rest of a profile is the sweep's).
_RUN_KEYS = ("method", "n_cycles", "block", "learner", "reward_rate", "penalty_rate",
             "pg_alpha", "failure_reward", "alpha", "epsilon", "gamma", "n_levels", "eta",
             "eta_prime", "decision_steps", "max_decisions", "max_flight")


def runs(profile: dict) -> list:
    """The (method x seed) runs of ``profile``."""
    from paper_repro.runner import Run

    _check_profile(profile)
    learners = profile_learners(profile)
    out = []
    for learner in learners:
        for method in profile["methods"]:
            if method == "bots" and learner != learners[0]:
                continue                                    # the bots learn nothing
            config = {k: profile[k] for k in _RUN_KEYS if k != "method"}
            config["method"], config["learner"] = method, learner
            seeds = profile["seeds"]
            if method in MATCH_METHODS:
                config["n_cycles"], seeds = profile["match_n_cycles"], profile["match_seeds"]
                config["match_length_steps"] = profile["match_length_steps"]
            out += [Run(NAME, config, seed) for seed in range(int(seeds))]
    return out


def profile_learners(profile: dict) -> list[str]:
    """The learners a profile sweeps: ``profile["learners"]``, else ``[profile["learner"]]``.

    Raises
    ------
    ValueError
        An unknown learner (naming ``LEARNERS``), an empty or repeated list.
    """
    learners = profile.get("learners")
    if learners is None:
        learners = [profile.get("learner")]
    if isinstance(learners, str) or not isinstance(learners, (list, tuple)) or not learners:
        raise ValueError(f"learners must be a non-empty list of names from {LEARNERS}, got "
                         f"{learners!r}")
    for name in learners:
        _check_learner_name(name)
    if len(set(learners)) != len(learners):
        raise ValueError(f"learners must not repeat a name, got {list(learners)}")
    return list(learners)


def _check_learner_name(name: Any) -> None:
    if not isinstance(name, str) or name not in LEARNERS:
        raise ValueError(f"learner must be one of {LEARNERS}, got {name!r}")


def _check_learner(config: dict) -> None:
    """The learner's name and the settings it needs (ValueError naming what is wrong)."""
    name = config.get("learner")
    _check_learner_name(name)
    if name == "automaton_lrp":
        b = config.get("penalty_rate")
        if isinstance(b, bool) or not isinstance(b, (int, float)) or not 0.0 < b <= 1.0:
            raise ValueError(f"learner 'automaton_lrp' (L_R-P) needs penalty_rate in (0, 1], "
                             f"got {b!r} (penalty_rate 0 is L_R-I: learner 'automaton')")
        if not config.get("failure_reward", 0.0) < 0.0:
            raise ValueError("learner 'automaton_lrp' (L_R-P) needs failure_reward < 0: with "
                             "R >= 0 its penalty step never runs and it is L_R-I, got "
                             f"failure_reward={config.get('failure_reward', 0.0)!r}")


def _check_profile(profile: dict) -> None:
    keys = _RUN_KEYS + ("seeds", "methods")
    if any(m in MATCH_METHODS for m in profile.get("methods", ())):
        keys += ("match_n_cycles", "match_seeds", "match_length_steps")
    missing = [k for k in keys if k != "method" and k not in profile]
    if missing:
        raise KeyError(f"the passing profile lacks {missing}; see paper_repro.passing.PROFILES")
    bad = [m for m in profile["methods"] if m not in METHODS]
    if bad:
        raise ValueError(f"methods must be from {METHODS}, got {bad}")
    for learner in profile_learners(profile):
        _check_learner({**profile, "learner": learner})


def _agents(env: PassingDrillTeam, config: dict, rng: np.random.Generator) -> list[Agent]:
    """The four agents with ``config["learner"]``, each learner on its own spawned stream."""
    _check_learner(config)
    L, learner = int(config["n_levels"]), config["learner"]
    if learner == "q":
        return make_q_agents(env, rng, n_levels=L, alpha=config["alpha"],  # Dyna, as before
                             gamma=config["gamma"], epsilon=config["epsilon"], n_planning=1)
    agents = []
    for i, child in enumerate(rng.spawn(env.n_agents)):
        n_s, n_a = env.n_local_states[i] * L, env.n_actions[i]
        if learner == "softmax_pg":        # update(s, a, G): one decision, one bandit step
            f = SoftmaxPolicyGradient(n_s, n_a, alpha=config["pg_alpha"], gamma=config["gamma"],
                                      rng=child)
        else:                              # L_R-I (penalty_rate 0) or L_R-P
            b = config["penalty_rate"] if learner == "automaton_lrp" else 0.0
            f = LearningAutomaton(n_s, n_a, reward_rate=config["reward_rate"], penalty_rate=b,
                                  rng=child)
        agents.append(Agent(n_s, n_a, f, n_planning=0, name=f"attacker{i}"))
    return agents


def run_one(config: dict, seed: int) -> dict:
    """One run: ``config["method"]`` for ``n_cycles`` cycles from ``default_rng(seed)``.

    Returns
    -------
    dict (JSON-able)
        ``method``, ``learner`` and ``seed`` of the run; ``outcomes``: counts per block of
        each outcome (``completed``, ``failed``, ``lost``, ``timeout``); ``success``: the
        pass-success rate per block;
        ``accuracy``: completed / played passes per block (NaN -> None when none was
        played); ``refused``: refused requests per block; for the learning lines the
        final H, H' and the mean weights of holder / receiver / others at completed passes.
    """
    method = config["method"]
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    _check_learner(config)
    n_cycles, block = int(config["n_cycles"]), int(config["block"])
    if n_cycles < 1 or block < 1 or n_cycles % block:
        raise ValueError(f"n_cycles must be a positive multiple of block, got {n_cycles}, "
                         f"{block}")
    rng = np.random.default_rng(seed)
    env_kw = {k: int(config[k]) for k in ("decision_steps", "max_decisions", "max_flight")}
    kicked = np.zeros(n_cycles, dtype=np.int64)
    refused = np.zeros(n_cycles, dtype=np.int64)
    extra: dict[str, Any] = {}
    if method == "bots":
        outcomes = bot_pass_cycles(n_cycles, rng, **env_kw)
        kicked[:] = [o in ("completed", "failed") for o in outcomes]
    else:
        if method in MATCH_METHODS:
            if "match_length_steps" not in config:
                raise KeyError(f"method {method!r} needs config['match_length_steps']")
            env = MatchPassingTeam(length_steps=int(config["match_length_steps"]),
                                   failure_reward=config.get("failure_reward", 0.0), **env_kw)
        else:
            env = PassingDrillTeam(failure_reward=config.get("failure_reward", 0.0), **env_kw)
        agents = _agents(env, config, rng)
        driver = HilaCycle(env, agents, eta=config["eta"], eta_prime=config["eta_prime"],
                           n_levels=int(config["n_levels"]),
                           weighting=method.removesuffix("_match"),
                           gamma=config["gamma"], max_steps=int(config["max_decisions"]))
        outcomes = []
        w_roles = np.zeros(3)
        n_pass = 0
        for c in range(n_cycles):
            rec = driver.run_cycle(rng)
            info = rec.infos[-1]
            outcomes.append(info["outcome"])
            kicked[c] = sum(bool(i["kicked"]) for i in rec.infos)
            refused[c] = sum(i["negotiation"] == "refused" for i in rec.infos)
            if info["outcome"] == "completed" and info["receiver"] >= 0:
                W = rec.W[-1]
                h, r = info["holder"], info["receiver"]
                others = [j for j in range(env.n_agents) if j not in (h, r)]
                w_roles += (W[h], W[r], W[others].mean())
                n_pass += 1
        extra = {"H": driver.H.round(6).tolist(), "H_prime": driver.H_prime.round(6).tolist(),
                 "weights_at_pass": (w_roles / max(n_pass, 1)).round(6).tolist()}
    names = ("completed", "failed", "lost", "timeout")
    blocks = np.array(outcomes, dtype=object).reshape(-1, block)
    counts = {k: [int((b == k).sum()) for b in blocks] for k in names}
    kb = kicked.reshape(-1, block).sum(axis=1)
    success = [counts["completed"][i] / block for i in range(len(kb))]
    accuracy = [counts["completed"][i] / kb[i] if kb[i] else None for i in range(len(kb))]
    return {"method": method, "learner": config["learner"], "seed": int(seed),
            "block": block, "outcomes": counts, "success": success,
            "accuracy": accuracy, "kicked": kb.tolist(),
            "refused": refused.reshape(-1, block).sum(axis=1).tolist(), **extra}


OUTCOMES = ("completed", "failed", "lost", "timeout")


def _n_blocks(config: dict) -> int:
    return config["n_cycles"] // config["block"]


def _blocks_add_up(result: dict, config: dict) -> str | None:
    """Every cycle of a block has one outcome; the success rate is the completed share."""
    block = config["block"]
    for b in range(_n_blocks(config)):
        total = sum(result["outcomes"][k][b] for k in OUTCOMES)
        if total != block:
            return f"the outcomes of block {b} add up to {total}, not the block of {block}"
        if abs(result["success"][b] - result["outcomes"]["completed"][b] / block) > 1e-9:
            return (f"success[{b}] = {result['success'][b]!r} is not completed / block = "
                    f"{result['outcomes']['completed'][b]} / {block}")
    return None


#: What :func:`run_one` returns and :func:`summarize` reads (checked by the runner on reuse).
RESULT_SCHEMA = Schema(
    {"method": Text(lambda c: [c["method"]]), "learner": Text(lambda c: [c["learner"]]),
     "seed": Integer(0), "block": Integer(per("block"), per("block")),
     "outcomes": DictOf(ListOf(Integer(0, per("block")), length=_n_blocks), keys=OUTCOMES),
     "success": ListOf(Real(0, 1), length=_n_blocks),
     "accuracy": ListOf(Nullable(Real(0, 1)), length=_n_blocks),
     "kicked": ListOf(Integer(0), length=_n_blocks),
     "refused": ListOf(Integer(0), length=_n_blocks),
     "H": Anything(), "H_prime": Anything(),
     "weights_at_pass": ListOf(Real(0, 1), length=3)},
    optional=("H", "H_prime", "weights_at_pass"), checks=(_blocks_add_up,))


#: What :func:`compare_to_equal` concludes.
VERDICTS = ("HILA better", "equal better", "cannot be told apart")
#: Bootstrap resamples of each CI in the summary, and the seed of their generator.
CI_RESAMPLES, CI_SEED = 10_000, 0


def verdict(diff_ci: tuple[float, float]) -> str:
    """``"HILA better"`` if the CI of hila - equal is above 0, ``"equal better"`` if below,
    else (it covers 0, ends included) ``"cannot be told apart"``."""
    lo, hi = (float(v) for v in diff_ci)
    if not lo <= hi:
        raise ValueError(f"diff_ci must be (low, high) with low <= high, got {diff_ci!r}")
    return VERDICTS[0] if lo > 0.0 else VERDICTS[1] if hi < 0.0 else VERDICTS[2]


def compare_to_equal(hila: np.ndarray, equal: np.ndarray, rng: np.random.Generator,
                     n_resamples: int = CI_RESAMPLES, level: float = 0.95) -> dict:
    """HILA against equal weights over seeds: means and percentile bootstrap CIs.

    The CIs are :func:`paper_repro.table1_stats.bootstrap_ci` (percentile bootstrap of the
    mean) over the seeds: of ``hila``, of ``equal``, and of the paired differences
    ``hila[k] - equal[k]`` (the two runs of seed k start from the same generator state).
    Only the seeds are resampled: each value is one seed's number (e.g. the pass-success
    rate of its final block), the cycles inside it are not resampled.

    Parameters
    ----------
    hila, equal : array_like, shape (n,)
        One finite number per seed, in the same seed order.
    rng : numpy.random.Generator
        Draws the resamples (hila's CI, then equal's, then the difference's).
    n_resamples : int
        Resamples per CI (>= 1).
    level : float
        Confidence level in (0, 1).

    Returns
    -------
    dict (JSON-able)
        ``n_seeds``; ``hila``, ``equal``, ``diff`` (hila - equal): each ``{"mean": float,
        "ci": [low, high]}``; ``verdict``: :func:`verdict` of the difference's CI.
    """
    h, e = np.asarray(hila, dtype=np.float64), np.asarray(equal, dtype=np.float64)
    if h.ndim != 1 or h.shape != e.shape or h.size == 0:
        raise ValueError(f"hila and equal must be non-empty 1-d arrays of one value per seed, "
                         f"of the same length, got shapes {h.shape} and {e.shape}")
    out: dict[str, Any] = {"n_seeds": int(h.size)}
    for name, x in (("hila", h), ("equal", e), ("diff", h - e)):
        lo, hi = bootstrap_ci(x, rng, n_resamples, level)
        out[name] = {"mean": float(x.mean()), "ci": [lo, hi]}
    out["verdict"] = verdict(out["diff"]["ci"])
    return out


def _final_blocks_by_seed(results: list[dict]) -> dict[int, float]:
    """Seed -> the pass-success rate of the run's final block."""
    return {int(r["seed"]): float(r["success"][-1]) for r in results}


def _families(results: list[dict]) -> dict[str, dict]:
    """:func:`compare_to_equal` of the drill's final blocks, per learner that ran both lines.

    Seeds paired by number (only those both lines ran); each family's CIs from its own
    ``default_rng(CI_SEED)``, so they do not depend on the other families.
    """
    out = {}
    for learner in LEARNERS:
        h = _final_blocks_by_seed([r for r in results
                                   if r["method"] == "hila" and r["learner"] == learner])
        e = _final_blocks_by_seed([r for r in results
                                   if r["method"] == "equal" and r["learner"] == learner])
        seeds = sorted(set(h) & set(e))
        if seeds:
            out[learner] = {**compare_to_equal([h[s] for s in seeds], [e[s] for s in seeds],
                                               np.random.default_rng(CI_SEED)),
                            "seeds": seeds}
    return out


def _band(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Median and the 25th / 75th percentiles over seeds (axis 0)."""
    return (np.median(values, axis=0), np.percentile(values, 25, axis=0),
            np.percentile(values, 75, axis=0))


def summarize(results: list[dict], profile: dict, out_dir: pathlib.Path) -> dict:
    """Write ``passing_success.png`` and ``passing_success.csv``; return the summary.

    The figure: the pass-success rate per block of cycles against the cycles, the median
    over seeds with the inter-quartile band, one line per method; the drill lines (6-player
    state) on the left panel, the match lines (22-player state) on the right. The CSV has
    one row per (method, block): ``method, cycles, median, q25, q75, n_seeds``. The summary
    holds each method's final rate (median over seeds of the last block, and of the last
    quarter of the blocks) and its first block's rate.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    learners = profile_learners(profile)
    by_method: dict[str, list[dict]] = {}
    for r in results:
        if r["learner"] == learners[0]:
            by_method.setdefault(r["method"], []).append(r)
    rows, summary = [], {"methods": {}, "profile": {k: profile.get(k) for k in
                                                     ("n_cycles", "block", "seeds", "learner",
                                                      "reward_rate", "n_levels")}}
    summary["profile"].update({"learner": learners[0], "learners": learners,
                               **{k: profile.get(k) for k in ("penalty_rate", "pg_alpha",
                                                               "failure_reward", "alpha")}})
    summary["profile"].update({k: profile.get(k) for k in ("match_n_cycles", "match_seeds")})
    summary["profile"]["timeout_s"] = round(0.1 * profile["decision_steps"]
                                            * profile["max_decisions"], 3)
    fig, (ax_drill, ax_match) = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    colours = {"hila": "tab:blue", "equal": "tab:orange", "bots": "tab:green",
               "hila_match": "tab:blue", "equal_match": "tab:orange"}
    labels = {"hila": "HILA (weights from H, H')", "equal": "equal weights (no H, H')",
              "bots": "bots' own passing", "hila_match": "HILA, 11 v 11 match",
              "equal_match": "equal weights, 11 v 11 match"}
    for method in METHODS:
        rs = by_method.get(method)
        if not rs:
            continue
        ax = ax_match if method in MATCH_METHODS else ax_drill
        block = rs[0]["block"]
        S = np.array([r["success"] for r in rs], dtype=np.float64)       # (seeds, blocks)
        med, lo, hi = _band(S)
        x = block * np.arange(1, S.shape[1] + 1)
        ax.plot(x, med, color=colours[method], label=labels[method])
        ax.fill_between(x, lo, hi, color=colours[method], alpha=0.2, linewidth=0)
        for i in range(S.shape[1]):
            rows.append([method, int(x[i]), med[i], lo[i], hi[i], S.shape[0]])
        tail = max(1, S.shape[1] // 4)
        acc = np.array([[np.nan if a is None else a for a in r["accuracy"]] for r in rs])
        kicked = np.array([r["kicked"] for r in rs]).sum(axis=1)
        completed = np.array([sum(r["outcomes"]["completed"]) for r in rs])
        m = {"seeds": S.shape[0],
             "first_block": float(np.median(S[:, 0])),
             "final_block": float(np.median(S[:, -1])),
             "final_quarter": float(np.median(S[:, -tail:].mean(axis=1))),
             "final_quarter_q25_q75": [float(np.percentile(S[:, -tail:].mean(axis=1), q))
                                       for q in (25, 75)],
             "accuracy": float(np.median(completed / np.maximum(kicked, 1))),
             "final_accuracy": float(np.nanmedian(acc[:, -tail:])) if np.isfinite(
                 acc[:, -tail:]).any() else None,
             "outcome_shares": {k: float(np.median([sum(r["outcomes"][k]) / (block * S.shape[1])
                                                    for r in rs]))
                                for k in ("completed", "failed", "lost", "timeout")}}
        if "weights_at_pass" in rs[0]:
            m["weights_at_pass_holder_receiver_others"] = np.median(
                np.array([r["weights_at_pass"] for r in rs]), axis=0).round(4).tolist()
        summary["methods"][method] = m
    ax_drill.set_ylabel(f"pass-success rate per {rows[0][1] if rows else ''} cycles")
    ax_drill.set_ylim(0, 1)
    ax_drill.set_title("Passing drill (4 v 2, 6-player state)", fontsize=10)
    ax_match.set_title("11 v 11 match (22-player state)", fontsize=10)
    for ax in (ax_drill, ax_match):
        ax.set_xlabel("learning cycles (pass attempts)")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="lower right", fontsize=8)
    fig.suptitle("Pass-success rate: median over seeds, band = 25-75%", fontsize=11)
    fig.tight_layout()
    atomic_savefig(fig, out_dir / "passing_success.png", dpi=120)
    plt.close(fig)
    with atomic_open(out_dir / "passing_success.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["method", "cycles", "median", "q25", "q75", "n_seeds"])
        for row in rows:
            w.writerow([row[0], row[1]] + [f"{v:.6f}" for v in row[2:5]] + [row[5]])
    summary["figure"], summary["csv"] = "passing_success.png", "passing_success.csv"
    summary["families"] = _families(results)
    if len(learners) > 1:
        _write_learners_outputs(results, summary["families"], out_dir)
        summary["learners_figure"], summary["learners_csv"] = ("passing_learners.png",
                                                               "passing_learners.csv")
    return summary


def _write_learners_outputs(results: list[dict], families: dict, out_dir: pathlib.Path) -> None:
    """``passing_learners.png``: hila and equal per learner (median, IQR band over seeds);
    ``passing_learners.csv``: one row per learner, the final-block comparison."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(families)
    fig, axes = plt.subplots(1, max(len(names), 1), figsize=(4.2 * max(len(names), 1), 3.8),
                             sharey=True, squeeze=False)
    for ax, learner in zip(axes[0], names):
        for method, colour in (("hila", "tab:blue"), ("equal", "tab:orange")):
            rs = [r for r in results if r["method"] == method and r["learner"] == learner]
            S = np.array([r["success"] for r in rs], dtype=np.float64)     # (seeds, blocks)
            med, lo, hi = _band(S)
            x = rs[0]["block"] * np.arange(1, S.shape[1] + 1)
            ax.plot(x, med, color=colour, label=f"{method} ({S.shape[0]} seeds)")
            ax.fill_between(x, lo, hi, color=colour, alpha=0.2, linewidth=0)
        f = families[learner]
        ax.set_title(f"{LEARNER_NAMES[learner]}: final block diff {f['diff']['mean']:+.3f}",
                     fontsize=10)
        ax.set_xlabel("learning cycles (pass attempts)")
        ax.set_ylim(0, 1)
        ax.legend(loc="lower right", fontsize=8)
    axes[0][0].set_ylabel("pass-success rate per block")
    fig.suptitle("HILA against equal weights: median over seeds, band = 25-75%", fontsize=11)
    fig.tight_layout()
    atomic_savefig(fig, out_dir / "passing_learners.png", dpi=120)
    plt.close(fig)
    with atomic_open(out_dir / "passing_learners.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["learner", "n_seeds", "hila", "hila_lo", "hila_hi", "equal", "equal_lo",
                    "equal_hi", "diff", "diff_lo", "diff_hi", "verdict"])
        for learner, f in families.items():
            w.writerow([learner, f["n_seeds"]] + [
                f"{v:.6f}" for k in ("hila", "equal", "diff")
                for v in (f[k]["mean"], *f[k]["ci"])] + [f["verdict"]])


def _fmt(x: Any) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3f}"


def report_section(summary: dict) -> str:
    """Markdown: the paper's (qualitative) passing claim beside our numbers."""
    ms = summary.get("methods", {})
    lines = ["## Passing (section 4.1)", "",
             ("The paper reports no passing numbers. Its claims: with R = 1.0 for a successful "
              "pass, \"the weights connected to the controlling-ball player and the receiving "
              "teammate are relatively larger ... they two are the major learners\", and "
              "(section 3.2) that the weighting lets agents \"learn with different emphasis\"."),
             "",
             ("| line | first block | last block | last quarter (median, IQR) | pass accuracy "
              "| mean W at a completed pass (holder, receiver, others) |"),
             "| --- | --- | --- | --- | --- | --- |"]
    for method in METHODS:
        m = ms.get(method)
        if m is None:
            continue
        iqr = m["final_quarter_q25_q75"]
        w = m.get("weights_at_pass_holder_receiver_others")
        lines.append(f"| {method} | {_fmt(m['first_block'])} | {_fmt(m['final_block'])} | "
                     f"{_fmt(m['final_quarter'])} ({_fmt(iqr[0])}-{_fmt(iqr[1])}) | "
                     f"{_fmt(m['accuracy'])} | "
                     f"{', '.join(f'{v:.3f}' for v in w) if w else '-'} |")
    p = summary.get("profile", {})
    lines += ["", (f"Pass-success rate = completed passes / cycles (one cycle = one pass "
                   f"attempt: from a holder on the ball to the pass decided, the ball lost, or "
                   f"{p.get('timeout_s')} s without a pass); {p.get('n_cycles')} cycles per "
                   f"run, blocks of {p.get('block')}, {p.get('seeds')} seeds, learner "
                   f"{p.get('learner')} (rate {p.get('reward_rate')}, {p.get('n_levels')} fuzzy "
                   f"levels). Pass accuracy = completed / played passes (it leaves out the "
                   f"cycles without a pass; the bots pass only when pressed). Figure "
                   f"`{summary.get('figure')}`, data `{summary.get('csv')}`.")]
    if len(p.get("learners") or ()) > 1:
        lines[-1] += (f" This table holds the first learner's lines only; the learners "
                      f"{', '.join(p['learners'])} are compared below (figure "
                      f"`{summary.get('learners_figure')}`, data "
                      f"`{summary.get('learners_csv')}`).")
    if any(m in ms for m in MATCH_METHODS):
        lines += ["", (f"The lines `hila_match` and `equal_match` use the 22-player state: the "
                       f"same learners inside the full 11 v 11 match, E(t) = the positions and "
                       f"velocities of the 22 players and the ball (92 values). The agents of a "
                       f"cycle are team 0's outfield player on the ball and his 3 nearest "
                       f"outfield teammates; the bots play everyone else (team 1, team 0's "
                       f"other players); {p.get('match_n_cycles')} cycles per run, "
                       f"{p.get('match_seeds')} seeds. The other lines use the 4 v 2 drill "
                       f"(6-player state).")]
    for a, b in (("hila", "equal"), ("hila_match", "equal_match")):
        h, e = ms.get(a), ms.get(b)
        if h and e:
            diff = h["final_quarter"] - e["final_quarter"]
            where = "in the match" if a in MATCH_METHODS else "in the drill"
            lines += ["", f"HILA minus equal weights {where}, last quarter: {diff:+.3f}."]
    for a, b in (("hila", "equal"), ("hila_match", "equal_match")):
        h = ms.get(a)
        w = h.get("weights_at_pass_holder_receiver_others") if h else None
        if w and ms.get(b):
            holds = w[0] > w[2] and w[1] > w[2]
            where = "in the match" if a in MATCH_METHODS else "in the drill"
            lines += ["", (f"Weights claim {where}: at completed passes the holder's mean W is "
                           f"{w[0]:.3f} and the receiver's {w[1]:.3f} against {w[2]:.3f} for "
                           f"each other agent ({'holds' if holds else 'does not hold'} "
                           f"on average; equal weights would be 0.250).")]
    lines += _families_section(summary)
    return "\n".join(lines) + "\n"


def _ci(c: dict, signed: bool = False) -> str:
    f = "{:+.3f}" if signed else "{:.3f}"
    return f"{f.format(c['mean'])} ({f.format(c['ci'][0])} to {f.format(c['ci'][1])})"


def _families_section(summary: dict) -> list[str]:
    """The table of :func:`compare_to_equal` per learner (none without a hila/equal pair)."""
    fams = summary.get("families") or {}
    if not fams:
        return []
    p = summary.get("profile", {})
    lines = ["", "### HILA against equal weights, per learner (drill, final block)", "",
             ("| learner | seeds | HILA | equal weights | HILA - equal | verdict |"),
             "| --- | ---: | --- | --- | --- | --- |"]
    for learner, f in fams.items():
        lines.append(f"| {LEARNER_NAMES.get(learner, learner)} (`{learner}`) | {f['n_seeds']} | "
                     f"{_ci(f['hila'])} | {_ci(f['equal'])} | {_ci(f['diff'], True)} | "
                     f"{f['verdict']} |")
    lines += ["", (f"Pass-success rate of each run's final block ({p.get('block')} cycles, "
                   f"ending at cycle {p.get('n_cycles')}), mean over seeds with a 95% "
                   f"percentile bootstrap CI ({CI_RESAMPLES} resamples of the seeds, "
                   f"`default_rng({CI_SEED})`; only the seeds are resampled, not the cycles "
                   f"inside a block). HILA - equal is paired by seed (the two runs of a seed "
                   f"start from the same generator state). Verdict: HILA (equal) better when "
                   f"the CI of the difference lies above (below) 0, else cannot be told "
                   f"apart. R = 1 for a completed pass, {p.get('failure_reward')} for a cycle "
                   f"ending without one; r_i = W_i R. "
                   + "; ".join(rule for name, rule in (
                       ("automaton", f"L_R-I: reward step {p.get('reward_rate')} * r_i, no "
                                     f"penalty step"),
                       ("automaton_lrp", f"L_R-P: reward step {p.get('reward_rate')} * r_i, "
                                         f"penalty step {p.get('penalty_rate')} * |r_i|"),
                       ("softmax_pg", f"softmax PG: REINFORCE, step {p.get('pg_alpha')} * "
                                      f"r_i, no baseline"),
                       ("q", f"Q-learning: alpha {p.get('alpha')}, one Dyna backup"))
                       if name in fams)
                   + ".")]
    return lines
