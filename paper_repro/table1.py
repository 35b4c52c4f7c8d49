"""Table 1 of the HILA paper (section 4.2): team A (no group learning) v team B (HILA).

"we use simulator team A without the new algorithm to play against simulator
team B adopted HILA. The scores of the 10 games randomly selected are shown in
Table 1": A:B = 3:11, 4:12, 5:13, 4:12, 3:14, 3:12, 2:14, 3:13, 4:13, 3:15.

Here team A is soccer2d's bots, team B the bots plus HILA's group learning
(:mod:`paper_repro.table1_team`: learned passing with negotiation, the keeper's
strategy automaton, H and H').  One run = one variant x one seed: team B
trains for ``train_batches`` batches of ``train_games`` matches (sides
alternating), then its policy is frozen and ``eval_games`` matches are played
(half with B on each side; game ``2j`` has B on the right, ``2j + 1`` on the
left).  The evaluation env seeds depend on the run seed only, so all variants
play the same evaluation games (paired).  The 10-game row is games 1-10 of the
first seed's ``hila`` run, in order (not picked by their result).

Config (JSON, one per run): ``variant`` (:data:`~paper_repro.table1_team.VARIANTS`),
``length_steps`` (3000 = 5 min of play), ``train_batches``, ``train_games``,
``eval_games`` (even), ``params`` (:class:`~paper_repro.table1_team.TeamParams` fields).
"""

from __future__ import annotations

import csv
import dataclasses
import pathlib

import numpy as np

from paper_repro.record_schema import (
    DictOf,
    Fields,
    Integer,
    ListOf,
    Nullable,
    Real,
    Schema,
    Text,
    per,
)
from paper_repro.table1_match import STATS, play_batch
from paper_repro.table1_stats import (
    PAPER_ROW,
    bootstrap_ci,
    describe_games,
    nested_bootstrap_ci,
    paper_stats,
    seed_verdict,
    ten_game_table,
)
from paper_repro.table1_team import (
    ACTION_NAMES,
    N_LEVELS,
    N_ZONES,
    VARIANTS,
    ZONE_EDGES,
    TeamKnowledge,
    TeamParams,
    check_variant,
)
from soccer2d.atomic import atomic_open, atomic_savefig, atomic_write

NAME = "table1"
ABLATIONS = {"hila": "B: HILA (all group behaviours)",
             "no_H_prime": "B without H'",
             "uniform_W": "B with uniform W",
             "no_negotiation": "B without negotiation",
             "no_layers": "B without layered skills",
             "bots": "control: B = the bots (no learning)"}

PROFILES: dict[str, dict] = {
    # Shorter matches (1000 steps = 100 s of play), 20 games per variant: a smoke run.
    "quick": {"name": "quick", "variants": list(VARIANTS), "seeds": [0], "length_steps": 1000,
              "train_batches": 2, "train_games": 16, "eval_games": 20,
              "params": dataclasses.asdict(TeamParams())},
    # Full 5-minute matches; 3 training replicates x 40 games = 120 evaluation games a variant.
    "default": {"name": "default", "variants": list(VARIANTS), "seeds": [0, 1, 2], "length_steps": 3000,
                "train_batches": 3, "train_games": 32, "eval_games": 40,
                "params": dataclasses.asdict(TeamParams())},
}
#: The verdicts over training seeds (issue 12): the default runs with 10 training seeds, so
#: each variant's margin and each ablation's difference from HILA get a CI over seeds
#: (``python -m paper_repro table1 --profile seeds``; 400 evaluation games a variant).
PROFILES["seeds"] = {**PROFILES["default"], "name": "seeds", "seeds": list(range(10))}
#: Fewer training seeds than this give CIs but no verdicts.
MIN_VERDICT_SEEDS = 10


def runs(profile: dict) -> list:
    """The (variant x seed) runs of a profile."""
    from paper_repro.runner import Run
    keys = ("length_steps", "train_batches", "train_games", "eval_games", "params")
    return [Run(NAME, {"variant": v, **{k: profile[k] for k in keys}}, int(s))
            for s in profile["seeds"] for v in profile["variants"]]


