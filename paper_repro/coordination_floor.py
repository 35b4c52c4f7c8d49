"""Issue 11's floor for learned teams: beat the random team by >= 0.5 and the bots, CI over seeds.

For every (drill, mode) with PPO runs, each training seed's greedy evaluation returns
(goal difference per episode, in {-1, 0, 1}) minus the random team's mean, and minus the
bots' mean, on the same drill and world. The CI is the two-stage bootstrap over training
seeds, episodes nested (:func:`paper_repro.table1_stats.nested_bootstrap_ci`); the
baselines' means are taken as fixed numbers (their own sampling error is not in the CI).

The floor holds for a row when the lower end of the first CI is at least 0.5 and the lower
end of the second is above 0: the learned team beats the random one by 0.5 and the bots,
whichever training seeds were drawn.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from soccer2d.atomic import atomic_open

from paper_repro.table1_stats import nested_bootstrap_ci

__all__ = ["FLOOR_OVER_RANDOM", "summarize_floor", "render_floor"]

#: How far above the random team's mean a learned team must be (issue 11, item 3).
FLOOR_OVER_RANDOM = 0.5


def summarize_floor(pairs: Sequence[tuple[dict, dict]], out_dir: Path, *, seed: int = 0) -> list[dict]:
    """One row per (drill, mode) of PPO runs; writes ``coordination_floor.csv`` when there are any."""
    base: dict[tuple[str, str, str], list[np.ndarray]] = {}     # (learner, drill, world)
    runs: dict[tuple[str, str, str], list[np.ndarray]] = {}
    for c, r in pairs:
        if c.get("rules", "paper") != "paper":
            continue
        world = c.get("world", "classic")
        if c.get("mode") == "baseline":
            base.setdefault((c["learner"], c["drill"], world), []).append(np.asarray(r["eval_returns"]))
        elif c.get("learner") == "ppo":
            runs.setdefault((c["drill"], c["mode"], world), []).append(np.asarray(r["eval_returns"]))
    rng = np.random.default_rng(seed)
    rows = []
    for (drill, mode, world), evals in runs.items():
        if ("random", drill, world) not in base or ("bots", drill, world) not in base:
            raise ValueError(f"{drill} ({world}): the floor needs the random and bots baselines of the "
                             f"same drill and world")
        random_mean = float(np.concatenate(base[("random", drill, world)]).mean())
        bots_mean = float(np.concatenate(base[("bots", drill, world)]).mean())
        lo_r, hi_r = nested_bootstrap_ci([e - random_mean for e in evals], rng)
        lo_b, hi_b = nested_bootstrap_ci([e - bots_mean for e in evals], rng)
        means = [float(e.mean()) for e in evals]
        rows.append({"drill": drill, "mode": mode, "world": world, "seeds": len(evals),
                     "mean": float(np.mean(means)), "seed_min": min(means), "seed_max": max(means),
                     "goals": float(np.mean([(e > 0).mean() for e in evals])),
                     "against": float(np.mean([(e < 0).mean() for e in evals])),
                     "random_mean": random_mean, "bots_mean": bots_mean,
                     "over_random": float(np.mean(means)) - random_mean, "over_random_ci": [lo_r, hi_r],
                     "over_bots": float(np.mean(means)) - bots_mean, "over_bots_ci": [lo_b, hi_b],
                     "holds": bool(lo_r >= FLOOR_OVER_RANDOM and lo_b > 0.0)})
    if rows:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        with atomic_open(Path(out_dir) / "coordination_floor.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["world", "drill", "mode", "seeds", "mean", "random_mean", "bots_mean", "over_random",
                        "over_random_ci_low", "over_random_ci_high", "over_bots", "over_bots_ci_low",
                        "over_bots_ci_high", "floor_holds"])
            for r in rows:
                w.writerow([r["world"], r["drill"], r["mode"], r["seeds"]]
                           + [f"{r[k]:.4f}" for k in ("mean", "random_mean", "bots_mean", "over_random")]
                           + [f"{x:.4f}" for x in r["over_random_ci"]] + [f"{r['over_bots']:.4f}"]
                           + [f"{x:.4f}" for x in r["over_bots_ci"]] + [r["holds"]])
    return rows


def render_floor(rows: Sequence[dict], deviations: Sequence[str] = ()) -> str:
    """Markdown: each learned team against the floor, then the deviations that profile takes."""
    if not rows:
        return ""
    lines = ["", "### Do the learned teams clear the floor? (issue 11: ≥ 0.5 above random, above the bots)", "",
             "Mean greedy evaluation return (goal difference per episode) over training seeds; the CIs "
             "are over training seeds, episodes nested. The floor holds where the lower end of "
             "\"− random\" is ≥ 0.5 and that of \"− bots\" is above 0.", "",
             "| world | drill | mode | seeds | mean (goals for / against) | per-seed range | − random "
             "[95% CI] | − bots [95% CI] | floor |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        lines.append(
            f"| {r['world']} | {r['drill']} | {r['mode']} | {r['seeds']} | {r['mean']:+.3f} "
            f"({r['goals']:.3f} / {r['against']:.3f}) | {r['seed_min']:+.3f} … {r['seed_max']:+.3f} | "
            f"{r['over_random']:+.3f} [{r['over_random_ci'][0]:+.3f}, {r['over_random_ci'][1]:+.3f}] | "
            f"{r['over_bots']:+.3f} [{r['over_bots_ci'][0]:+.3f}, {r['over_bots_ci'][1]:+.3f}] | "
            f"{'holds' if r['holds'] else '**fails**'} |")
    if deviations:
        lines += ["", "Deviations from the paper's setup in these runs:", ""]
        lines += [f"- {d}" for d in deviations]
    return "\n".join(lines) + "\n"
