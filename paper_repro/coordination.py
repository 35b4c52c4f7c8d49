"""The coordination paper's drills: four control modes, tabular (and PPO) learners, curves and tables.

    python -m paper_repro coordination [--quick | --profile full]

Paper ("Coordination between Deep RL Agents for Virtual Football", Methodology, Results,
Appendix): 1, 2 or 3 attackers against a centre-back and a keeper; the attackers are N
agents trained concurrently, N agents trained alone beside bots and evaluated together,
or one centralized agent over the joint action; PPO2 on the minimap. Its conclusions:
concurrent agents are the most stable, the centralized agent is slow to stabilize, the
independently trained agents vary most when evaluated together.

One run = (drill, mode, learner, obs, seed) -> a record (:mod:`paper_repro.coordination_trial`):
the training curve, the 200-episode evaluation of the team together, the throughput.
Baseline runs evaluate a uniformly random team and soccer2d's bots on the same episodes.
:func:`summarize` writes the figures and CSVs and tests the conclusions
(:mod:`paper_repro.coordination_report`, :mod:`paper_repro.coordination_metrics`).

Profiles (``PROFILES``):

``seeds``
    Seeds per (drill, mode, learner): ``0 .. seeds - 1``.
``drills``, ``modes``
    The academy drills and :data:`hila.coordination.MODES` run.
``drill_modes``
    Per-drill override of ``modes``: with one attacker every mode is the same single agent
    on its own state (the paper: "all of these reduce to a single agent"), so academy_1_vs_1
    runs ``concurrent`` only (``tests/test_coordination_repro.py`` checks the modes agree).
``learners``
    Tabular learners (``"q"``, ``"sarsa"``) on the ``tabular`` observation.
``timesteps``
    Training timesteps per drill (per agent for ``independent_with_bots``).
``n_envs``
    Envs stepped side by side.
``alpha``, ``gamma``, ``initial_value``
    Tabular step size, discount (the paper's 0.993) and initial Q (-1: an untried action
    is not preferred to a tried one, as the drills' returns are mostly -1 early on).
``epsilon_start``, ``epsilon_end``, ``epsilon_fraction``
    Epsilon falls linearly from start to end over that fraction of the batched steps.
``rewards``
    Training reward of the tabular runs (``"scoring,checkpoints"``: GRF's checkpoint
    reward, the paper's "gains reward as it advances the ball").
``curve_points``, ``smooth``, ``tail``, ``tol``, ``threshold``
    Curve windows; the metrics' smoothing (curve points), last-window fraction,
    stabilization tolerance and the 0.5 threshold (:mod:`paper_repro.coordination_metrics`).
``eval_episodes``, ``eval_seed``
    The evaluation (200 episodes, env seeds ``eval_seed + e``).
``partial``
    Also evaluate the 3v1 independent agents in the paper's pairs (Tables 3, 4).
``baseline_seeds``
    Seeds of the random-team baseline (the bots baseline is deterministic: one run).
``sensitivity``
    ``None``, or ``{"rules": [...], "modes": [...]}``: the tabular runs of those modes and
    the baselines again under each of those episode rules
    (:data:`paper_repro.coordination_trial.RULES`: ``"academy"``, GRF's academy rule, a
    change of possession also ends the episode; ``"academy_soft"``, the same with softer
    tackles and catches), same drills, seeds and budgets, compared in one table
    (:mod:`paper_repro.coordination_rules`); the rest of the report uses the paper's rules.
``layered``
    ``None``, or a list of sets of the layered option team's runs
    (:mod:`hila.coordination.options`, this library's addition;
    :mod:`paper_repro.coordination_layered`), each with ``world`` (``"classic"``, soccer2d's
    default drills, or ``"grf"``, the GRF-modelled ones:
    :data:`paper_repro.coordination_trial.WORLDS`), ``drills``, ``seeds``
    and :func:`~hila.coordination.options.train_option_team`'s ``rounds``, ``frames``
    (per round), ``n_envs``, ``decision_steps``, ``explore``, ``z``, ``min_count``, and
    ``eval_episodes``, on which the team and the bots are both evaluated.
``ppo``
    ``None``, or the PPO runs (``full`` and ``paper``): ``drills``, ``modes``, ``obs``,
    ``timesteps`` (per drill), ``n_envs``, ``seeds``, ``curve_points``, ``ppo_kwargs``
    (passed to :func:`hila.coordination.ppo.train_ppo`; ``{}`` = its defaults, the
    paper's Table 1 and GRF's ``run_ppo2.py`` for the rest); optionally ``world``
    (:data:`paper_repro.coordination_trial.WORLDS`, default ``"classic"``), ``frame_skip``
    (default 1) and ``deviations`` (the report's list of what differs from the paper).
``world``
    Optional: the world of the baseline runs (default ``"classic"``).

The ``paper`` profile (``--profile paper``) is PPO at the paper's budgets and nothing
else but the baselines: 1 v 1 250k timesteps, 2 v 1 2M, 3 v 1 250k (:data:`PAPER_BUDGETS`;
the paper's Figure 2 caption gives 200k for 1 v 1, the issue asks 250k, which covers it),
5 seeds, every mode (1 v 1: one, see ``drill_modes``), ``simple`` observation, 200
evaluation episodes per trained team, the 3 v 1 independent agents also in the paper's
pairs (Tables 3, 4). It trains with the throughput setup of
:mod:`hila.coordination.ppo_config` (:data:`~hila.coordination.ppo_config.FAST_NUM_ENVS`
envs, :data:`~hila.coordination.ppo_config.FAST_PPO`), which keeps Table 1's constants.
Wall time on 2 cores: ``benchmarks/ppo_throughput.py`` estimates it
(``paper_profile_estimate``) from the measured training rates.

The ``scoring`` profile (``--profile scoring``) is ``paper``'s PPO with the deviations of
:data:`SCORING_DEVIATIONS` (frame skip 4, learning rate 3e-4, 8 minibatches, 2M frames on
every drill) on the GRF-modelled drills, baselines included; its report adds the floor table
(:mod:`paper_repro.coordination_floor`).
"""