def _check_config(config: dict) -> None:
    check_variant(config["variant"])
    for k in ("length_steps", "train_batches", "train_games", "eval_games"):
        v = config[k]
        if isinstance(v, bool) or not isinstance(v, int) or v < (0 if k == "train_batches" else 1):
            raise ValueError(f"config[{k!r}] must be a positive integer, got {v!r}")
    if config["eval_games"] % 2:
        raise ValueError(f"eval_games must be even (half on each side), got {config['eval_games']}")


def run_one(config: dict, seed: int) -> dict:
    """Train team B (``variant``), freeze it, play the evaluation games.

    Returns
    -------
    dict (JSON-able): ``games`` (list of per-game dicts: game, side, score_A,
    score_B, the stats of :data:`~paper_repro.table1_match.STATS` per side),
    ``decisions`` (B's chosen actions in evaluation, summed), ``negotiated``,
    ``refused``, ``keeper_probs``, ``H_mean``, ``train_mean_B``, ``train_mean_A``.
    """
    _check_config(config)
    params = TeamParams(**config["params"])
    rng = np.random.default_rng(seed)
    eval_seeds = rng.integers(0, 2**31 - 2**20, size=2)         # the same for every variant
    train_seeds = rng.integers(0, 2**31 - 2**20, size=config["train_batches"])
    knowledge = TeamKnowledge(config["variant"], params, rng.spawn(1)[0])
    L, half = config["length_steps"], config["eval_games"] // 2
    tr_A, tr_B = [], []
    for i, s in enumerate(train_seeds):
        if config["variant"] == "bots":
            break
        r = play_batch(knowledge, config["train_games"], int(s), i % 2, L, learn=True)
        tr_A.append(r["score_A"].mean()), tr_B.append(r["score_B"].mean())
    by_side = {side: play_batch(knowledge, half, int(eval_seeds[k]), side, L, learn=False)
               for k, side in enumerate((1, 0))}
    games = []
    for j in range(half):
        for side in (1, 0):
            r = by_side[side]
            g = {"game": len(games), "side": side, "score_A": int(r["score_A"][j]),
                 "score_B": int(r["score_B"][j])}
            for st in STATS:
                g[f"{st}_A"], g[f"{st}_B"] = int(r[f"{st}_A"][j]), int(r[f"{st}_B"][j])
            games.append(g)
    dec = sum(by_side[s]["decisions"].sum(axis=0) for s in (0, 1))
    # The frozen policy: per (zone, level) the share of training decisions whose state's
    # greedy action is each action (visit-weighted over the 11 agents and "pressed").
    Q = knowledge.Q.reshape(-1, N_ZONES, 2, N_LEVELS, len(ACTION_NAMES))
    V = knowledge.visits.reshape(Q.shape)
    ok = V >= params.min_visits
    ok[..., 0] = True
    greedy = np.where(ok, Q, -np.inf).argmax(axis=-1)
    w = V.sum(axis=-1)
    policy = [[[float((w[:, z, :, lv] * (greedy[:, z, :, lv] == a)).sum()
                      / max(w[:, z, :, lv].sum(), 1)) for a in range(len(ACTION_NAMES))]
               for lv in range(N_LEVELS)] for z in range(N_ZONES)]
    return {"variant": config["variant"], "seed": int(seed), "games": games,
            "decisions": {n: int(d) for n, d in zip(ACTION_NAMES, dec)},
            "negotiated": int(sum(by_side[s]["negotiated"].sum() for s in (0, 1))),
            "refused": int(sum(by_side[s]["refused"].sum() for s in (0, 1))),
            "keeper_probs": [float(p) for p in knowledge.keeper.probs[0]],
            "policy": policy,
            "level_visits": [int(x) for x in w.sum(axis=(0, 1, 2))],
            "H_mean": float(knowledge.H.mean()), "H_max": float(knowledge.H.max()),
            "train_mean_A": float(np.mean(tr_A)) if tr_A else None,
            "train_mean_B": float(np.mean(tr_B)) if tr_B else None}


