"""The drills under other episode rules: how often each team scores and concedes.

The coordination paper ends an episode on a goal or at the time limit; GRF's
academy drills also end it on a change of possession. In soccer2d's drills a
lost ball usually comes back as a goal against, so the rule decides most of
a weak team's return. :func:`rules_table` puts, for each drill, the random
team, the bots and the tabular learners (``sensitivity`` runs of the profile)
under the paper's rules and each other rule run (GRF's academy rule, and the
same with softer tackles and catches) side by side, with the share of
episodes won (+1) and lost (-1); :func:`render_rules` is its markdown.
Nothing here runs a simulation.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from paper_repro.coordination_trial import RULES, rules_of

__all__ = ["rules_table", "render_rules"]

_WHAT = {"random": "uniformly random actions", "bots": "soccer2d bots on the attackers"}
_RULES_TEXT = {"paper": "the paper's (goal, out or time limit)",
               "academy": "GRF's academy rule on top (a change of possession ends the episode)",
               "academy_soft": ("the academy rule with softer contests for both teams (tackle "
                                "0.05, sliding tackle 0.15, keeper's catch 0.3 per step, against "
                                "0.2 / 0.6 / 0.8)")}


def rules_table(pairs: Iterable[tuple[dict, dict]], modes: Iterable[str]) -> list[dict]:
    """One row per (drill, team, rules), for the teams that ran under the paper's rules and another.

    Parameters
    ----------
    pairs : iterable of (config, record)
        Every run of the profile (any rules).
    modes : iterable of str
        The training modes compared (e.g. ``["concurrent"]``); baselines always are.

    Returns
    -------
    list of dict
        ``drill``, ``team`` (``random``, ``bots`` or ``<learner> <mode>``), ``rules``,
        ``seeds``, ``episodes`` (pooled over seeds), ``mean``, ``won`` and ``lost``
        (shares of episodes with return +1 and -1), in first-seen order of (drill, team),
        then in the order of :data:`~paper_repro.coordination_trial.RULES`.
    """
    modes = set(modes)
    pooled: dict[tuple, list[list[float]]] = {}
    for config, record in pairs:
        mode = config.get("mode")
        if mode != "baseline" and mode not in modes:
            continue
        team = config["learner"] if mode == "baseline" else f"{config['learner']} {mode}"
        if mode != "baseline" and config.get("obs") != "tabular":
            continue
        pooled.setdefault((config["drill"], team, rules_of(config)), []).append(record["eval_returns"])
    rows = []
    for drill, team in dict.fromkeys((d, t) for d, t, _ in pooled):
        ran = [r for r in RULES if (drill, team, r) in pooled]
        if "paper" not in ran or len(ran) < 2:
            continue
        for rules in ran:
            seeds = pooled[(drill, team, rules)]
            r = np.concatenate([np.asarray(x, dtype=float) for x in seeds])
            rows.append({"drill": drill, "team": team, "rules": rules, "seeds": len(seeds),
                         "episodes": int(r.size), "mean": float(r.mean()),
                         "won": float(np.mean(r > 0.5)), "lost": float(np.mean(r < -0.5))})
    return rows


def render_rules(rows: list[dict]) -> str:
    """Markdown of :func:`rules_table` (empty string when no team ran under both rules)."""
    if not rows:
        return ""
    lines = ["", "### The drills under other episode rules (sensitivity)", "",
             ("Same drills, learners and evaluation episodes, with the episode rules changed for "
              "training and evaluation alike: " + "; ".join(f"`{k}`: {_RULES_TEXT[k]}" for k in
                                                            dict.fromkeys(x["rules"] for x in rows))
              + ". Won / lost: the share of evaluation episodes (pooled over seeds) with a goal for / "
              "against."), "",
             "| drill | team | rules | seeds | episodes | mean | won | lost |",
             "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |"]
    for x in rows:
        team = _WHAT.get(x["team"], x["team"])
        lines.append(f"| {x['drill']} | {team} | {x['rules']} | {x['seeds']} | {x['episodes']} | "
                     f"{x['mean']:.3f} | {x['won']:.3f} | {x['lost']:.3f} |")
    lines.append("")
    return "\n".join(lines)