from __future__ import annotations

from pathlib import Path

from hila.coordination import MODES
from hila.coordination.ppo_config import FAST_NUM_ENVS, FAST_PPO
from paper_repro.coordination_floor import render_floor, summarize_floor
from paper_repro.coordination_layered import render_layered, summarize_layered
from paper_repro.coordination_report import (
    plot_curves,
    render_section,
    summarize_groups,
    verdicts,
    write_csvs,
)
from paper_repro.coordination_rules import render_rules, rules_table
from paper_repro.coordination_trial import DRILLS, LAYERED, OPTION_LEARNER, rules_of, run_trial
from paper_repro.record_schema import DictOf, Integer, ListOf, Nullable, Real, Schema, Text, per
from paper_repro.runner import Run

NAME = "coordination"

_TABULAR = {"learners": ["q"], "alpha": 0.3, "gamma": 0.993, "initial_value": -1.0,
            "epsilon_start": 0.5, "epsilon_end": 0.01, "epsilon_fraction": 0.6,
            "rewards": "scoring,checkpoints", "eval_episodes": 200, "eval_seed": 1_000_000,
            "smooth": 3, "tail": 0.2, "tol": 0.1, "threshold": 0.5, "partial": True,
            "drills": list(DRILLS), "modes": list(MODES), "drill_modes": {"academy_1_vs_1": ["concurrent"]}}
#: The layered option team (``layered``): 2 rounds of 3M frames from the bots, evaluated with
#: the bots on 1000 episodes; on the GRF-modelled 3 v 1, 4 rounds of 2M (its bots score
#: less, so the first improvements are rarer and later rounds build on them).
_LAYERED = {"world": "classic", "drills": list(DRILLS), "seeds": 10, "rounds": 2, "frames": 3_000_000,
            "n_envs": 512, "decision_steps": 8, "explore": 0.2, "z": 3.0, "min_count": 50,
            "eval_episodes": 1000}