def _games_in_order(result: dict, config: dict) -> str | None:
    """Games are numbered in play order (the pairing with the control uses the number);
    refused negotiations are some of the negotiations."""
    for j, g in enumerate(result["games"]):
        if g["game"] != j:
            return f"games[{j}].game = {g['game']!r}, expected {j}"
    if result["refused"] > result["negotiated"]:
        return (f"refused = {result['refused']} exceeds negotiated = "
                f"{result['negotiated']}")
    return None


_GAME = Fields({"game": Integer(0), "side": Integer(0, 1), "score_A": Integer(0),
                "score_B": Integer(0), **{f"{s}_{t}": Integer(0) for s in STATS for t in "AB"}})
#: What :func:`run_one` returns and :func:`summarize` reads (checked by the runner on reuse).
RESULT_SCHEMA = Schema(
    {"variant": Text(lambda c: [c["variant"]]), "seed": Integer(0),
     "games": ListOf(_GAME, length=per("eval_games")),
     "decisions": DictOf(Integer(0), keys=ACTION_NAMES),
     "negotiated": Integer(0), "refused": Integer(0),
     "keeper_probs": ListOf(Real(0, 1), length=3),
     "policy": ListOf(ListOf(ListOf(Real(0, 1), length=len(ACTION_NAMES)), length=N_LEVELS),
                      length=N_ZONES),
     "level_visits": ListOf(Integer(0), length=N_LEVELS),
     "H_mean": Real(), "H_max": Real(),
     "train_mean_A": Nullable(Real(0)), "train_mean_B": Nullable(Real(0))},
    checks=(_games_in_order,))


def _md(summary: dict) -> str:
    v = summary["variants"]
    p = summary["paper"]
    lines = [f"### Table 1: 10 games (profile {summary['profile']}, {summary['length_steps']} steps"
             f" = {summary['length_steps'] / 600:.1f} min of play a game)", "",
             ten_game_table(summary["ten_games"]), "",
             "Games 1-10 of the first seed's first variant, in order (B on the right in odd "
             "games, on the left in even ones).", ""]
    if summary["profile"] == "quick":
        lines += [f"**Quick profile**: {summary['length_steps']}-step matches, "
                  f"{summary['train_batches']} x {summary['train_games']} training matches, "
                  f"{next(iter(v.values()))['n_games']} evaluation games a variant: a smoke run, "
                  "not the result (use the default profile).", ""]
    lines += ["### All evaluation games (mean margin B - A with a 95% bootstrap CI over games)", "",
             "| team B | games | mean A:B | mean margin | 95% CI | B wins/draws/losses "
             "| margin - control's, same games [95% CI] |",
             "|---|---|---|---|---|---|---|",
             f"| paper (10 games) | {p['n_games']} | {p['mean_A']:.2f}:{p['mean_B']:.2f} | "
             f"{p['mean_margin']:.2f} | [{p['ci_low']:.2f}, {p['ci_high']:.2f}] | "
             f"{p['wins_B']}/{p['draws']}/{p['losses_B']} | |"]
    for name, d in v.items():
        lines.append(f"| {ABLATIONS[name]} | {d['n_games']} | {d['mean_A']:.2f}:{d['mean_B']:.2f} | "
                     f"{d['mean_margin']:+.2f} | [{d['ci_low']:+.2f}, {d['ci_high']:+.2f}] | "
                     f"{d['wins_B']}/{d['draws']}/{d['losses_B']} | " + (
                         f"{d['vs_control']['mean']:+.2f} [{d['vs_control']['ci_low']:+.2f}, "
                         f"{d['vs_control']['ci_high']:+.2f}] |" if "vs_control" in d else " |"))
    lines += ["", "### What drives it (means per game, A / B)", "",
              "| team B | shots | saves | completed passes | turnovers | B's decisions "
              + "/".join(ACTION_NAMES) + " | passes refused | B keeper P(LINE/BISECTOR/NARROW) "
              "| mean margin per training seed |", "|---|---|---|---|---|---|---|---|---|"]
    for name, d in v.items():
        s = d["stats"]
        dec = "/".join(f"{d['decisions_per_game'][a]:.0f}" for a in ACTION_NAMES)
        lines.append(f"| {ABLATIONS[name]} | {s['shots_A']:.1f} / {s['shots_B']:.1f} | "
                     f"{s['saves_A']:.1f} / {s['saves_B']:.1f} | {s['passes_A']:.1f} / "
                     f"{s['passes_B']:.1f} | {s['turnovers_A']:.1f} / {s['turnovers_B']:.1f} | "
                     f"{dec} | {d['refused_share']:.0%} | "
                     + "/".join(f"{q:.2f}" for q in d["keeper_probs"]) + " | "
                     + ", ".join(f"{m:+.2f}" for m in d["per_seed_margin"].values()) + " |")
    if summary.get("over_seeds"):
        lines += _seed_md(summary["over_seeds"])
    h = v.get(summary["first_variant"])
    if h is not None and sum(h["level_visits"]):
        edges = [-52.5, *ZONE_EDGES.tolist(), 52.5]
        lines += ["", f"### The learned passing layer of {ABLATIONS[summary['first_variant']]} "
                  "(share of training decisions whose state's greedy action is "
                  + "/".join(ACTION_NAMES) + ")", "",
                  "| holder's x (attacking frame) | " + " | ".join(
                      f"level {lv} ({h['level_visits'][lv]} decisions)" for lv in range(N_LEVELS))
                  + " |", "|---" * (N_LEVELS + 1) + "|"]
        for z in range(N_ZONES):
            lines.append(f"| {edges[z]:+.1f} .. {edges[z + 1]:+.1f} m | " + " | ".join(
                "/".join(f"{x:.2f}" for x in h["policy"][z][lv]) for lv in range(N_LEVELS)) + " |")
    return "\n".join(lines) + "\n"


