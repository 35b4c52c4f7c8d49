"""The layered option team against the bots: per drill, the difference with a CI over training seeds.

The option team (:mod:`hila.coordination.options`, this library's addition) starts from
the bots and changes the ball holder's option only where a lower confidence bound says it
is better. Each run evaluates the team and the bots on the same episodes (1000 in the
default profile), so each training seed gives that many paired differences (option team minus bots, in goal difference per
episode). The CI is the two-stage bootstrap over seeds, episodes nested
(:func:`paper_repro.table1_stats.nested_bootstrap_ci`), and the verdict says whether the
option team beats the bots (:func:`paper_repro.table1_stats.seed_verdict`).
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from soccer2d.atomic import atomic_open

from paper_repro.coordination_trial import LAYERED, OPTION_LEARNER, rules_of
from paper_repro.table1_stats import nested_bootstrap_ci, seed_verdict

__all__ = ["summarize_layered", "render_layered"]

_WORLD = {"classic": "default", "grf": "GRF-modelled"}
_VERDICT = {"helps": "beats the bots", "hurts": "worse than the bots",
            "cannot be told apart": "cannot be told apart from the bots"}


def _goals(r: np.ndarray) -> float:
    return float((r > 0).mean())


def summarize_layered(pairs: Sequence[tuple[dict, dict]], out_dir: Path, *, seed: int = 0) -> list[dict]:
    """One row per drill with option-team runs; writes ``coordination_layered.csv``."""
    runs: dict[tuple[str, str], list[tuple[int, dict, dict]]] = {}
    for c, r in pairs:
        if c.get("learner") == OPTION_LEARNER and c.get("mode") == LAYERED and rules_of(c) == "paper":
            key = (c.get("world", "classic"), c["drill"])
            runs.setdefault(key, []).append((len(runs.get(key, [])), c, r))
    rows = []
    rng = np.random.default_rng(seed)
    for (world, drill), items in runs.items():
        evals = [np.asarray(r["eval_returns"]) for _, _, r in items]
        bases = [np.asarray(r["bots_returns"]) for _, _, r in items]
        if any(e.shape != b.shape for e, b in zip(evals, bases)) or any(
                not np.array_equal(b, bases[0]) for b in bases):
            raise ValueError(f"{drill}: every option-team run and the bots must play the same episodes")
        base = bases[0]
        diffs = [e - base for e in evals]
        lo, hi = nested_bootstrap_ci(diffs, rng)
        seed_means = [float(d.mean()) for d in diffs]
        rows.append({
            "world": world, "drill": drill, "seeds": len(items), "episodes": int(base.size),
            "bots_mean": float(base.mean()), "bots_goals": _goals(base),
            "options_mean": float(np.mean([e.mean() for e in evals])),
            "options_goals": float(np.mean([_goals(e) for e in evals])),
            "options_against": float(np.mean([(e < 0).mean() for e in evals])),
            "diff": float(np.mean(seed_means)), "ci": [float(lo), float(hi)],
            "seed_diff_min": min(seed_means), "seed_diff_max": max(seed_means),
            "verdict": seed_verdict((lo, hi)),
            "changed_states": float(np.mean([sum(r["changed"]) for _, _, r in items])),
            "train_seconds": float(np.mean([r["train_seconds"] for _, _, r in items])),
            "frames": int(items[0][2]["timesteps"]), "rounds": int(items[0][1]["rounds"])})
    if rows:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        with atomic_open(Path(out_dir) / "coordination_layered.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["world", "drill", "seeds", "episodes", "bots_mean", "options_mean", "diff", "ci_low",
                        "ci_high", "verdict"])
            for r in rows:
                w.writerow([r["world"], r["drill"], r["seeds"], r["episodes"], f"{r['bots_mean']:.4f}",
                            f"{r['options_mean']:.4f}", f"{r['diff']:.4f}", f"{r['ci'][0]:.4f}",
                            f"{r['ci'][1]:.4f}", r["verdict"]])
    return rows


def render_layered(rows: Sequence[dict]) -> str:
    """Markdown: the option team beside the bots, per drill."""
    if not rows:
        return ""
    lines = ["", "### A layered tabular team against the bots (this library's addition)", "",
             "The ball holder picks an option (the bots' play, a shot, a dribble, a pass) on a "
             "100-state table; the policy starts as the bots and a round of Monte Carlo policy "
             "improvement changes a state's option only where its lower confidence bound beats "
             "the current one (`hila.coordination.options`). The team and the bots play the same "
             "evaluation episodes; the CI is over training seeds, episodes nested. World: soccer2d's "
             "default drills, or the GRF-modelled ones (`calibrated=True` with `GRF_PHYSICS`).", "",
             "| world | drill | seeds | episodes | bots: mean (goals) | option team: mean (goals) | option team − bots "
             "| 95% CI over seeds | per-seed range | verdict | states changed | frames |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        lines.append(
            f"| {_WORLD[r['world']]} | {r['drill']} | {r['seeds']} | {r['episodes']} | {r['bots_mean']:+.3f} ({r['bots_goals']:.3f}) | "
            f"{r['options_mean']:+.3f} ({r['options_goals']:.3f}) | {r['diff']:+.3f} | "
            f"[{r['ci'][0]:+.3f}, {r['ci'][1]:+.3f}] | {r['seed_diff_min']:+.3f} … "
            f"{r['seed_diff_max']:+.3f} | {_VERDICT[r['verdict']]} | {r['changed_states']:.1f} | "
            f"{r['rounds']} × {r['frames'] // r['rounds']:,} |")
    return "\n".join(lines) + "\n"