_LAYERED_GRF = {**_LAYERED, "world": "grf", "drills": ["academy_3_vs_1"], "rounds": 4, "frames": 2_000_000}
PROFILES: dict[str, dict] = {
    "quick": {**_TABULAR, "seeds": 2, "baseline_seeds": 2, "n_envs": 32, "curve_points": 10,
              "timesteps": {"academy_1_vs_1": 100_000, "academy_2_vs_1": 60_000,
                            "academy_3_vs_1": 30_000}, "ppo": None, "sensitivity": None,
              "layered": [{**_LAYERED, "drills": ["academy_3_vs_1"], "seeds": 2, "rounds": 1,
                           "frames": 500_000, "n_envs": 256, "eval_episodes": 200}]},
    "default": {**_TABULAR, "seeds": 5, "baseline_seeds": 5, "n_envs": 64, "curve_points": 40,
                "timesteps": {"academy_1_vs_1": 400_000, "academy_2_vs_1": 300_000,
                              "academy_3_vs_1": 150_000}, "ppo": None,
                "sensitivity": {"rules": ["academy"], "modes": ["concurrent"]}, "layered": [dict(_LAYERED), dict(_LAYERED_GRF)]},
}
PROFILES["full"] = {**PROFILES["default"],
                    "sensitivity": {"rules": ["academy", "academy_soft"], "modes": ["concurrent"]},
                    "ppo": {"drills": list(DRILLS), "modes": list(MODES), "obs": ["simple"], "seeds": 5,
                            "n_envs": 8, "curve_points": 20, "ppo_kwargs": {},
                            "timesteps": {"academy_1_vs_1": 80_000, "academy_2_vs_1": 60_000,
                                          "academy_3_vs_1": 60_000}}}

#: The paper's training budgets (``--profile paper``), timesteps per drill (per agent for
#: ``independent_with_bots``, as in the paper's single-player figures).
PAPER_BUDGETS = {"academy_1_vs_1": 250_000, "academy_2_vs_1": 2_000_000, "academy_3_vs_1": 250_000}
PROFILES["paper"] = {**PROFILES["default"], "learners": [], "curve_points": 50, "sensitivity": None,
                     "layered": None,
                     "timesteps": dict(PAPER_BUDGETS),
                     "ppo": {"drills": list(DRILLS), "modes": list(MODES), "obs": ["simple"], "seeds": 5,
                             "n_envs": FAST_NUM_ENVS, "curve_points": 50, "ppo_kwargs": dict(FAST_PPO),
                             "timesteps": dict(PAPER_BUDGETS)}}

#: PPO keywords of ``--profile scoring``: the throughput setup, but four times the gradient
#: steps (8 minibatches), SB3's default step size, and the paper's discount per frame
#: (0.993) turned into one per decision of 4 frames.
SCORING_FRAME_SKIP = 4
SCORING_PPO = {**FAST_PPO, "n_minibatches": 8, "learning_rate": 3e-4, "gamma": 0.993 ** SCORING_FRAME_SKIP}
#: What ``--profile scoring`` changes from the paper's setup, as the report lists it.
SCORING_DEVIATIONS = [
    f"frame skip {SCORING_FRAME_SKIP}: a decision holds for {SCORING_FRAME_SKIP} env frames "
    "(`make_sb3_vec(frame_skip=4)`); the paper's agents decide every frame",
    "discount 0.993 per frame, i.e. 0.993^4 = 0.9723 per decision (Table 1: 0.993 per decision)",
    "learning rate 3e-4, SB3's default (Table 1: 8e-5)",
    "128 envs, 32 steps per env per rollout, 8 minibatches of 512 decisions, 4 epochs "
    "(GRF's run_ppo2.py: 8 envs, 128 steps, 8 minibatches of 128)",
    "2M env frames on every drill (the paper: 250k on 1 v 1 and 3 v 1, 2M on 2 v 1), per agent for "
    "`independent_with_bots`",
    "the GRF-modelled world (`calibrated=True` with `GRF_PHYSICS`) for the learners and both baselines",
    "observation `simple` (the paper: the minimap), reward scoring plus GRF's checkpoints, as in "
    "every PPO profile",
]
PROFILES["scoring"] = {**PROFILES["paper"], "world": "grf", "curve_points": 20,
                       "timesteps": {d: 2_000_000 for d in DRILLS},
                       "ppo": {"drills": list(DRILLS), "modes": list(MODES), "obs": ["simple"], "seeds": 5,
                               "n_envs": FAST_NUM_ENVS, "curve_points": 20, "ppo_kwargs": dict(SCORING_PPO),
                               "timesteps": {d: 2_000_000 for d in DRILLS}, "world": "grf",
                               "frame_skip": SCORING_FRAME_SKIP, "deviations": list(SCORING_DEVIATIONS)}}