def summarize(results: list[dict], profile: dict, out_dir: pathlib.Path) -> dict:
    """Write ``table1.csv``, ``table1.md`` and ``table1_margins.png``; print the tables."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    seeds = list(profile["seeds"])
    per_run = [(r, r["seed"]) for r in results]
    fields = ["variant", "seed", "game", "side", "score_A", "score_B"] + \
        [f"{s}_{t}" for s in STATS for t in "AB"]
    with atomic_open(out_dir / "table1.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for r, seed in per_run:
            for g in r["games"]:
                w.writerow({"variant": r["variant"], "seed": seed, **g})
    variants: dict[str, dict] = {}
    rng = np.random.default_rng(0)
    for name in profile["variants"]:
        rs = [r for r, _ in per_run if r["variant"] == name]
        games = [g for r in rs for g in r["games"]]
        d = describe_games(np.array([g["score_A"] for g in games]),
                           np.array([g["score_B"] for g in games]), rng)
        d["stats"] = {f"{s}_{t}": float(np.mean([g[f"{s}_{t}"] for g in games]))
                      for s in STATS for t in "AB"}
        n = len(games)
        d["decisions_per_game"] = {a: sum(r["decisions"][a] for r in rs) / n for a in ACTION_NAMES}
        neg = sum(r["negotiated"] for r in rs)
        d["refused_share"] = sum(r["refused"] for r in rs) / neg if neg else 0.0
        d["keeper_probs"] = [float(np.mean([r["keeper_probs"][k] for r in rs])) for k in range(3)]
        d["margins"] = [g["score_B"] - g["score_A"] for g in games]
        d["policy"] = np.mean([r["policy"] for r in rs], axis=0).tolist()
        d["level_visits"] = np.sum([r["level_visits"] for r in rs], axis=0).tolist()
        d["per_seed_margin"] = {str(r["seed"]): float(np.mean([g["score_B"] - g["score_A"]
                                                            for g in r["games"]])) for r in rs}
        variants[name] = d
    first = next(r for r, s in per_run if r["variant"] == profile["variants"][0] and s == seeds[0])
    ten = [(g["score_A"], g["score_B"]) for g in first["games"][:10]]
    if "bots" in variants:
        # Paired with the control: the same evaluation env seeds (game by game).
        base = {(g["seed"], g["game"]): g["score_B"] - g["score_A"]
                for r, _ in per_run if r["variant"] == "bots"
                for g in [{**x, "seed": r["seed"]} for x in r["games"]]}
        for name, d in variants.items():
            diff = [g["score_B"] - g["score_A"] - base[(r["seed"], g["game"])]
                    for r, _ in per_run if r["variant"] == name for g in r["games"]]
            lo, hi = bootstrap_ci(np.array(diff, dtype=float), rng)
            d["vs_control"] = {"mean": float(np.mean(diff)), "ci_low": lo, "ci_high": hi}
    over_seeds = _over_seeds(per_run, profile, rng)
    summary = {"profile": profile.get("name", "custom"), "first_variant": profile["variants"][0], "train_batches": profile["train_batches"],
               "train_games": profile["train_games"],
               "length_steps": profile["length_steps"], "ten_games": ten,
               "paper_row": [list(p) for p in PAPER_ROW], "paper": paper_stats(),
               "variants": variants, "over_seeds": over_seeds}
    md = _md(summary)
    atomic_write(out_dir / "table1.md", md)
    _plot(variants, out_dir / "table1_margins.png")
    print(md, flush=True)
    return summary


def _margins_by_seed(per_run: list, variant: str) -> dict[int, np.ndarray]:
    """{seed: margins B - A of that seed's evaluation games, in game order} of a variant."""
    return {seed: np.array([g["score_B"] - g["score_A"] for g in r["games"]], dtype=float)
            for r, seed in per_run if r["variant"] == variant}


def _over_seeds(per_run: list, profile: dict, rng: np.random.Generator) -> dict:
    """Each variant's margin, and each variant's difference from ``hila``, with 95% CIs over
    training seeds (games nested: :func:`~paper_repro.table1_stats.nested_bootstrap_ci`).

    The difference is paired: seed k of a variant and seed k of ``hila`` play the same
    evaluation games (env seeds from the run seed only), so the nested values are the
    game-by-game differences of the two runs of that seed.
    """
    out: dict = {"n_seeds": len(profile["seeds"]), "margin": {}, "vs_hila": {}}
    by_variant = {v: _margins_by_seed(per_run, v) for v in profile["variants"]}
    for v, groups in by_variant.items():
        lo, hi = nested_bootstrap_ci(list(groups.values()), rng)
        out["margin"][v] = {"mean": float(np.mean([g.mean() for g in groups.values()])),
                            "ci_low": lo, "ci_high": hi}
    ref = by_variant.get("hila")
    if ref is None:
        return out
    for v, groups in by_variant.items():
        if v == "hila":
            continue
        diffs = [groups[k] - ref[k] for k in groups if k in ref]
        lo, hi = nested_bootstrap_ci(diffs, rng)
        out["vs_hila"][v] = {"mean": float(np.mean([d.mean() for d in diffs])),
                             "ci_low": lo, "ci_high": hi, "verdict": seed_verdict((lo, hi))}
    return out


def _seed_md(o: dict) -> list[str]:
    lines = ["", f"### Conclusions over training seeds ({o['n_seeds']} training seeds a variant; "
             "95% CIs resample the seeds, then each seed's games)", "",
             "| team B | mean margin B - A | 95% CI over seeds | minus full HILA | 95% CI over "
             "seeds | verdict |", "|---|---|---|---|---|---|"]
    for v, m in o["margin"].items():
        d = o["vs_hila"].get(v)
        word = d["verdict"] if d and o["n_seeds"] >= MIN_VERDICT_SEEDS else "needs ≥ 10 seeds"
        tail = (f"{d['mean']:+.2f} | [{d['ci_low']:+.2f}, {d['ci_high']:+.2f}] | {word} |"
                if d else "— | — | (the reference) |")
        lines.append(f"| {ABLATIONS[v]} | {m['mean']:+.2f} | [{m['ci_low']:+.2f}, "
                     f"{m['ci_high']:+.2f}] | " + tail)
    lines += ["", "A verdict says what the ablation's difference from full HILA shows: it "
              "*hurts* (the CI lies below 0: the variant does worse than full HILA), it *helps* "
              "(above 0), or the two *cannot be told apart* (the CI covers 0)."]
    if o["n_seeds"] < MIN_VERDICT_SEEDS:
        lines += ["", f"Only {o['n_seeds']} training seeds: too few for verdicts; the report's "
                  "verdicts come from `--profile seeds` (10 seeds)."]
    return lines


def _plot(variants: dict, path: pathlib.Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 3.5))
    names = list(variants)
    ax.boxplot([variants[n]["margins"] for n in names], showmeans=True)
    ax.set_xticks(range(1, len(names) + 1), names, fontsize=8)
    ax.axhline(0, color="grey", lw=0.8)
    ax.axhline(np.mean([b - a for a, b in PAPER_ROW]), color="tab:red", ls="--", lw=1,
               label="paper's mean margin (10 games)")
    ax.set_ylabel("goal margin B - A per game")
    ax.legend(fontsize=8)
    fig.tight_layout()
    atomic_savefig(fig, path, dpi=100)
    plt.close(fig)


