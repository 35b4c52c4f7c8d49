"""A tiny experiment that follows the paper_repro contract, for the runner's tests only.

``run_one`` draws ``n`` normal numbers from ``default_rng(seed)``. Optional config keys
make it observable across processes: ``call_log`` (a folder: one file per call, so
tests count calls made in worker processes), ``sleep_seed0`` (seconds seed 0 sleeps, so
parallel runs finish out of order), ``fail_flag`` (a path: while it exists, seed 2
raises), ``report_jit`` (import ``soccer2d._jit`` and report its state).
"""

from __future__ import annotations

import os
import time
import uuid
from pathlib import Path

import numpy as np


from paper_repro.runner import Run

NAME = "fake"
PROFILES = {
    "quick": {"n": 3, "seeds": 4, "scales": [1.0, 2.0]},
    "default": {"n": 5, "seeds": 6, "scales": [1.0, 2.0]},
}


def runs(profile: dict, **extra) -> list[Run]:
    """``scales x seeds`` runs; ``extra`` keys are added to every config."""
    return [Run(NAME, {"n": profile["n"], "scale": scale, **extra}, seed)
            for scale in profile["scales"] for seed in range(profile["seeds"])]


def run_one(config: dict, seed: int) -> dict:
    if "call_log" in config:
        Path(config["call_log"], f"{seed}-{config['scale']}-{uuid.uuid4().hex}").touch()
    if seed == 0 and config.get("sleep_seed0"):
        time.sleep(config["sleep_seed0"])
    if seed == 2 and "fail_flag" in config and os.path.exists(config["fail_flag"]):
        raise RuntimeError("seed 2 fails while the flag file exists")
    rng = np.random.default_rng(seed)
    draws = config["scale"] * rng.normal(size=config["n"])
    out = {"draws": draws.tolist(), "mean": float(draws.mean())}
    if config.get("report_jit"):
        import soccer2d._jit as jit

        out["SOCCER2D_NO_JIT"] = os.environ.get("SOCCER2D_NO_JIT")
        out["compiled"] = bool(jit.COMPILED)
    return out


def summarize(results: list[dict], profile: dict, out_dir: Path) -> dict:
    lines = ["run,mean"] + [f"{i},{r['mean']!r}" for i, r in enumerate(results)]
    (Path(out_dir) / "fake.csv").write_text("\n".join(lines) + "\n")
    return {"runs": len(results), "mean_of_means": float(np.mean([r["mean"] for r in results]))}


def report_section(summary: dict) -> str:
    return ("## Fake experiment\n\n| | paper | ours |\n| --- | ---: | ---: |\n"
            f"| mean of means | 0.0 | {summary['mean_of_means']:.3f} |\n")