_TABULAR_KEYS = ("alpha", "gamma", "initial_value", "epsilon_start", "epsilon_end", "epsilon_fraction",
                 "rewards", "n_envs", "curve_points", "eval_episodes", "eval_seed", "partial")


def runs(profile: dict) -> list[Run]:
    """Tabular runs (learner, drill, mode, seed), the baselines, the PPO runs if any, then the
    sensitivity runs if any."""
    out = _tabular_runs(profile, profile["modes"], {})
    out += _layered_runs(profile)
    ppo = profile.get("ppo")
    if ppo:
        for obs in ppo["obs"]:
            for drill in ppo["drills"]:
                for mode in profile.get("drill_modes", {}).get(drill, ppo["modes"]):
                    config = {"drill": drill, "mode": mode, "learner": "ppo", "obs": obs,
                              "timesteps": int(ppo["timesteps"][drill]), "n_envs": ppo["n_envs"],
                              "curve_points": ppo["curve_points"], "eval_episodes": profile["eval_episodes"],
                              "ppo_kwargs": ppo["ppo_kwargs"], "partial": profile["partial"],
                              **_non_default(ppo, world="classic", frame_skip=1)}
                    out += [Run(NAME, config, s) for s in range(int(ppo["seeds"]))]
    sens = profile.get("sensitivity")
    if sens:
        if isinstance(sens.get("rules"), str) or not isinstance(sens.get("rules"), (list, tuple)):
            raise TypeError(f"profile['sensitivity']['rules'] must be a list of rule names, "
                            f"got {sens.get('rules')!r}")
        for rules in sens["rules"]:
            out += _tabular_runs(profile, sens["modes"], {"rules": rules})
    return out


_LAYERED_KEYS = ("world", "rounds", "frames", "n_envs", "decision_steps", "explore", "z", "min_count",
                 "eval_episodes")


def _non_default(d: dict, **defaults) -> dict:
    """The keys of ``defaults`` that ``d`` sets to something else (run configs name only those,
    so the records of runs without them stay what they were)."""
    return {k: d[k] for k, v in defaults.items() if d.get(k, v) != v}


def _layered_runs(profile: dict) -> list[Run]:
    """The option team's runs (profile key ``layered``: a list of run sets)."""
    sets = profile.get("layered") or []
    if isinstance(sets, dict):
        raise TypeError("profile['layered'] must be a list of run sets (dicts), got one dict")
    out = []
    for lay in sets:
        base = {k: lay[k] for k in _LAYERED_KEYS}
        out += [Run(NAME, {**base, "drill": d, "mode": LAYERED, "learner": OPTION_LEARNER, "obs": "tabular",
                           "eval_seed": profile["eval_seed"]}, s)
                for d in lay["drills"] for s in range(int(lay["seeds"]))]
    return out


def _tabular_runs(profile: dict, modes: list[str], extra: dict) -> list[Run]:
    """The tabular runs of ``modes`` and the baselines, their configs updated with ``extra``."""
    out = []
    base = {k: profile[k] for k in _TABULAR_KEYS}
    for learner in profile["learners"]:
        for drill in profile["drills"]:
            for mode in profile.get("drill_modes", {}).get(drill, modes):
                if mode not in modes:
                    continue
                config = {**base, "drill": drill, "mode": mode, "learner": learner, "obs": "tabular",
                          "timesteps": int(profile["timesteps"][drill]), **extra}
                out += [Run(NAME, config, s) for s in range(int(profile["seeds"]))]
    ev = {"eval_episodes": profile["eval_episodes"], "eval_seed": profile["eval_seed"], "mode": "baseline",
          "obs": "tabular", **_non_default(profile, world="classic"), **extra}
    for drill in profile["drills"]:
        out += [Run(NAME, {**ev, "drill": drill, "learner": "random"}, s)
                for s in range(int(profile["baseline_seeds"]))]
        out.append(Run(NAME, {**ev, "drill": drill, "learner": "bots"}, 0))
    return out


