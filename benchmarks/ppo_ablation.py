"""Which of ``--profile scoring``'s deviations make PPO score: each one undone, CIs over seeds.

    python benchmarks/ppo_ablation.py --drills academy_1_vs_1 academy_3_vs_1 --seeds 5 --jobs 2

Runs the concurrent PPO run of ``python -m paper_repro coordination --profile scoring``
(``coordination_trial.run_trial`` with that profile's config: GRF-modelled world, frame skip
4, discount 0.993 per frame, learning rate 3e-4, 8 minibatches, 2M frames) and, beside it,
the same run with one deviation undone:

``no_frame_skip``
    one decision per frame, discount 0.993 per decision (the paper's);
``paper_lr``
    Table 1's learning rate, 8e-5;
``two_minibatches``
    ``--profile paper``'s 2 minibatches (a quarter of the gradient steps).

Every variant plays the same evaluation episodes for a given seed (200, greedy), so the
difference from ``scoring`` is paired by seed and episode; its 95% CI is the two-stage
bootstrap over seeds, episodes nested (``paper_repro.table1_stats.nested_bootstrap_ci``).
Prints one JSON object: per drill and variant the mean return and goal rates over seeds,
each seed's mean, and the difference from ``scoring`` with its CI.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paper_repro import coordination  # noqa: E402
from paper_repro.coordination_trial import run_trial  # noqa: E402
from paper_repro.table1_stats import nested_bootstrap_ci  # noqa: E402

#: Each variant: what it changes in the scoring run's config.
VARIANTS = {
    "scoring": {},
    "no_frame_skip": {"frame_skip": 1, "ppo_kwargs": {"gamma": 0.993}},
    "paper_lr": {"ppo_kwargs": {"learning_rate": 8e-5}},
    "two_minibatches": {"ppo_kwargs": {"n_minibatches": 2}},
}


def scoring_config(drill: str, mode: str = "concurrent") -> dict:
    """The config of that run in ``--profile scoring``."""
    for r in coordination.runs(coordination.PROFILES["scoring"]):
        if r.config["learner"] == "ppo" and r.config["drill"] == drill and r.config["mode"] == mode:
            return dict(r.config)
    raise ValueError(f"--profile scoring has no {mode} PPO run on {drill}")


def variant_config(base: dict, variant: str) -> dict:
    """``base`` with ``VARIANTS[variant]`` applied (``ppo_kwargs`` merged, not replaced)."""
    change = VARIANTS[variant]
    cfg = {**base, **{k: v for k, v in change.items() if k != "ppo_kwargs"}}
    cfg["ppo_kwargs"] = {**base["ppo_kwargs"], **change.get("ppo_kwargs", {})}
    return cfg


def _one(drill: str, variant: str, seed: int) -> dict:
    import torch
    torch.set_num_threads(1)
    t0 = time.perf_counter()
    rec = run_trial(variant_config(scoring_config(drill), variant), seed)
    return {"drill": drill, "variant": variant, "seed": seed, "returns": rec["eval_returns"],
            "seconds": time.perf_counter() - t0}


def summarize(results: list[dict], rng: np.random.Generator) -> dict:
    """Per drill and variant: means over seeds, and the paired difference from ``scoring``."""
    out: dict = {}
    by = {(r["drill"], r["variant"], r["seed"]): np.asarray(r["returns"]) for r in results}
    for drill in dict.fromkeys(r["drill"] for r in results):
        seeds = sorted({s for d, _, s in by if d == drill})
        out[drill] = {}
        for variant in VARIANTS:
            if (drill, variant, seeds[0]) not in by:
                continue
            ret = [by[(drill, variant, s)] for s in seeds]
            row = {"mean": float(np.mean([r.mean() for r in ret])),
                   "goal_for": float(np.mean([(r > 0).mean() for r in ret])),
                   "goal_against": float(np.mean([(r < 0).mean() for r in ret])),
                   "seed_means": [round(float(r.mean()), 3) for r in ret]}
            if variant != "scoring" and (drill, "scoring", seeds[0]) in by:
                diffs = [by[(drill, variant, s)] - by[(drill, "scoring", s)] for s in seeds]
                row["minus_scoring"] = float(np.mean([d.mean() for d in diffs]))
                row["minus_scoring_ci"] = list(nested_bootstrap_ci(diffs, rng))
            out[drill][variant] = row
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--drills", nargs="+", choices=coordination.DRILLS, default=["academy_1_vs_1"])
    ap.add_argument("--variants", nargs="+", choices=sorted(VARIANTS), default=list(VARIANTS))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=1)
    a = ap.parse_args(argv)
    if a.seeds < 1 or a.jobs < 1:
        ap.error("--seeds and --jobs must be >= 1")
    tasks = [(d, v, s) for d in a.drills for v in a.variants for s in range(a.seeds)]
    t0 = time.perf_counter()
    if a.jobs == 1:
        results = [_one(*t) for t in tasks]
    else:
        from joblib import Parallel, delayed
        results = Parallel(n_jobs=a.jobs)(delayed(_one)(*t) for t in tasks)
    print(json.dumps({"seeds": a.seeds, "wall_seconds": round(time.perf_counter() - t0, 1),
                      "drills": summarize(results, np.random.default_rng(0))}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