SHOOT_ACTION = ACTION_NAMES.index("shoot")


def _share(d: dict, action: int, zones: tuple[int, ...], level: int) -> float:
    """Share of decisions at ``level`` whose greedy action is ``action``, averaged over ``zones``
    (each zone's share is visit-weighted; the zones count equally)."""
    return float(np.mean([d["policy"][z][level][action] for z in zones]))


def report_section(summary: dict) -> str:
    """Markdown: the paper's row beside ours, the statistics, the ablations, what drives it."""
    v = summary["variants"]
    h = v.get("hila")
    text = ["## Table 1: team A (no HILA) v team B (HILA)", "", _md(summary)]
    if h is not None:
        verdict = ("B wins clearly" if h["ci_low"] > 0 else
                   "B does not win clearly (the CI of the margin includes 0 or is below it)")
        s = h["stats"]
        text.append(
            f"Paper: mean {summary['paper']['mean_A']:.1f}:{summary['paper']['mean_B']:.1f} "
            f"(margin {summary['paper']['mean_margin']:+.1f}). Ours: "
            f"{h['mean_A']:.2f}:{h['mean_B']:.2f}, margin {h['mean_margin']:+.2f} "
            f"[{h['ci_low']:+.2f}, {h['ci_high']:+.2f}] over {h['n_games']} games: {verdict}. "
            "Our matches score far fewer goals than the paper's"
            + (f" (the bots against themselves: {v['bots']['mean_A'] + v['bots']['mean_B']:.1f} "
               "goals a game)" if "bots" in v else "")
            + f". Measured per game (A / B): shots {s['shots_A']:.1f} / {s['shots_B']:.1f}, "
            f"saves {s['saves_A']:.1f} / {s['saves_B']:.1f}, completed passes "
            f"{s['passes_A']:.1f} / {s['passes_B']:.1f}; B's learned layer chose "
            + ", ".join(f"{a} {h['decisions_per_game'][a]:.0f}" for a in ACTION_NAMES)
            + f" times a game ({h['refused_share']:.0%} of the negotiated passes refused). "
            + (f"In fresh possessions (fuzzy level 1: the holder's H' has not yet risen to 1) "
               f"between -17.5 and +17.5 m, {_share(h, SHOOT_ACTION, (1, 2), 1):.0%} of the "
               "training decisions have `shoot` as greedy action: a full-power kick at goal "
               "from 35-70 m, i.e. a long ball into A's half, which A's keeper mostly collects. "
               if sum(h["level_visits"]) else "")
            + (f"Against the control (B = the bots, the same games) the margin gains "
               f"{h['vs_control']['mean']:+.2f} [{h['vs_control']['ci_low']:+.2f}, "
               f"{h['vs_control']['ci_high']:+.2f}]." if "vs_control" in h else ""))
        p = summary["paper"]
        text += ["", "Goals per game, A : B (B / A):", "",
                 "| | A | B | B / A |", "|---|---|---|---|",
                 f"| paper (10 games) | {p['mean_A']:.2f} | {p['mean_B']:.2f} | "
                 f"{_ratio(p['mean_B'], p['mean_A'])} |"]
        for name, d in v.items():
            text.append(f"| ours: {ABLATIONS[name]} ({d['n_games']} games) | {d['mean_A']:.2f} | "
                        f"{d['mean_B']:.2f} | {_ratio(d['mean_B'], d['mean_A'])} |")
    return "\n".join(text) + "\n"


def _ratio(b: float, a: float) -> str:
    return f"{b / a:.2f}" if a > 0 else ("—" if b == 0 else "∞ (A scored none)")