def _curves_match(result: dict, config: dict) -> str | None:
    """One curve value per curve time, for the team and for each player."""
    n = len(result["curve_t"])
    if len(result["curve_reward"]) != n:
        return f"curve_reward has {len(result['curve_reward'])} values for {n} curve times"
    for p, c in result["player_curves"].items():
        if len(c) != n:
            return f"player_curves[{p!r}] has {len(c)} values for {n} curve times"
    return None


#: A scoring return: +1 / -1 for a goal for / against, 0 without; an episode ends at a goal.
_RETURN = Real(-1, 1)
_EPISODES = ListOf(_RETURN, length=per("eval_episodes"))
#: What :func:`run_one` returns and :func:`summarize` reads (checked by the runner on reuse).
RESULT_SCHEMA = Schema(
    {"curve_t": ListOf(Integer(0)), "curve_reward": ListOf(Nullable(_RETURN)),
     "player_curves": DictOf(ListOf(Nullable(_RETURN))), "eval_returns": _EPISODES,
     "timesteps": Integer(0), "train_seconds": Real(0), "timesteps_per_s": Real(0),
     "obs": Text(lambda c: [c["obs"]]), "learner": Text(lambda c: [c["learner"]]),
     "partial_evals": DictOf(_EPISODES)},
    optional=("partial_evals",), checks=(_curves_match,))


def run_one(config: dict, seed: int) -> dict:
    """One run's record (:func:`paper_repro.coordination_trial.run_trial`)."""
    return run_trial(config, seed)


def summarize(results: list[dict], profile: dict, out_dir: Path) -> dict:
    """Write the curves figure(s) and three CSVs to ``out_dir``; return the summary.

    ``results`` are in the order of ``runs(profile)``.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    configs = [r.config for r in runs(profile)]
    if len(configs) != len(results):
        raise ValueError(f"summarize got {len(results)} results for {len(configs)} runs of this profile")
    pairs = list(zip(configs, results))
    main = [(c, r) for c, r in pairs if rules_of(c) == "paper" and c.get("learner") != OPTION_LEARNER]
    groups, baselines = summarize_groups(main, k=int(profile["smooth"]),
                                         threshold=float(profile["threshold"]),
                                         fraction=float(profile["tail"]), tol=float(profile["tol"]))
    csvs = write_csvs(groups, baselines, out_dir)
    figures = plot_curves(groups, baselines, out_dir, float(profile["threshold"]))
    layered = summarize_layered(pairs, out_dir)
    if layered:
        csvs = [*csvs, "coordination_layered.csv"]
    floor = summarize_floor(main, out_dir)
    if floor:
        csvs = [*csvs, "coordination_floor.csv"]
    deviations = list((profile.get("ppo") or {}).get("deviations", []))
    return {"layered": layered, "floor": floor, "deviations": deviations, "drills": profile["drills"],
            "modes": profile["modes"], "groups": groups,
            "baselines": baselines, "verdicts": verdicts(groups), "figures": figures, "csv": csvs,
            "rules": rules_table(pairs, (profile.get("sensitivity") or {}).get("modes", [])),
            "definitions": {k: profile[k] for k in ("smooth", "tail", "tol", "threshold", "curve_points",
                                                    "eval_episodes", "rewards")}}


def report_section(summary: dict) -> str:
    """Markdown: the paper's numbers beside ours, the verdicts on its conclusions, the rules table."""
    return (render_section(summary) + render_floor(summary.get("floor", []), summary.get("deviations", []))
            + render_layered(summary.get("layered", [])) + render_rules(summary.get("rules", [])))
